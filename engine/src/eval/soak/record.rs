//! One soak episode's record: what it scored, what the channel did to it, and whether it
//! ran to a complete log ([`Status`]).

use serde::{Deserialize, Serialize};

use crate::agent::{AgentEvent, Method};
use crate::mission::{Event, Outcome};
use crate::scene::Tier;

/// How an episode ran.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "status", content = "detail")]
pub enum Status {
    /// To its outcome, its log complete.
    Complete,
    /// A component panicked (the message).
    Panicked(String),
    /// Still running after the plan's hang limit of wall time.
    Hung,
    /// It ended, but its log is incomplete, or it stopped with an error (the reasons).
    Incomplete(Vec<String>),
}

/// One soak episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoakRecord {
    /// The tier.
    pub tier: Tier,
    /// The seed.
    pub seed: u64,
    /// The fault level's name.
    pub level: String,
    /// The method.
    pub method: Method,
    /// How it ran.
    pub status: Status,
    /// Co-arrival success (the paper's metric).
    pub success: bool,
    /// The team's own claim held by T* (docs/OUTCOME.md).
    pub declared: bool,
    /// [MISSION COMPLETE] messages naming no target.
    pub false_declarations: u32,
    /// Every [MISSION COMPLETE] message.
    pub mission_complete_messages: u32,
    /// T* of a success, seconds.
    pub time_to_find_s: Option<f32>,
    /// Messages the robots and the operator sent.
    pub sent: u32,
    /// Envelopes the channel handed over.
    pub delivered: u32,
    /// Deliveries the faults lost.
    pub lost: u64,
    /// Envelopes an inbox refused (duplicates among them).
    pub rejected: u32,
    /// Times a robot found its partner silent.
    pub links_lost: u32,
    /// Relay legs the UAV flew.
    pub relay_legs: u32,
    /// Wall time, seconds (not part of any result).
    pub wall_s: f64,
}

impl SoakRecord {
    /// An episode that produced no outcome: its `status`, nothing scored.
    pub fn failed(tier: Tier, seed: u64, level: &str, method: Method, status: Status) -> Self {
        Self {
            tier,
            seed,
            level: level.to_string(),
            method,
            status,
            success: false,
            declared: false,
            false_declarations: 0,
            mission_complete_messages: 0,
            time_to_find_s: None,
            sent: 0,
            delivered: 0,
            lost: 0,
            rejected: 0,
            links_lost: 0,
            relay_legs: 0,
            wall_s: 0.0,
        }
    }

    /// A finished episode: its outcome, its log's counts and its audit's problems.
    pub fn finished(
        (tier, seed, level, method): (Tier, u64, &str, Method),
        outcome: &Outcome,
        events: &[Event],
        delivered: usize,
        lost: u64,
        problems: Vec<String>,
    ) -> Self {
        let decided = |f: fn(&AgentEvent) -> bool| {
            events
                .iter()
                .filter(|e| matches!(e, Event::Agent { decision, .. } if f(decision)))
                .count() as u32
        };
        let status = if problems.is_empty() {
            Status::Complete
        } else {
            Status::Incomplete(problems)
        };
        Self {
            status,
            success: outcome.success,
            declared: outcome.declared,
            false_declarations: outcome.false_declarations,
            mission_complete_messages: outcome.mission_complete_messages,
            time_to_find_s: outcome.t_star_s.filter(|_| outcome.success),
            sent: events
                .iter()
                .filter(|e| matches!(e, Event::Message { .. }))
                .count() as u32,
            delivered: delivered as u32,
            lost,
            rejected: events
                .iter()
                .filter(|e| matches!(e, Event::Rejected { .. }))
                .count() as u32,
            links_lost: decided(|d| matches!(d, AgentEvent::LinkLost { .. })),
            relay_legs: decided(|d| matches!(d, AgentEvent::RelayLeg { .. })),
            ..Self::failed(tier, seed, level, method, Status::Complete)
        }
    }

    /// The time-to-find for the statistics: a success's T*, `None` otherwise.
    pub fn found_s(&self) -> Option<f64> {
        self.time_to_find_s.filter(|_| self.success).map(f64::from)
    }
}
