//! The mission's event log: every message, rejection, detection count, agent decision and
//! the outcome, stamped with sim time. The console and the recorder read this stream.

use glam::Vec2;
use serde::{Deserialize, Serialize};

use heroic_robot::agent::AgentEvent;
use heroic_robot::protocol::{Sender, Tag};

/// One entry of the event log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "event")]
pub enum Event {
    /// A message was sent.
    Message {
        /// Sim time, seconds.
        t_s: f32,
        /// Sender.
        from: Sender,
        /// Its tag.
        tag: Option<Tag>,
        /// The text as sent.
        text: String,
    },
    /// A receiver refused a message.
    Rejected {
        /// Sim time, seconds.
        t_s: f32,
        /// Who refused it.
        to: Sender,
        /// Why.
        reason: String,
    },
    /// The operator's text was adjusted before sending.
    OperatorWarning {
        /// Sim time, seconds.
        t_s: f32,
        /// What was wrong.
        warning: String,
    },
    /// One robot's detector ran.
    Detections {
        /// Sim time, seconds.
        t_s: f32,
        /// Which robot.
        robot: Sender,
        /// Boxes of the goal class.
        goal: u32,
        /// Other boxes.
        other: u32,
    },
    /// The verifier answered.
    Verified {
        /// Sim time, seconds.
        t_s: f32,
        /// Which robot asked.
        robot: Sender,
        /// Where.
        site_m: Vec2,
        /// The verdict.
        verdict: heroic_robot::perception::Verdict,
    },
    /// An agent decided something.
    Agent {
        /// Sim time, seconds.
        t_s: f32,
        /// Which robot.
        robot: Sender,
        /// What.
        decision: AgentEvent,
    },
    /// Both robots held a victim's arrival radii for the dwell.
    VictimFound {
        /// Sim time, seconds.
        t_s: f32,
        /// The victim's entity id.
        id: u32,
        /// Whether it is the primary.
        primary: bool,
    },
    /// The mission ended.
    Outcome {
        /// Sim time, seconds.
        t_s: f32,
        /// Success.
        success: bool,
    },
}

impl Event {
    /// The event's sim time.
    pub fn t_s(&self) -> f32 {
        match self {
            Event::Message { t_s, .. }
            | Event::Rejected { t_s, .. }
            | Event::OperatorWarning { t_s, .. }
            | Event::Detections { t_s, .. }
            | Event::Verified { t_s, .. }
            | Event::Agent { t_s, .. }
            | Event::VictimFound { t_s, .. }
            | Event::Outcome { t_s, .. } => *t_s,
        }
    }
}

/// A stable 64-bit hash of an event log (FNV-1a over its JSON lines).
pub fn log_hash(events: &[Event]) -> u64 {
    let mut h = Fnv1a::default();
    for e in events {
        h.write(serde_json::to_string(e).unwrap_or_default().as_bytes());
        h.write(b"\n");
    }
    h.finish()
}

/// FNV-1a, 64 bits: the event logs' hash, the same on every platform and run.
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self(0xCBF2_9CE4_8422_2325)
    }
}

impl Fnv1a {
    /// Adds `bytes`.
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01B3);
        }
    }

    /// The hash so far.
    pub fn finish(self) -> u64 {
        self.0
    }
}
