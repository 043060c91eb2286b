//! An agent's inputs and outputs at each reflex tick: [`Tick`] in, [`Act`] out, and the
//! [`AgentEvent`]s it logs. The UAV's z means height above the ground on the way in
//! (its altimeter) and on the way out (its commanded altitude); world z elsewhere.

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

use super::Role;
use crate::perception::{Observation, Verdict};
use crate::protocol::Message;

/// The robot's own state: in this simulation its exact pose (no localisation error is
/// modelled; the UAV's height above ground is its altimeter's, exact too).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotState {
    /// Position, world frame.
    pub position_m: Vec3,
    /// Heading, radians.
    pub heading_rad: f32,
}

/// One reflex tick's inputs.
#[derive(Clone, Debug)]
pub struct Tick<'a> {
    /// Sim time, seconds.
    pub t_s: f32,
    /// Own state (for the UAV, z is its height above the ground, as its altimeter says).
    pub state: RobotState,
    /// This tick's observation, if the detector ran.
    pub observation: Option<&'a Observation>,
    /// Messages delivered since the last tick.
    pub messages: &'a [Message],
    /// Whether the partner's own signature came on an envelope since the last tick whose
    /// content the inbox refused (a coordinate off the disk, a malformed text): the link
    /// is up though no message was delivered.
    pub partner_heard: bool,
    /// Whether the route stalled since the last tick.
    pub stalled: bool,
    /// The verifier's answer to the last request.
    pub verdict: Option<Verdict>,
}

/// Where to go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Motion target, world x and y; z is the UAV's height above the ground (the UGV
    /// ignores it).
    pub target_m: Vec3,
    /// UAV gimbal decline, radians.
    pub gimbal_decline_rad: f32,
    /// A heading to turn to once at the target, radians (the paper's heading sweep: the
    /// planner's scan and the UGV's pan); `None` keeps the heading of travel.
    pub yaw_rad: Option<f32>,
}

/// Something the agent decided, for the event log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum AgentEvent {
    /// The UAV's role changed.
    RoleChanged {
        /// New role.
        role: Role,
    },
    /// A lead is being investigated.
    LeadTaken {
        /// Where.
        site_m: Vec2,
        /// Whose lead.
        source: String,
    },
    /// The arrival gate decided.
    Gate {
        /// Where.
        site_m: Vec2,
        /// Whether it passed.
        passed: bool,
        /// Why.
        reason: String,
    },
    /// A committed hold began.
    HoldStarted {
        /// Where.
        site_m: Vec2,
    },
    /// Gate condition (iv) held: the partner came within its arrival radius of the site
    /// this robot's own gate passed at (with (i)-(iii), the team's declaration; the
    /// [MISSION COMPLETE] message follows once its verifier has confirmed the site often
    /// enough).
    OnStation {
        /// The held site.
        site_m: Vec2,
    },
    /// A hold was vetoed.
    Vetoed {
        /// Where.
        site_m: Vec2,
        /// Which veto.
        reason: String,
    },
    /// The planner called a tool.
    PlannerTool {
        /// The tool's name.
        tool: String,
        /// What it was about.
        detail: String,
    },
    /// A planner answer, a call of it, or an operator text was refused (validated away),
    /// or an external turn got no answer.
    PlannerRejected {
        /// Why.
        reason: String,
    },
    /// The agent went reflex-only: its planner backend keeps failing.
    ReflexOnly {
        /// Why.
        reason: String,
    },
    /// A language model's answer entered the simulation (logged by the mission runner,
    /// which asked it): the model's words, before the agent validates them.
    PlannerAnswer {
        /// The robot's turn it answers.
        turn: u32,
        /// Backend and model, `backend/model`.
        model: String,
        /// Wall seconds the backend took.
        latency_s: f32,
        /// The answer text, or why there is none.
        answer: String,
        /// Whether there is an answer.
        ok: bool,
    },
    /// An urgent operator message pre-empted the reflex's motion target.
    OperatorPreempted {
        /// The reflex state it ended (`investigate`, `hold`).
        ended: String,
    },
    /// The UAV changed its cruise altitude: up over an obstacle it stalled against, or
    /// back down toward the law's altitude after a clear spell.
    Climbed {
        /// The new cruise altitude above ground, metres.
        altitude_m: f32,
    },
    /// The UAV measured the canopy top with its depth camera and the law was re-derived
    /// with it.
    CanopyMeasured {
        /// The measured canopy top above the ground, metres.
        overhead_m: f32,
        /// The new commanded altitude, metres.
        altitude_m: f32,
    },
    /// The lowered-nu rule re-derived the law after an empty sweep.
    NuLowered {
        /// The new visible fraction.
        visible_fraction: f32,
    },
    /// The UGV found itself wedged ([`WEDGE_WINDOW_S`](super::tuning::WEDGE_WINDOW_S))
    /// and retraces its trail out.
    WedgeEscape {
        /// Where it was wedged.
        from_m: Vec2,
        /// The breadcrumb it makes for.
        to_m: Vec2,
    },
    /// A wedge escape got the UGV nowhere: it is held fast (rubble closed round it) and
    /// stands still a while before it tries again.
    Trapped {
        /// Where.
        at_m: Vec2,
    },
    /// A sweep point the robot got no closer to for
    /// [`SWEEP_PATIENCE_S`](super::tuning::SWEEP_PATIENCE_S) was given up (behind rubble or
    /// walls the routes cannot see round): the sweep moves on.
    SweepPointAbandoned {
        /// The point.
        point_m: Vec2,
    },
    /// The partner fell silent: no message from it for
    /// [`LINK_SILENT_AFTER_S`](super::tuning::LINK_SILENT_AFTER_S).
    LinkLost {
        /// When it was last heard, sim seconds (`None`: never).
        last_heard_s: Option<f32>,
    },
    /// The silent partner was heard again.
    LinkRestored {
        /// How long it had been unheard, seconds.
        silent_s: f32,
    },
    /// The UAV flies a relay leg toward its silent partner's last known position.
    RelayLeg {
        /// The partner's last known position.
        to_m: Vec2,
    },
}

/// One reflex tick's outputs.
#[derive(Clone, Debug)]
pub struct Act {
    /// Motion.
    pub command: Command,
    /// Messages to broadcast.
    pub outbox: Vec<Message>,
    /// Ask the verifier about this location, as this tick's frame shows it (the answer
    /// comes at the next tick).
    pub verify_at: Option<Vec3>,
    /// Decisions, for the log.
    pub events: Vec<AgentEvent>,
    /// A turn for the external planner, when one started this tick.
    pub turn_request: Option<super::turns::TurnRequest>,
}

/// What a tick's stages say besides motion: messages to broadcast, decisions to log and a
/// verifier request. Stages append in the tick's order; [`Act`] is assembled from it.
#[derive(Debug, Default)]
pub(crate) struct Said {
    /// Messages to broadcast, in order.
    pub outbox: Vec<Message>,
    /// Decisions, in order.
    pub events: Vec<AgentEvent>,
    /// Ask the verifier about this location, as this tick's frame shows it (the answer
    /// comes at the next tick).
    pub verify_at: Option<Vec3>,
}

impl Said {
    /// Logs a decision.
    pub fn event(&mut self, event: AgentEvent) {
        self.events.push(event);
    }

    /// Queues a message.
    pub fn send(&mut self, message: Message) {
        self.outbox.push(message);
    }

    /// The tick's outputs with `command`.
    pub fn into_act(self, command: Command) -> Act {
        Act {
            command,
            outbox: self.outbox,
            verify_at: self.verify_at,
            events: self.events,
            turn_request: None,
        }
    }
}
