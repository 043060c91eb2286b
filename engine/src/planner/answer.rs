//! [`ModelAnswer`]: one language-model answer as the mission received it, recorded so a
//! replay feeds it back at the same step without calling the model.

use heroic_robot::protocol::Sender;
use serde::{Deserialize, Serialize};

/// One turn's answer (or failure), as it entered the simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelAnswer {
    /// Which robot asked.
    pub robot: Sender,
    /// Its turn number.
    pub turn: u32,
    /// When it asked, sim seconds.
    pub asked_t_s: f32,
    /// The step at which the answer entered (the mission's step index while it took that
    /// step).
    pub at_step: u64,
    /// The prompt's hash (`Prompt::hash`, 16 hex digits): a replay checks it asked the
    /// same question.
    pub prompt_hash: String,
    /// The backend (`openai`, `smollm2`).
    pub backend: String,
    /// The model.
    pub model: String,
    /// The answer text, as the backend gave it (`None` for a failure).
    pub answer: Option<String>,
    /// Why there is no answer.
    pub error: Option<String>,
    /// The backend was given up after this failure: the agent goes reflex-only.
    pub give_up: bool,
    /// Wall seconds from the ask to the answer.
    pub latency_s: f32,
    /// Prompt tokens, as the backend counted them.
    pub prompt_tokens: u32,
    /// Answer tokens, as the backend counted them.
    pub completion_tokens: u32,
}
