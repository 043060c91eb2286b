//! The robot crate's errors: every failure names what was wrong (file, field, value).
//! [`InputError`] is bad input of any kind (a file that cannot be read, text that does not
//! parse, a value out of range), shared by every crate that reads input; [`RobotError`] is
//! what this crate raises: a brief without a known goal, or bad input (its height table).
//! The simulation's own failures are `heroic_engine::EngineError`.

use std::path::PathBuf;

/// Bad input: a file, its text or a value in it. Each message is one line that names the
/// offending input, so a CLI can print it as is.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// A file that could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A file whose contents could not be parsed.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file (or a built-in asset's name).
        path: PathBuf,
        /// What the parser said, with line and column where known.
        message: String,
    },
    /// A value outside its valid range.
    #[error("{context}: field '{field}' = {value} is invalid: {reason}")]
    InvalidValue {
        /// Where the value came from (a file, a preset, a scene).
        context: String,
        /// The field's name.
        field: String,
        /// The offending value, formatted.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
}

impl InputError {
    /// Shorthand for [`InputError::InvalidValue`].
    pub fn invalid(
        context: impl Into<String>,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self::InvalidValue {
            context: context.into(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// Errors raised by the robot stack. Each variant's message is one line that names the
/// offending input, so the CLI can print it as is.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// A mission brief in which no goal noun from the height table was found.
    #[error(
        "the brief \"{brief}\" names no goal the height table knows (known goals include: {known})"
    )]
    UnknownGoal {
        /// The brief as given.
        brief: String,
        /// A few known goal nouns, for the message.
        known: String,
    },
    /// Bad input (its words as is).
    #[error(transparent)]
    Input(#[from] InputError),
}

/// The robot crate's result type.
pub type Result<T, E = RobotError> = std::result::Result<T, E>;

/// Reads a text file, naming it in the error.
pub fn read_text(path: &std::path::Path) -> std::result::Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|source| InputError::Io {
        path: path.to_path_buf(),
        source,
    })
}
