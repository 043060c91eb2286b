//! Why a backend gave no answer.

/// A backend's failure. Every variant is one the turn loop may retry; the caller decides
/// when a backend that keeps failing is given up.
#[derive(Debug, thiserror::Error)]
pub enum LlmError {
    /// The server could not be reached (refused, reset, no route).
    #[error("cannot reach {url}: {reason}")]
    Connect {
        /// Where.
        url: String,
        /// What the socket said.
        reason: String,
    },
    /// No answer within the time-out.
    #[error("no answer within {seconds} s")]
    Timeout {
        /// The time-out, seconds.
        seconds: f32,
    },
    /// The server answered with an error status.
    #[error("server answered HTTP {status}: {body}")]
    Status {
        /// The HTTP status.
        status: u16,
        /// The start of its body.
        body: String,
    },
    /// The server's answer is not a chat completion.
    #[error("not a chat completion: {0}")]
    Protocol(String),
    /// The model file is missing or unreadable.
    #[error("model file {path}: {reason}")]
    ModelFile {
        /// The path.
        path: String,
        /// Why.
        reason: String,
    },
    /// The embedded model failed while running.
    #[error("model: {0}")]
    Model(String),
    /// The request asks for something this backend cannot do (images to a text model).
    #[error("unsupported request: {0}")]
    Unsupported(String),
}
