//! The agents' language-model planners on the mission's side (paper, Sec. "Control Loop
//! Architecture": "a slower LLM turn loop ... seconds to minutes per turn on a locally
//! served model").
//!
//! [`PlannerConfig`] (part of the [`MissionConfig`](crate::mission::MissionConfig)) says
//! which planner takes the agents' turns: the deterministic scripted default, an
//! OpenAI-compatible server, or the embedded SmolLM2. For a language model the agents ask
//! through [`TurnRequest`](heroic_robot::agent::TurnRequest)s, and the [`TurnService`]
//! answers them asynchronously on a tokio runtime while the reflex runs on; each answer
//! enters the simulation at a simulated time set by the [`LatencyRule`]. Every answer is
//! recorded ([`ModelAnswer`], in the mission's `.events` log), so a replay reproduces an
//! LLM mission without calling the model ([`TurnService::replay`]).

mod answer;
mod config;
pub mod cues;
pub mod goal;
pub(crate) mod service;

pub use answer::ModelAnswer;
pub use config::{Backend, LatencyRule, PlannerConfig};
pub use cues::write_cue_prior;
pub use goal::estimate_goal;
pub use service::{chat_request, open_backend, SharedModel, TurnService, GIVE_UP_AFTER_FAILURES};
