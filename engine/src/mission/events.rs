//! The mission's event log: every message, rejection, detection count, agent decision and
//! the outcome, stamped with sim time. The console and the recorder read this stream.
//!
//! The events' words live here too: [`Event`]'s `Display` is the log's text (the console's
//! message log and timeline), and [`Event::transcript_line`] is the terminal's line
//! (`heroic run`), which reuses that text where the two agree. Neither touches the JSON
//! serialization, which the event-log hash reads.

use std::fmt;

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

    /// The event's line in the terminal transcript of `heroic run` (sim time, sender,
    /// text; an agent decision as its JSON), if the transcript shows it: detector counts,
    /// verdicts and the outcome are left out (the run prints the outcome itself).
    pub fn transcript_line(&self) -> Option<String> {
        Some(match self {
            Event::Message { t_s, from, .. } => format!("{t_s:7.1}s {from:>8}: {self}"),
            Event::Rejected { t_s, to, reason } => {
                format!("{t_s:7.1}s {to:>8} rejected: {reason}")
            }
            Event::OperatorWarning { t_s, .. } => format!("{t_s:7.1}s  console: {self}"),
            Event::Agent {
                t_s,
                robot,
                decision,
            } => format!(
                "{t_s:7.1}s {robot:>8}  * {}",
                serde_json::to_string(decision).unwrap_or_default()
            ),
            Event::VictimFound { t_s, id, primary } => format!(
                "{t_s:7.1}s  victim #{id} found{}",
                if *primary { " (primary)" } else { "" }
            ),
            Event::Detections { .. } | Event::Verified { .. } | Event::Outcome { .. } => {
                return None
            }
        })
    }
}

/// What happened, in the log's words, without the time or who (the reader adds those).
impl fmt::Display for Event {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Event::Message { text, .. } => f.write_str(text),
            Event::Rejected { reason, .. } => write!(f, "rejected a message: {reason}"),
            Event::OperatorWarning { warning, .. } => write!(f, "warning: {warning}"),
            Event::Detections { goal, other, .. } => {
                write!(f, "detector: {goal} goal-class boxes, {other} other boxes")
            }
            Event::Verified {
                site_m, verdict, ..
            } => write!(f, "verifier at {}: {verdict:?}", Xy(*site_m)),
            Event::Agent { decision, .. } => decision_words(f, decision),
            Event::VictimFound { id, primary, .. } => write!(
                f,
                "both robots co-arrived at victim {id}{}",
                if *primary { " (primary)" } else { "" }
            ),
            Event::Outcome { success: true, .. } => f.write_str("mission succeeded"),
            Event::Outcome { success: false, .. } => f.write_str("budget spent: mission failed"),
        }
    }
}

/// A planar point as the log writes it: "(x, y)", one decimal, metres.
struct Xy(Vec2);

impl fmt::Display for Xy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({:.1}, {:.1})", self.0.x, self.0.y)
    }
}

