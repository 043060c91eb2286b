//! The tool set as the backends see it, and the one answer form every backend returns:
//!
//! ```json
//! {"tool": "direct_move", "args": {"x": 12.0, "y": -30.0}, "reason": "the operator asked"}
//! ```
//!
//! The keys come in that order; `args` holds exactly the tool's [`ArgSpec`]s in their
//! order; `reason` is free text. The agent's parser validates the answer (unknown tools,
//! missing arguments, coordinates off the disk); the embedded backend can only emit
//! answers of this form.

use serde::{Deserialize, Serialize};

/// What kind of value an argument takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArgKind {
    /// A JSON number (metres, for coordinates).
    Number,
    /// A JSON string of at most this many characters.
    Text {
        /// The most characters.
        max_chars: usize,
    },
}

/// One argument of a tool.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArgSpec {
    /// Its key in `args`.
    pub name: String,
    /// Its kind.
    pub kind: ArgKind,
    /// What it means, for the model.
    pub description: String,
}

/// One tool the answer may call.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ToolSpec {
    /// Its name.
    pub name: String,
    /// What it does, for the model.
    pub description: String,
    /// Its arguments, in order.
    pub args: Vec<ArgSpec>,
}
