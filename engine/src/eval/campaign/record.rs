//! One finished evaluation episode, as a line of `episodes.jsonl` (the schema is
//! docs/EVAL.md's; [`EPISODE_FORMAT_VERSION`] names it).

use serde::{Deserialize, Serialize};

use crate::agent::{Ablation, Method};
use crate::mission::{FailureCause, Mode, Outcome};
use crate::scene::Tier;

/// The version of the [`EpisodeRecord`] format this build writes: 2 scores the claim as
/// outcome format 4 does (`declared` counts gate (iv); a building is named within the
/// arrival radius of its footprint), so a sweep of format 1 is not resumed by this build.
pub const EPISODE_FORMAT_VERSION: u32 = 2;

/// A method, or HEROIC with one ablation: one row of the paper's Lite table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Condition {
    /// The method.
    pub method: Method,
    /// The ablation, for HEROIC's ablation rows.
    pub ablation: Option<Ablation>,
}

impl Condition {
    /// A method as it is.
    pub fn method(method: Method) -> Self {
        Self {
            method,
            ablation: None,
        }
    }

    /// HEROIC with `ablation`.
    pub fn ablated(ablation: Ablation) -> Self {
        Self {
            method: Method::Heroic,
            ablation: Some(ablation),
        }
    }

    /// Its name in tables: the method's, or the ablation's row label.
    pub fn label(&self) -> String {
        match self.ablation {
            Some(a) => a.label().to_string(),
            None => self.method.name().to_string(),
        }
    }
}

/// Which episode: the scene (tier, seed) and the condition run on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct EpisodeKey {
    /// The tier.
    pub tier: Tier,
    /// The scene seed.
    pub seed: u64,
    /// The condition.
    pub condition: Condition,
}

/// One finished episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// [`EPISODE_FORMAT_VERSION`] when written by this build.
    pub format_version: u32,
    /// The tier.
    pub tier: Tier,
    /// The scene seed.
    pub seed: u64,
    /// The method.
    pub method: Method,
    /// HEROIC's ablation, or none.
    pub ablation: Option<Ablation>,
    /// "lite" or "full".
    pub mode: String,
    /// Co-arrival success (the paper's metric).
    pub success: bool,
    /// T*, seconds, for a success (a failure is censored at the budget by the statistics).
    pub time_to_find_s: Option<f32>,
    /// A success the team declared ([`Outcome::declared`]).
    pub declared: bool,
    /// [MISSION COMPLETE] messages naming no true target.
    pub false_declarations: u32,
    /// Every [MISSION COMPLETE] message.
    pub mission_complete_messages: u32,
    /// A gate passed at a true target.
    pub identified: bool,
    /// Why a failure failed.
    pub failure_cause: Option<FailureCause>,
    /// Mission time at the end, seconds.
    pub ended_s: f32,
    /// The event log's hash, 16 hex digits (the same on any machine and thread count).
    pub log_hash: String,
    /// Whether the agents acted (a run whose agents never ticked is re-run, never scored).
    pub acted: bool,
    /// One thread's wall seconds on the episode (not part of any digest).
    pub wall_s: f64,
    /// Why the episode could not run (then `acted` is false and it is never scored).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl EpisodeRecord {
    /// The record of `key` run in `mode` to `outcome`.
    pub fn new(key: EpisodeKey, mode: Mode, outcome: &Outcome, log_hash: u64, acted: bool) -> Self {
        Self {
            format_version: EPISODE_FORMAT_VERSION,
            tier: key.tier,
            seed: key.seed,
            method: key.condition.method,
            ablation: key.condition.ablation,
            mode: match mode {
                Mode::Lite => "lite".into(),
                Mode::Full => "full".into(),
            },
            success: outcome.success,
            time_to_find_s: outcome.t_star_s.filter(|_| outcome.success),
            declared: outcome.declared,
            false_declarations: outcome.false_declarations,
            mission_complete_messages: outcome.mission_complete_messages,
            identified: outcome.identified,
            failure_cause: outcome.failure_cause,
            ended_s: outcome.ended_s,
            log_hash: format!("{log_hash:016x}"),
            acted,
            wall_s: 0.0,
            error: None,
        }
    }

    /// The record of `key`, which could not run for `error`: not acted, never scored.
    pub fn not_run(key: EpisodeKey, mode: Mode, error: &str) -> Self {
        let unended = Outcome {
            format_version: crate::mission::OUTCOME_FORMAT_VERSION,
            success: false,
            t_star_s: None,
            ended_s: 0.0,
            uav_distance_m: f32::NAN,
            ugv_distance_m: f32::NAN,
            victims_found: Vec::new(),
            declared: false,
            false_declarations: 0,
            mission_complete_messages: 0,
            identified: false,
            failure_cause: None,
        };
        Self {
            error: Some(error.to_string()),
            ..Self::new(key, mode, &unended, 0, false)
        }
    }

    /// The time-to-find in seconds for a success, `None` for a failure (the statistics
    /// censor it at the budget).
    pub fn found_s(&self) -> Option<f64> {
        self.time_to_find_s.filter(|_| self.success).map(f64::from)
    }

    /// Which episode this is.
    pub fn key(&self) -> EpisodeKey {
        EpisodeKey {
            tier: self.tier,
            seed: self.seed,
            condition: Condition {
                method: self.method,
                ablation: self.ablation,
            },
        }
    }
}