/// An agent decision in words (the text of [`Event::Agent`]'s `Display`).
fn decision_words(f: &mut fmt::Formatter<'_>, decision: &AgentEvent) -> fmt::Result {
    match decision {
        AgentEvent::RoleChanged { role } => write!(f, "role -> {role:?}"),
        AgentEvent::LeadTaken { site_m, source } => {
            write!(f, "investigating {} from {source}", Xy(*site_m))
        }
        AgentEvent::Gate {
            site_m,
            passed,
            reason,
        } => write!(
            f,
            "gate at {} {}: {reason}",
            Xy(*site_m),
            if *passed { "passed" } else { "failed" }
        ),
        AgentEvent::CanopyMeasured {
            overhead_m,
            altitude_m,
        } => write!(
            f,
            "measured the canopy top at {overhead_m:.1} m: cruising at {altitude_m:.1} m"
        ),
        AgentEvent::HoldStarted { site_m } => write!(f, "committed hold at {}", Xy(*site_m)),
        AgentEvent::OnStation { site_m } => {
            write!(f, "gate (iv) at {}: the partner is on station", Xy(*site_m))
        }
        AgentEvent::Vetoed { site_m, reason } => {
            write!(f, "hold at {} vetoed: {reason}", Xy(*site_m))
        }
        AgentEvent::PlannerTool { tool, detail } => write!(f, "planner: {tool} ({detail})"),
        AgentEvent::PlannerAnswer {
            turn,
            model,
            latency_s,
            answer,
            ok,
        } => write!(
            f,
            "{model} turn {turn} ({latency_s:.1} s): {}{answer}",
            if *ok { "" } else { "no answer: " }
        ),
        AgentEvent::PlannerRejected { reason } => write!(f, "planner refused: {reason}"),
        AgentEvent::ReflexOnly { reason } => write!(f, "reflex-only: {reason}"),
        AgentEvent::OperatorPreempted { ended } => {
            write!(f, "urgent operator message: {ended} ended")
        }
        AgentEvent::Climbed { altitude_m } => write!(f, "climbed to {altitude_m:.1} m"),
        AgentEvent::WedgeEscape { from_m, to_m } => {
            write!(f, "wedged at {}: retracing to {}", Xy(*from_m), Xy(*to_m))
        }
        AgentEvent::Trapped { at_m } => write!(f, "trapped at {}: standing still", Xy(*at_m)),
        AgentEvent::LinkLost { last_heard_s } => match last_heard_s {
            Some(t) => write!(f, "partner silent (last heard at {t:.0} s)"),
            None => write!(f, "partner silent (never heard)"),
        },
        AgentEvent::LinkRestored { silent_s } => {
            write!(f, "partner heard again after {silent_s:.0} s")
        }
        AgentEvent::RelayLeg { to_m } => {
            write!(f, "relay leg to the partner's last position {}", Xy(*to_m))
        }
        AgentEvent::SweepPointAbandoned { point_m } => {
            write!(f, "gave up sweep point {}", Xy(*point_m))
        }
        AgentEvent::NuLowered { visible_fraction } => {
            write!(f, "lowered nu to {visible_fraction:.2}")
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

#[cfg(test)]
mod tests {
    use super::*;
    use heroic_robot::agent::Role;

    fn agent(decision: AgentEvent) -> Event {
        Event::Agent {
            t_s: 12.0,
            robot: Sender::Ugv,
            decision,
        }
    }

    #[test]
    fn the_log_words_are_todays() {
        let gate = agent(AgentEvent::Gate {
            site_m: Vec2::new(1.26, -3.0),
            passed: false,
            reason: "no verdict".into(),
        });
        assert_eq!(gate.to_string(), "gate at (1.3, -3.0) failed: no verdict");
        let role = agent(AgentEvent::RoleChanged { role: Role::Escort });
        assert_eq!(role.to_string(), "role -> Escort");
        let wedge = agent(AgentEvent::WedgeEscape {
            from_m: Vec2::new(1.0, 2.0),
            to_m: Vec2::new(3.0, 4.0),
        });
        assert_eq!(
            wedge.to_string(),
            "wedged at (1.0, 2.0): retracing to (3.0, 4.0)"
        );
        let found = Event::VictimFound {
            t_s: 1.0,
            id: 7,
            primary: true,
        };
        assert_eq!(
            found.to_string(),
            "both robots co-arrived at victim 7 (primary)"
        );
        let failed = Event::Outcome {
            t_s: 900.0,
            success: false,
        };
        assert_eq!(failed.to_string(), "budget spent: mission failed");
    }

    #[test]
    fn the_transcript_keeps_its_own_lines() {
        let message = Event::Message {
            t_s: 3.0,
            from: Sender::Uav,
            tag: None,
            text: "[POSITION] (1.0, 2.0) cruising".into(),
        };
        assert_eq!(
            message.transcript_line().as_deref(),
            Some("    3.0s UAV: [POSITION] (1.0, 2.0) cruising")
        );
        let warning = Event::OperatorWarning {
            t_s: 4.5,
            warning: "empty".into(),
        };
        assert_eq!(
            warning.transcript_line().as_deref(),
            Some("    4.5s  console: warning: empty")
        );
        let climbed = agent(AgentEvent::Climbed { altitude_m: 9.0 });
        assert_eq!(
            climbed.transcript_line().as_deref(),
            Some("   12.0s UGV  * {\"kind\":\"climbed\",\"altitude_m\":9.0}")
        );
        let counts = Event::Detections {
            t_s: 0.0,
            robot: Sender::Uav,
            goal: 1,
            other: 2,
        };
        assert_eq!(counts.transcript_line(), None);
    }

    #[test]
    fn words_leave_the_json_as_it_was() {
        let e = Event::Rejected {
            t_s: 2.0,
            to: Sender::Ugv,
            reason: "bad signature".into(),
        };
        assert_eq!(
            serde_json::to_string(&e).unwrap(),
            r#"{"event":"rejected","t_s":2.0,"to":"ugv","reason":"bad signature"}"#
        );
        assert_eq!(e.to_string(), "rejected a message: bad signature");
    }
}
