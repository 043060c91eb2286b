//! The chat request a turn sends and the completion it gets back, and the
//! [`LanguageModel`] trait every backend implements.

use std::future::Future;
use std::pin::Pin;

use serde::{Deserialize, Serialize};

use crate::error::LlmError;
use crate::tools::ToolSpec;

/// Who speaks a chat message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Standing instructions.
    System,
    /// The turn's context.
    User,
    /// An earlier answer of the model.
    Assistant,
}

/// One chat message.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChatMessage {
    /// Who speaks.
    pub role: Role,
    /// The text.
    pub content: String,
    /// Images sent with the text (encoded PNG or JPEG bytes), for a vision model; a
    /// text-only backend refuses a request that carries any.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub images: Vec<Vec<u8>>,
}

impl ChatMessage {
    /// A text-only message.
    pub fn text(role: Role, content: impl Into<String>) -> Self {
        Self {
            role,
            content: content.into(),
            images: Vec::new(),
        }
    }
}

/// One turn's request.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChatRequest {
    /// The conversation, system message first.
    pub messages: Vec<ChatMessage>,
    /// The tools the answer may call (one call per answer).
    pub tools: Vec<ToolSpec>,
    /// The most tokens the answer may have.
    pub max_tokens: u32,
}

/// A backend's answer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Completion {
    /// The answer in the normalised form of [`crate::tools`]: one JSON object
    /// `{"tool": NAME, "args": {..}, "reason": TEXT}`. A backend passes on what the model
    /// said; it is the agent's parser that validates it.
    pub text: String,
    /// Prompt tokens, as the backend counted them (0 if it did not say).
    pub prompt_tokens: u32,
    /// Answer tokens, as the backend counted them (0 if it did not say).
    pub completion_tokens: u32,
}

/// Which backend and model answered, for the event log and the console.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelInfo {
    /// The backend: `openai` or `smollm2`.
    pub backend: String,
    /// The model's name as the backend knows it.
    pub model: String,
}

/// The future a backend returns.
pub type Reply<'a> = Pin<Box<dyn Future<Output = Result<Completion, LlmError>> + Send + 'a>>;

/// A language model behind the turn loop. Called from a tokio runtime; a backend that
/// computes on the CPU runs that work on a blocking thread, so a slow model never stalls
/// the runtime.
pub trait LanguageModel: Send + Sync {
    /// Which backend and model.
    fn info(&self) -> ModelInfo;

    /// Answers one request.
    fn complete<'a>(&'a self, request: &'a ChatRequest) -> Reply<'a>;
}
