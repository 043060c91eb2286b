//! A mission's settings ([`MissionConfig`]): what the runner, the eval and a recording's
//! header carry, and what a replay rebuilds the mission from.

use serde::{Deserialize, Serialize};

use heroic_robot::agent::cue_prior::Cue;
use heroic_robot::agent::{Ablations, Method};
use heroic_robot::protocol::ChannelConfig;
use heroic_robot::scale_law::GoalEntry;

use crate::paper;
use crate::perception::vlm::VerifierBackend;
use crate::planner::PlannerConfig;

/// Mission settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissionConfig {
    /// Physics step, seconds.
    pub dt_s: f32,
    /// Reflex and detector period, seconds (1 Hz).
    pub reflex_period_s: f32,
    /// Budget T_max, simulated seconds.
    pub budget_s: f32,
    /// The method.
    pub method: Method,
    /// HEROIC's ablations in force (none: the full framework).
    #[serde(default)]
    pub ablations: Ablations,
    /// The channel's impairments.
    pub channel: ChannelConfig,
    /// Who takes HEROIC's planner turns (the scripted default is left out of the JSON).
    #[serde(default, skip_serializing_if = "PlannerConfig::is_scripted")]
    pub planner: PlannerConfig,
    /// Goal heights a language model estimated for a brief's goal noun the height table
    /// lacks ([`crate::planner::estimate_goal`]), added after the table's own: recorded
    /// with the mission, so a replay needs no model (none: left out of the JSON).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub goal_estimates: Vec<GoalEntry>,
    /// The cue prior a language model wrote for the brief
    /// ([`crate::planner::write_cue_prior`]; none: the documented table): recorded with
    /// the mission, so a replay needs no model (none: left out of the JSON).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cue_prior: Option<Vec<Cue>>,
    /// Which verifier full mode's robots ask: the calibrated model (the default, left out
    /// of the JSON) or a vision model on a server, attached by the runner
    /// ([`Mission::attach_verifiers`](super::Mission::attach_verifiers)).
    #[serde(default, skip_serializing_if = "VerifierBackend::is_calibrated")]
    pub verifier: VerifierBackend,
}

impl Default for MissionConfig {
    fn default() -> Self {
        Self {
            dt_s: 0.1,
            reflex_period_s: paper::REFLEX_PERIOD_S,
            budget_s: paper::MISSION_BUDGET_S,
            method: Method::Heroic,
            ablations: Ablations::NONE,
            channel: ChannelConfig::default(),
            planner: PlannerConfig::default(),
            goal_estimates: Vec::new(),
            cue_prior: None,
            verifier: VerifierBackend::Calibrated,
        }
    }
}
