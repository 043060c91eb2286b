//! The agent stack each robot runs, identical for both (paper, Sec. "Methodology"): the
//! 1 Hz reflex (route driving with a stall watchdog and back-off, lead investigation with
//! the 75 s refine window and a micro-orbit, the arrival gate, the committed hold and its
//! vetoes, heartbeats, the sweeps, and the blind UAV's triage and escort) and the slower
//! planner turn loop. An agent sees only its own pose, its observations and its messages.

pub mod planner;
pub mod route;
pub mod status;
pub mod sweep;

use std::str::FromStr;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

pub use planner::{Planner, PlannerContext, ScriptedPlanner, Tool};
pub use status::AgentStatus;

use crate::belief::Belief;
use crate::paper;
use crate::perception::{Observation, Verdict};
use crate::protocol::{Message, Sender, Tag};
use crate::rng::Rng;
use crate::scale_law::{MissionBrief, ScaleLaw};

/// Which method runs the idle agent's waypoint choice (paper, Sec. "Comparison Methods").
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The full framework.
    Heroic,
    /// A fixed boustrophedon at spacing s (the UAV's in reverse order).
    Lawnmower,
    /// Area-uniform random goals.
    Random,
}

impl Method {
    /// Every method.
    pub const ALL: [Method; 3] = [Method::Heroic, Method::Lawnmower, Method::Random];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Heroic => "heroic",
            Method::Lawnmower => "lawnmower",
            Method::Random => "random",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s.trim().to_lowercase())
            .ok_or_else(|| {
                format!(
                    "unknown method '{s}' (expected one of: {})",
                    Method::ALL.map(Method::name).join(", ")
                )
            })
    }
}

/// The UAV's role (the UGV is always a ground searcher).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Searcher: sweep at altitude a and spacing s, broadcast leads.
    Searcher,
    /// Blind: flag container sites as leads.
    Triage,
    /// Blind: shadow the UGV at an 8 m standoff.
    Escort,
    /// The ground searcher.
    Ground,
}

/// What an agent is given at the start.
#[derive(Clone, Debug)]
pub struct AgentSetup {
    /// Which robot.
    pub robot: Sender,
    /// The parsed mission brief.
    pub brief: MissionBrief,
    /// The scale law derived from it.
    pub law: ScaleLaw,
    /// The operator-supplied search disk.
    pub disk_centre_m: Vec2,
    /// Its radius R_s.
    pub disk_radius_m: f32,
    /// The method.
    pub method: Method,
    /// Seed for the agent's own randomness (the random baseline).
    pub seed: u64,
}

/// The robot's own state estimate.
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
    /// The UGV moved its hold to another side of the site.
    HoldMoved {
        /// The site.
        site_m: Vec2,
        /// The new park bearing from the site, radians.
        bearing_rad: f32,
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
    /// The UAV changed its cruise altitude: up over an obstacle it stalled against, or
    /// back down toward the law's altitude after a clear spell.
    Climbed {
        /// The new cruise altitude above ground, metres.
        altitude_m: f32,
    },
    /// The lowered-nu rule re-derived the law after an empty sweep.
    NuLowered {
        /// The new visible fraction.
        visible_fraction: f32,
    },
    /// The UGV found itself wedged ([`WEDGE_WINDOW_S`]) and retraces its trail out.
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
    /// A sweep point the robot got no closer to for [`SWEEP_PATIENCE_S`] was given up
    /// (behind rubble or walls the routes cannot see round): the sweep moves on.
    SweepPointAbandoned {
        /// The point.
        point_m: Vec2,
    },
}

/// One reflex tick's outputs.
#[derive(Clone, Debug)]
pub struct Act {
    /// Motion.
    pub command: Command,
    /// Messages to broadcast.
    pub outbox: Vec<Message>,
    /// Ask the verifier about this location on the next frame.
    pub verify_at: Option<Vec3>,
    /// Decisions, for the log.
    pub events: Vec<AgentEvent>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Source {
    Own,
    Partner,
    Converge,
    Triage,
}

impl Source {
    fn name(self) -> &'static str {
        match self {
            Source::Own => "own track",
            Source::Partner => "partner lead",
            Source::Converge => "partner converge",
            Source::Triage => "aerial triage",
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Candidate {
    site: Vec2,
    source: Source,
}

#[derive(Clone, Debug)]
struct Investigation {
    site: Vec2,
    source: Source,
    started_s: f32,
    arrived_s: Option<f32>,
    closest_m: f32,
    orbit_angle: f32,
    orbited: f32,
    next_orbit_s: f32,
    confirmed: u32,
    rejected: u32,
    stalls: u32,
    /// Turn of the approach bearing away from the straight line in, radians (grows while
    /// the route parks the UGV short: come in from another side).
    approach_turn_rad: f32,
}

#[derive(Clone, Debug)]
struct Hold {
    site: Vec2,
    since_s: f32,
    faces: u32,
    next_face_s: f32,
    partner_close_since: Option<f32>,
    complete_sent: bool,
    /// The bearing the UGV first parked at, radians (set at the first move).
    first_bearing_rad: Option<f32>,
    /// Sides tried after the first.
    moves: u32,
}

impl Hold {
    /// The bearing the UGV parks at after moving to another side, radians.
    fn park_bearing_rad(&self) -> Option<f32> {
        let side = HOLD_SIDES.get((self.moves as usize).checked_sub(1)?)?;
        self.first_bearing_rad.map(|first| first + side)
    }
}

#[derive(Clone, Debug)]
enum Mode {
    Sweep,
    Investigate(Investigation),
    Hold(Hold),
}

/// One robot's agent.
pub struct Agent {
    setup: AgentSetup,
    law: ScaleLaw,
    /// The robot's evidential belief.
    pub belief: Belief,
    planner: Box<dyn Planner>,
    cue_prior: Vec<(String, f32)>,
    mode: Mode,
    role: Role,
    lawn: Vec<Vec2>,
    lawn_next: usize,
    lawn_laps: u32,
    points: Vec<Vec2>,
    visited: Vec<bool>,
    goal: Option<Vec2>,
    redirect: Option<Vec2>,
    partner_m: Option<Vec2>,
    candidates: Vec<Candidate>,
    inspected: Vec<Vec2>,
    flagged: Vec<Vec2>,
    broadcast_tracks: Vec<u32>,
    last_heartbeat_s: f32,
    last_triage_s: f32,
    last_turn_s: f32,
    turns: u32,
    last_tool: String,
    backoff_until_s: f32,
    backoff_target: Vec2,
    detours: u32,
    route: Option<(Vec2, Vec<Vec2>)>,
    /// The route search's memory, kept between searches.
    route_search: route::RouteSearch,
    /// Sites this UGV asked [HELP] for (once per site).
    helped: Vec<Vec2>,
    /// The UAV's route-guide task: the site and when it started.
    guiding: Option<(Vec2, f32)>,
    /// The UGV's advice from a [GUIDE]: waypoints and the next one.
    guide: Option<(Vec<Vec2>, usize)>,
    /// Height the UAV added above its cruise altitude after stalling against obstacles
    /// (trees taller than the brief's canopy estimate), metres.
    climb_m: f32,
    /// When the UAV last stalled in flight, seconds.
    uav_last_stall_s: f32,
    /// Last tick the UGV's route ended where it stood, short of a goal it cannot reach
    /// (inside rubble or behind a wall): the goal is given up rather than waited for.
    parked_short: bool,
    /// The sweep point being made for, the closest the robot has come to it and when it
    /// last came a metre closer.
    sweep_progress: Option<(Vec2, f32, f32)>,
    /// The UGV's breadcrumbs: where it has been, a metre apart, newest last.
    trail: std::collections::VecDeque<Vec2>,
    /// The UGV's positions over the last [`WEDGE_WINDOW_S`], with their times.
    recent: std::collections::VecDeque<(f32, Vec2)>,
    /// A wedge escape under way: the breadcrumbs back, the next one, the deadline and
    /// where it started.
    escape: Option<(Vec<Vec2>, usize, f32, Vec2)>,
    /// Until when a UGV that could not get out of a wedge stands still, seconds.
    trapped_until_s: f32,
    /// The goal of the UGV's last failed route search and when it failed.
    route_failed: Option<(Vec2, f32)>,
    rng: Rng,
    pending_operator: Vec<Message>,
}

/// Close-range evidence for the gate: rays from within this planar distance, metres.
const GATE_CLOSE_RANGE_UGV_M: f32 = 10.0;
/// Minimum distance between two poses supporting a gate, metres.
const GATE_POSE_SEPARATION_M: f32 = 0.8;
/// Give up on a lead never reached after this long, seconds.
const LEAD_TIMEOUT_S: f32 = 60.0;
/// Hold clock cap, seconds.
const HOLD_CAP_S: f32 = 180.0;
/// While an operator redirect is in force, partner leads farther than this from both the
/// redirect target and the UGV wait, metres.
const REDIRECT_LEAD_RADIUS_M: f32 = 6.0;
/// A UGV's route is kept while its goal moves less than this from the goal it was planned
/// for (a micro-orbit's point steps a metre or two a tick), metres; a blocked segment or a
/// farther move plans it again.
const ROUTE_KEEP_GOAL_SHIFT_M: f32 = 2.5;
/// After a route search fails, the same goal is searched again after this long, seconds.
const ROUTE_RETRY_S: f32 = 3.0;
/// A UGV that has stayed within [`WEDGE_RADIUS_M`] for this long while bound elsewhere is
/// wedged, seconds: it retraces its breadcrumbs out (a rule beyond the paper's back-off).
pub const WEDGE_WINDOW_S: f32 = 45.0;
/// See [`WEDGE_WINDOW_S`], metres.
pub const WEDGE_RADIUS_M: f32 = 2.0;
/// A wedge escape retraces the trail until this far from the wedge, metres.
const ESCAPE_DISTANCE_M: f32 = 6.0;
/// A wedge escape gives up after this long, seconds.
const ESCAPE_TIMEOUT_S: f32 = 30.0;
/// Breadcrumbs kept.
const TRAIL_LEN: usize = 40;
/// A UGV whose wedge escape moved it less than this is trapped, metres.
const TRAPPED_MOVE_M: f32 = 1.0;
/// A trapped UGV stands still this long before it tries again, seconds.
const TRAPPED_WAIT_S: f32 = 60.0;
/// A sweep point the robot has come no metre closer to for this long is given up, seconds:
/// the routes only know what the robot has seen, and a point behind rubble can hold a robot
/// at a wall for the rest of a mission.
pub const SWEEP_PATIENCE_S: f32 = 30.0;
/// A UGV whose route moves it less than this toward a goal farther than
/// [`PARKED_SHORT_GOAL_M`] is parked short of it, metres.
const PARKED_SHORT_STEP_M: f32 = 0.3;
/// See [`PARKED_SHORT_STEP_M`], metres.
const PARKED_SHORT_GOAL_M: f32 = 0.5;
/// How far the UGV's approach bearing turns each tick its route parks it short, radians.
const APPROACH_TURN_STEP_RAD: f32 = 0.6;
/// The UAV's climb over an obstacle it stalled against, per stall, metres.
const UAV_CLIMB_STEP_M: f32 = 4.0;
/// The UAV never climbs above this height above ground, metres.
const UAV_MAX_ALTITUDE_M: f32 = 38.0;
/// After this long without a stall the UAV descends one climb step, seconds.
const UAV_DESCEND_AFTER_S: f32 = 10.0;
/// The other sides a UGV tries, as turns from the side it first parked on, before it
/// releases a hold its partner shares without success: the far side, then both flanks.
const HOLD_SIDES: [f32; 3] = [
    std::f32::consts::PI,
    std::f32::consts::FRAC_PI_2,
    -std::f32::consts::FRAC_PI_2,
];
/// Planner turn period, simulated seconds.
const TURN_PERIOD_S: f32 = 5.0;

impl Agent {
    /// An agent for `setup`, with the default scripted planner.
    pub fn new(setup: AgentSetup) -> Self {
        Self::with_planner(setup, Box::new(ScriptedPlanner::default()))
    }

    /// An agent with a given planner.
    pub fn with_planner(setup: AgentSetup, planner: Box<dyn Planner>) -> Self {
        let law = setup.law;
        let cue_prior = planner.cue_prior(&setup.brief);
        let mut belief = Belief::new(setup.disk_centre_m, setup.disk_radius_m);
        let role = match (setup.robot, law.blind && setup.method == Method::Heroic) {
            (Sender::Ugv | Sender::Operator, _) => Role::Ground,
            (Sender::Uav, true) => Role::Triage,
            (Sender::Uav, false) => Role::Searcher,
        };
        // A searcher UAV stays one (only the blind roles change, between themselves) and
        // never guides a route, the one use a UAV has for heights: it keeps no height map.
        belief.keeps_height_map = role != Role::Searcher;
        let (c, r) = (setup.disk_centre_m, setup.disk_radius_m);
        let uav = setup.robot == Sender::Uav;
        let spacing = if role == Role::Triage {
            16.0
        } else {
            law.sweep_spacing_m
        };
        let lawn = sweep::boustrophedon(c, r, spacing, uav && setup.method == Method::Lawnmower);
        let points = sweep::sweep_points(c, r, law.sweep_spacing_m.max(6.0));
        let visited = vec![false; points.len()];
        let rng = Rng::new(setup.seed, &format!("agent/{}", setup.robot.name()));
        Self {
            law,
            belief,
            planner,
            cue_prior,
            mode: Mode::Sweep,
            role,
            lawn,
            lawn_next: 0,
            lawn_laps: 0,
            points,
            visited,
            goal: None,
            redirect: None,
            partner_m: None,
            candidates: Vec::new(),
            inspected: Vec::new(),
            flagged: Vec::new(),
            broadcast_tracks: Vec::new(),
            last_heartbeat_s: f32::NEG_INFINITY,
            last_triage_s: f32::NEG_INFINITY,
            last_turn_s: f32::NEG_INFINITY,
            turns: 0,
            last_tool: String::new(),
            backoff_until_s: f32::NEG_INFINITY,
            backoff_target: Vec2::ZERO,
            detours: 0,
            route: None,
            route_search: route::RouteSearch::default(),
            helped: Vec::new(),
            guiding: None,
            guide: None,
            climb_m: 0.0,
            uav_last_stall_s: f32::NEG_INFINITY,
            parked_short: false,
            sweep_progress: None,
            trail: std::collections::VecDeque::new(),
            recent: std::collections::VecDeque::new(),
            escape: None,
            trapped_until_s: f32::NEG_INFINITY,
            route_failed: None,
            rng,
            pending_operator: Vec::new(),
            setup,
        }
    }

    /// Which robot.
    pub fn robot(&self) -> Sender {
        self.setup.robot
    }

    /// The current role.
    pub fn role(&self) -> Role {
        self.role
    }

    /// The scale law in force.
    pub fn law(&self) -> &ScaleLaw {
        &self.law
    }

    /// The radius of this robot's negative evidence, metres: the UAV's R_max, the UGV's
    /// sensing radius.
    pub fn sensing_radius_m(&self) -> f32 {
        if self.setup.robot == Sender::Uav {
            self.law.r_max_m
        } else {
            self.law.ugv_sensing_radius_m
        }
    }

    /// The farthest range at which this robot's belief reads depth outside its detections'
    /// boxes, metres ([`crate::belief::depth_read_range_m`]).
    pub fn depth_read_range_m(&self) -> f32 {
        crate::belief::depth_read_range_m(self.sensing_radius_m())
    }

    /// A one-word description of the reflex state.
    pub fn state_name(&self) -> &'static str {
        match self.mode {
            Mode::Sweep => "sweep",
            Mode::Investigate(_) => "investigate",
            Mode::Hold(_) => "hold",
        }
    }

    /// The current goal point, if any (for the console and tests).
    pub fn goal_m(&self) -> Option<Vec2> {
        match &self.mode {
            Mode::Investigate(i) => Some(i.site),
            Mode::Hold(h) => Some(h.site),
            Mode::Sweep => self.redirect.or(self.goal),
        }
    }

    /// The operator's redirect target, while one is in force.
    pub fn redirect_m(&self) -> Option<Vec2> {
        self.redirect
    }

    /// The committed target, while the agent holds one.
    pub fn committed_m(&self) -> Option<Vec2> {
        match &self.mode {
            Mode::Hold(h) => Some(h.site),
            _ => None,
        }
    }

    /// While holding: when the hold (or its latest side) began, and since when the partner
    /// has been on station, sim seconds.
    pub fn hold_times_s(&self) -> Option<(f32, Option<f32>)> {
        match &self.mode {
            Mode::Hold(h) => Some((h.since_s, h.partner_close_since)),
            _ => None,
        }
    }

    /// Operator messages waiting for the planner's next turn (the planner is locked out
    /// while the reflex holds a motion target).
    pub fn operator_pending(&self) -> usize {
        self.pending_operator.len()
    }

    /// Planner turns taken.
    pub fn turns(&self) -> u32 {
        self.turns
    }

    /// The last tool the planner called.
    pub fn last_tool(&self) -> &str {
        &self.last_tool
    }

    fn arrival_radius(&self) -> f32 {
        if self.setup.robot == Sender::Uav {
            paper::ARRIVAL_RADIUS_UAV_M
        } else {
            paper::ARRIVAL_RADIUS_UGV_M
        }
    }

    fn partner_radius(&self) -> f32 {
        if self.setup.robot == Sender::Uav {
            paper::ARRIVAL_RADIUS_UGV_M
        } else {
            paper::ARRIVAL_RADIUS_UAV_M
        }
    }

    /// The z of a motion target: for the UAV its cruise altitude above the ground (its
    /// state and commands carry height above ground); the UGV's is ignored.
    fn target_z(&self, tick: &Tick<'_>) -> f32 {
        if self.setup.robot == Sender::Uav {
            self.law.altitude_m + self.climb_m
        } else {
            tick.state.position_m.z
        }
    }

    fn say(&self, tag: Tag, at: Option<Vec2>, body: String) -> Message {
        Message::new(self.setup.robot, tag, at, body)
    }

    /// One reflex tick (1 Hz).
    pub fn tick(&mut self, tick: &Tick<'_>) -> Act {
        let t = tick.t_s;
        let pos = tick.state.position_m;
        let me = pos.truncate();
        let mut act = Act {
            command: Command {
                target_m: pos,
                gimbal_decline_rad: self.law.camera_decline_rad,
            },
            outbox: Vec::new(),
            verify_at: None,
            events: Vec::new(),
        };
        if !(pos.is_finite() && t.is_finite()) {
            log::warn!("agent {}: non-finite state, holding", self.setup.robot);
            return act;
        }
        let goal_noun = self.setup.brief.goal.noun.clone();
        let sensing = self.sensing_radius_m();
        if let Some(obs) = tick.observation {
            self.belief.integrate(obs, &goal_noun, sensing, t);
        }
        self.read_messages(tick.messages, t);
        self.planner_turn(t, me, &mut act);

        // The reflex proper.
        let mode = std::mem::replace(&mut self.mode, Mode::Sweep);
        self.mode = match mode {
            Mode::Hold(h) => self.hold(h, tick, &mut act),
            Mode::Investigate(i) => self.investigate(i, tick, &mut act),
            Mode::Sweep => self.sweep(tick, &mut act),
        };
        self.broadcast_leads(t, &mut act);
        if self.role == Role::Triage || self.role == Role::Escort {
            self.blind_roles(tick, &mut act);
        }
        if t - self.last_heartbeat_s >= paper::HEARTBEAT_PERIOD_S {
            self.last_heartbeat_s = t;
            act.outbox.push(self.say(
                Tag::Position,
                Some(me),
                format!(
                    "{} at ({:.1}, {:.1}), {}",
                    self.setup.robot,
                    me.x,
                    me.y,
                    self.state_name()
                ),
            ));
        }
        self.drive_safely(tick, &mut act);
        act
    }

    fn read_messages(&mut self, messages: &[Message], t: f32) {
        let partner = if self.setup.robot == Sender::Uav {
            Sender::Ugv
        } else {
            Sender::Uav
        };
        for m in messages {
            if m.sender == Sender::Operator {
                self.pending_operator.push(m.clone());
                continue;
            }
            if m.sender != partner {
                continue;
            }
            let Some(p) = m.point_m else { continue };
            match m.tag {
                Some(Tag::Position) => self.partner_m = Some(p),
                Some(Tag::Lead) => {
                    let source = if self.setup.method == Method::Heroic
                        && self.setup.robot == Sender::Ugv
                        && self.law.blind
                    {
                        Source::Triage
                    } else {
                        Source::Partner
                    };
                    if !self.belief.blacklist.contains(p) {
                        self.candidates.push(Candidate { site: p, source });
                    }
                }
                Some(Tag::Converge) => {
                    self.candidates
                        .retain(|c| c.site.distance(p) > paper::BLACKLIST_RADIUS_M);
                    self.candidates.insert(
                        0,
                        Candidate {
                            site: p,
                            source: Source::Converge,
                        },
                    );
                }
                Some(Tag::NotFound) => {
                    self.belief.reject_site(p);
                    self.candidates
                        .retain(|c| c.site.distance(p) > paper::BLACKLIST_RADIUS_M);
                    self.inspected.push(p);
                }
                Some(Tag::Help) if self.setup.robot == Sender::Uav => {
                    self.guiding = Some((p, t));
                }
                Some(Tag::Guide)
                    if self.setup.robot == Sender::Ugv && !m.waypoints_m.is_empty() =>
                {
                    self.guide = Some((m.waypoints_m.clone(), 0));
                }
                _ => {}
            }
        }
    }

    fn planner_turn(&mut self, t: f32, me: Vec2, act: &mut Act) {
        let locked = !matches!(self.mode, Mode::Sweep);
        let due = t - self.last_turn_s >= TURN_PERIOD_S || !self.pending_operator.is_empty();
        if locked || !due || self.turns >= paper::MAX_PLANNER_TURNS {
            return;
        }
        self.last_turn_s = t;
        self.turns += 1;
        let messages = std::mem::take(&mut self.pending_operator);
        let ctx = PlannerContext {
            t_s: t,
            robot: self.setup.robot,
            position_m: me,
            messages: &messages,
            context: self.belief.context.objects(),
            disk: (self.setup.disk_centre_m, self.setup.disk_radius_m),
        };
        for tool in self.planner.turn(&ctx) {
            self.last_tool = tool.name().to_string();
            match &tool {
                Tool::DirectMove(p) => {
                    if self.redirect != Some(*p) {
                        act.events.push(AgentEvent::PlannerTool {
                            tool: tool.name().into(),
                            detail: format!("({:.1}, {:.1})", p.x, p.y),
                        });
                    }
                    self.redirect = Some(*p);
                }
                Tool::Strategize(s) | Tool::Broadcast(s) | Tool::ReportFinding(s) => {
                    act.events.push(AgentEvent::PlannerTool {
                        tool: tool.name().into(),
                        detail: s.clone(),
                    });
                }
                Tool::ScanArea => self.redirect = None,
                _ => {}
            }
        }
    }

    /// Picks the next lead, most trusted first.
    fn next_lead(&mut self, me: Vec2) -> Option<Candidate> {
        let blacklisted = |b: &Belief, p: Vec2| b.blacklist.contains(p);
        let inspected = |list: &[Vec2], p: Vec2| list.iter().any(|q| q.distance(p) < 3.0);
        // A partner's verified arrival first.
        if let Some(k) = self
            .candidates
            .iter()
            .position(|c| c.source == Source::Converge)
        {
            return Some(self.candidates.remove(k));
        }
        let uav_blind = self.setup.robot == Sender::Uav
            && self.law.blind
            && self.setup.method == Method::Heroic;
        // With a blind partner triaging, its container sites come before far sightings of
        // our own: only close, resolvable sightings jump the queue.
        let triage_first = self.setup.robot == Sender::Ugv
            && self.candidates.iter().any(|c| c.source == Source::Triage);
        if !uav_blind {
            // Own tracks: committable ones, or (on the ground) close sightings with boxes
            // tall enough to count.
            let ground = self.setup.robot == Sender::Ugv;
            let mut best: Option<(Vec2, f32)> = None;
            for track in self.belief.rays.tracks() {
                let Some(p) = track.position_m().map(|p| p.truncate()) else {
                    continue;
                };
                if blacklisted(&self.belief, p) || inspected(&self.inspected, p) {
                    continue;
                }
                let close =
                    ground && p.distance(me) < 12.0 && track.close_rays(12.0).next().is_some();
                if !(track.committable() && !triage_first || close) {
                    continue;
                }
                let score =
                    track.mean_confidence() * track.rays.len() as f32 - 0.01 * p.distance(me);
                if best.is_none_or(|(_, s)| score > s) {
                    best = Some((p, score));
                }
            }
            if let Some((p, _)) = best {
                return Some(Candidate {
                    site: p,
                    source: Source::Own,
                });
            }
        }
        if self.setup.robot == Sender::Ugv {
            // An operator redirect goes first: a partner's lead far from the redirect
            // target (and from the UGV) waits in the queue until the redirect is done.
            // (A console rule beyond the paper, which has no operator.)
            let redirect = self.redirect;
            let deferred = |c: &Candidate| {
                redirect.is_some_and(|r| {
                    c.site.distance(r) > REDIRECT_LEAD_RADIUS_M
                        && c.site.distance(me) > REDIRECT_LEAD_RADIUS_M
                })
            };
            let mut k = 0;
            while k < self.candidates.len() {
                let site = self.candidates[k].site;
                if blacklisted(&self.belief, site) || inspected(&self.inspected, site) {
                    self.candidates.remove(k);
                } else if deferred(&self.candidates[k]) {
                    k += 1;
                } else {
                    return Some(self.candidates.remove(k));
                }
            }
        }
        None
    }

    fn sweep(&mut self, tick: &Tick<'_>, act: &mut Act) -> Mode {
        let t = tick.t_s;
        let me = tick.state.position_m.truncate();
        if let Some(c) = self.next_lead(me) {
            act.events.push(AgentEvent::LeadTaken {
                site_m: c.site,
                source: c.source.name().into(),
            });
            let inv = Investigation {
                site: c.site,
                source: c.source,
                started_s: t,
                arrived_s: None,
                closest_m: f32::INFINITY,
                orbit_angle: (me - c.site).to_angle(),
                orbited: 0.0,
                next_orbit_s: t,
                confirmed: 0,
                rejected: 0,
                stalls: 0,
                approach_turn_rad: 0.0,
            };
            return self.investigate(inv, tick, act);
        }
        let target = self.idle_target(t, me, act);
        act.command.target_m = target.extend(self.target_z(tick));
        Mode::Sweep
    }

    /// Whether the current sweep goal has outlasted [`SWEEP_PATIENCE_S`] without the robot
    /// coming a metre closer (then it is given up, with an event).
    fn sweep_goal_stale(&mut self, t: f32, me: Vec2, act: &mut Act) -> bool {
        let Some(goal) = self.goal else {
            self.sweep_progress = None;
            return false;
        };
        let d = goal.distance(me);
        match &mut self.sweep_progress {
            Some((g, best, since)) if *g == goal => {
                if d < *best - 1.0 {
                    (*best, *since) = (d, t);
                }
                if t - *since < SWEEP_PATIENCE_S {
                    return false;
                }
            }
            _ => {
                self.sweep_progress = Some((goal, d, t));
                return false;
            }
        }
        self.sweep_progress = None;
        act.events
            .push(AgentEvent::SweepPointAbandoned { point_m: goal });
        true
    }

    /// The idle waypoint choice: the operator's redirect, else the method's chooser.
    fn idle_target(&mut self, t: f32, me: Vec2, act: &mut Act) -> Vec2 {
        if let Some(p) = self.redirect {
            if p.distance(me) < 3.0 {
                self.redirect = None;
            } else {
                return p;
            }
        }
        if self.role == Role::Escort {
            return self.escort_point(me);
        }
        let uav = self.setup.robot == Sender::Uav;
        let stale = self.sweep_goal_stale(t, me, act);
        match self.setup.method {
            Method::Random => {
                let reached =
                    stale || self.parked_short || self.goal.is_none_or(|g| g.distance(me) < 3.0);
                if reached {
                    self.goal = Some(sweep::random_goal(
                        &mut self.rng,
                        self.setup.disk_centre_m,
                        self.setup.disk_radius_m,
                    ));
                }
                self.goal.unwrap_or(me)
            }
            Method::Heroic if !uav => self.value_ordered_goal(me, stale),
            _ => self.lawn_goal(me, stale, act),
        }
    }

    fn lawn_goal(&mut self, me: Vec2, stale: bool, act: &mut Act) -> Vec2 {
        if self.lawn.is_empty() {
            return me;
        }
        if let Some(p) = self.lawn.get(self.lawn_next) {
            if p.distance(me) < 3.0 || ((self.parked_short || stale) && self.goal == Some(*p)) {
                self.lawn_next += 1;
            }
        }
        if self.lawn_next >= self.lawn.len() {
            // A full sweep found nothing: the nu-lowering rule, then sweep again.
            self.lawn_next = 0;
            self.lawn_laps += 1;
            if self.setup.method == Method::Heroic {
                if let Some(lowered) = self
                    .law
                    .after_empty_sweep(&crate::camera::Intrinsics::PAPER)
                {
                    self.law = lowered;
                    act.events.push(AgentEvent::NuLowered {
                        visible_fraction: lowered.inputs.visible_fraction,
                    });
                }
            }
        }
        let p = self.lawn.get(self.lawn_next).copied().unwrap_or(me);
        self.goal = Some(p);
        p
    }

    fn salience(&self, p: Vec2) -> f32 {
        let mut s = 1.0;
        for o in self.belief.context.objects() {
            if let Some((_, w)) = self.cue_prior.iter().find(|(l, _)| *l == o.label) {
                let d = o.position_m.distance(p);
                if d < 12.0 {
                    s += (w - 0.5).max(0.0) * (1.0 - d / 12.0);
                }
            }
        }
        s
    }

    fn value_ordered_goal(&mut self, me: Vec2, stale: bool) -> Vec2 {
        let unreachable = self.goal.filter(|_| self.parked_short || stale);
        for (i, p) in self.points.iter().enumerate() {
            if p.distance(me) < 2.5 || Some(*p) == unreachable {
                if let Some(v) = self.visited.get_mut(i) {
                    *v = true;
                }
            }
        }
        if let Some(g) = self.goal {
            if g.distance(me) >= 2.5
                && self
                    .points
                    .iter()
                    .zip(&self.visited)
                    .any(|(p, v)| *p == g && !v)
            {
                return g;
            }
        }
        if self.visited.iter().all(|v| *v) {
            self.visited.iter_mut().for_each(|v| *v = false);
        }
        let spacing = self.law.sweep_spacing_m.max(6.0);
        let choice = {
            let salience = |p: Vec2| self.salience(p);
            sweep::value_ordered(
                &self.points,
                &self.visited,
                me,
                &self.belief.grid,
                &salience,
                spacing,
            )
        };
        let g = choice
            .and_then(|i| self.points.get(i).copied())
            .unwrap_or(me);
        self.goal = Some(g);
        g
    }

    fn escort_point(&self, me: Vec2) -> Vec2 {
        match self.partner_m {
            Some(p) => {
                let away = (me - p).normalize_or(Vec2::X);
                p + away * paper::ESCORT_STANDOFF_M
            }
            None => me,
        }
    }

    fn investigate(&mut self, mut inv: Investigation, tick: &Tick<'_>, act: &mut Act) -> Mode {
        let t = tick.t_s;
        let me = tick.state.position_m.truncate();
        let uav = self.setup.robot == Sender::Uav;
        // Re-estimate the site from a track there.
        if let Some(track) = self
            .belief
            .rays
            .tracks()
            .iter()
            .filter(|tr| {
                tr.position_m().is_some_and(|p| {
                    p.truncate().distance(inv.site) < paper::VETO_EVIDENCE_RADIUS_M
                })
            })
            .max_by_key(|tr| tr.rays.len())
        {
            if let Some(p) = track.position_m() {
                if track.committable() || track.close_rays(GATE_CLOSE_RANGE_UGV_M).count() >= 2 {
                    inv.site = p.truncate();
                }
            }
        }
        let dist = me.distance(inv.site);
        inv.closest_m = inv.closest_m.min(dist);
        // Parked short of the approach point: as good as a stall (the site is walled in).
        if tick.stalled || (self.parked_short && dist > 3.4) {
            inv.stalls += 1;
            if inv.stalls == 2 && dist > paper::UNREACHED_RADIUS_M && self.can_ask_help(inv.site) {
                return self.ask_help(inv, t, act, "the route stalled twice");
            }
        }
        let radius = self.arrival_radius();
        if dist <= radius && inv.arrived_s.is_none() {
            inv.arrived_s = Some(t);
        }
        match tick.verdict {
            Some(Verdict::Confirmed) => inv.confirmed += 1,
            Some(Verdict::Rejected) => inv.rejected += 1,
            _ => {}
        }
        // Parked short on the way in: come in from another side. (Where a blind UAV can
        // guide, a stall asks it for a route instead; a [CONVERGE] is always worth it.)
        if self.parked_short && (inv.source == Source::Converge || !self.law.blind) {
            inv.approach_turn_rad += APPROACH_TURN_STEP_RAD;
        }
        // A partner's verified arrival is trusted: go and hold.
        if inv.source == Source::Converge {
            if dist <= 0.8 * radius {
                return self.start_hold(inv.site, t, act, false);
            }
            act.command.target_m =
                self.approach(inv.site, me, self.target_z(tick), inv.approach_turn_rad);
            return Mode::Investigate(inv);
        }
        // The arrival gate: (i) within radius, (ii) close-range support from two poses,
        // (iii) the verifier has confirmed and not since rejected.
        if dist <= radius {
            let range = if uav {
                self.law.r_max_m.max(radius)
            } else {
                GATE_CLOSE_RANGE_UGV_M
            };
            let near_site = |tr: &crate::belief::Track| {
                tr.position_m().is_some_and(|p| {
                    p.truncate().distance(inv.site) < paper::VETO_EVIDENCE_RADIUS_M
                })
            };
            let support = self.belief.rays.tracks().iter().any(|tr| {
                near_site(tr) && tr.close_support(range, inv.started_s, GATE_POSE_SEPARATION_M)
            });
            let evidence = self
                .belief
                .rays
                .tracks()
                .iter()
                .any(|tr| near_site(tr) && tr.close_rays(range).next().is_some());
            let verified = inv.confirmed > 0 && tick.verdict != Some(Verdict::Rejected);
            if support && verified {
                act.events.push(AgentEvent::Gate {
                    site_m: inv.site,
                    passed: true,
                    reason: "within radius, close support from two poses, verifier confirmed"
                        .into(),
                });
                return self.start_hold(inv.site, t, act, true);
            }
            // Ask the verifier only about a cluster there is close evidence for.
            if evidence {
                act.verify_at = Some(inv.site.extend(1.0));
                if inv.rejected >= 3 && inv.confirmed == 0 {
                    return self.give_up(inv, t, act, "the verifier rejected it three times");
                }
            }
        }
        if let Some(arrived) = inv.arrived_s {
            if t - arrived > paper::REFINE_WINDOW_S {
                return self.give_up(inv, t, act, "the refine window expired");
            }
            // A sighting that does not recur on arrival was a phantom: rule it out once the
            // verifier has rejected it and 25 s on site brought no fresh goal evidence.
            let fresh = self.belief.rays.tracks().iter().any(|tr| {
                tr.position_m().is_some_and(|p| {
                    p.truncate().distance(inv.site) < paper::VETO_EVIDENCE_RADIUS_M
                }) && tr.rays.iter().any(|r| r.t_s > t - 25.0)
            });
            if inv.source == Source::Own
                && t - arrived > 25.0
                && inv.rejected > 0
                && inv.confirmed == 0
                && !fresh
            {
                return self.give_up(inv, t, act, "the sighting did not recur on site");
            }
        } else if t - inv.started_s > LEAD_TIMEOUT_S {
            return self.give_up(inv, t, act, "could not reach the site");
        }
        // Motion: approach, then a micro-orbit for pose diversity.
        let z = self.target_z(tick);
        if uav {
            // Over the site, circle it so that rays come from more than one pose.
            if dist > 6.0 {
                act.command.target_m = inv.site.extend(z);
            } else {
                if t >= inv.next_orbit_s {
                    inv.orbit_angle += 0.8;
                    inv.next_orbit_s = t + 2.0;
                }
                act.command.target_m =
                    (inv.site + Vec2::from_angle(inv.orbit_angle) * 4.0).extend(z);
            }
        } else if dist > 3.4 && !(self.parked_short && inv.arrived_s.is_some()) {
            act.command.target_m = self.approach(inv.site, me, z, inv.approach_turn_rad);
        } else {
            // Close, or as close as the route gets (then orbit from here).
            // An orbit point the route cannot reach is skipped, not waited for.
            if t >= inv.next_orbit_s || self.parked_short {
                inv.orbit_angle += 0.7;
                inv.orbited += 0.7;
                inv.next_orbit_s = t + 3.0;
            }
            let sighted = self.belief.rays.tracks().iter().any(|tr| {
                tr.position_m().is_some_and(|p| {
                    p.truncate().distance(inv.site) < paper::VETO_EVIDENCE_RADIUS_M + 2.0
                }) && tr.rays.iter().any(|r| r.t_s >= inv.started_s)
            });
            if inv.orbited >= std::f32::consts::TAU && !sighted {
                return self.give_up(inv, t, act, "a full orbit saw nothing of the goal");
            }
            // Tight around a sighting; wide around a triaged container, whose victim may
            // be anywhere inside it.
            let radius = if inv.source == Source::Triage && inv.confirmed == 0 {
                5.0
            } else {
                2.8
            };
            act.command.target_m =
                (inv.site + Vec2::from_angle(inv.orbit_angle) * radius).extend(z);
        }
        Mode::Investigate(inv)
    }

    /// Where a goal-directed route ends: the point 2.5 m short of the site on the way in,
    /// or on a bearing turned `turn_rad` from it when the way in is blocked.
    fn approach(&self, site: Vec2, me: Vec2, z: f32, turn_rad: f32) -> Vec3 {
        if self.setup.robot == Sender::Uav {
            return site.extend(z);
        }
        let back = Vec2::from_angle(turn_rad).rotate((me - site).normalize_or(Vec2::X));
        (site + back * paper::HOLD_STANDOFF_M).extend(z)
    }

    /// Whether this robot may ask a blind UAV partner for a route.
    fn can_ask_help(&self, site: Vec2) -> bool {
        self.setup.robot == Sender::Ugv
            && self.law.blind
            && self.setup.method == Method::Heroic
            && !self
                .helped
                .iter()
                .any(|h| h.distance(site) < paper::TRIAGE_GRID_M)
    }

    /// [HELP]: ask the UAV for a route to `site` and keep at it for another window.
    fn ask_help(&mut self, mut inv: Investigation, t: f32, act: &mut Act, why: &str) -> Mode {
        self.helped.push(inv.site);
        act.outbox.push(self.say(
            Tag::Help,
            Some(inv.site),
            format!(
                "need a route to ({:.1}, {:.1}): {why}",
                inv.site.x, inv.site.y
            ),
        ));
        // One more, shorter try along the guide's route.
        inv.started_s = t - 0.5 * LEAD_TIMEOUT_S;
        inv.arrived_s = None;
        inv.stalls = 0;
        Mode::Investigate(inv)
    }

    fn give_up(&mut self, inv: Investigation, t: f32, act: &mut Act, why: &str) -> Mode {
        if inv.closest_m > paper::UNREACHED_RADIUS_M && self.can_ask_help(inv.site) {
            return self.ask_help(inv, t, act, why);
        }
        self.guide = None;
        act.events.push(AgentEvent::Gate {
            site_m: inv.site,
            passed: false,
            reason: why.into(),
        });
        self.inspected.push(inv.site);
        if inv.closest_m > paper::UNREACHED_RADIUS_M {
            act.outbox.push(self.say(
                Tag::Unreached,
                Some(inv.site),
                format!(
                    "could not get within {:.0} m of ({:.1}, {:.1}): {why}",
                    paper::UNREACHED_RADIUS_M,
                    inv.site.x,
                    inv.site.y
                ),
            ));
        } else {
            self.belief.reject_site(inv.site);
            act.outbox.push(self.say(
                Tag::NotFound,
                Some(inv.site),
                format!("nothing at ({:.1}, {:.1}): {why}", inv.site.x, inv.site.y),
            ));
        }
        Mode::Sweep
    }

    fn start_hold(&mut self, site: Vec2, t: f32, act: &mut Act, announce: bool) -> Mode {
        act.events.push(AgentEvent::HoldStarted { site_m: site });
        if announce {
            act.outbox.push(self.say(
                Tag::Converge,
                Some(site),
                format!(
                    "verified {} at ({:.1}, {:.1}); holding, come here",
                    self.setup.brief.goal.noun, site.x, site.y
                ),
            ));
        }
        Mode::Hold(Hold {
            site,
            since_s: t,
            faces: 0,
            next_face_s: t + 8.0,
            partner_close_since: None,
            complete_sent: false,
            first_bearing_rad: None,
            moves: 0,
        })
    }

    fn hold(&mut self, mut h: Hold, tick: &Tick<'_>, act: &mut Act) -> Mode {
        let t = tick.t_s;
        let me = tick.state.position_m.truncate();
        let z = self.target_z(tick);
        // The partner on station?
        let partner_close = self
            .partner_m
            .is_some_and(|p| p.distance(h.site) <= self.partner_radius());
        h.partner_close_since = if partner_close {
            h.partner_close_since.or(Some(t))
        } else {
            None
        };
        let fresh = self
            .belief
            .rays
            .tracks()
            .iter()
            .filter(|tr| {
                tr.position_m()
                    .is_some_and(|p| p.truncate().distance(h.site) < paper::VETO_EVIDENCE_RADIUS_M)
            })
            .flat_map(|tr| tr.rays.iter())
            .filter(|r| r.t_s > t - paper::VETO_NOTHING_S)
            .count();
        let veto = if h
            .partner_close_since
            .is_some_and(|s| t - s >= paper::VETO_COLOCATED_S)
        {
            Some("partner co-located 20 s without success")
        } else if t - h.since_s >= HOLD_CAP_S {
            Some("hold clock cap")
        } else if t - h.since_s >= paper::VETO_NOTHING_S && h.faces >= 2 && fresh == 0 {
            Some("nothing detected for 30 s after facing the site twice")
        } else {
            None
        };
        // Co-located without success: the hold may stand off the wrong side of the goal (a
        // church's centre lies across its nave from where the robots stand). The UGV first
        // parks on the far side, then on either flank, with the UAV over it, before either
        // gives the site up. (Beyond the paper.)
        let colocated = veto.is_some_and(|why| why.starts_with("partner co-located"));
        // With several victims named, a failed co-location is more likely another victim
        // than a badly placed hold: move on.
        let single = self.setup.brief.victim_count.is_none_or(|n| n <= 1);
        if colocated && single && (h.moves as usize) < HOLD_SIDES.len() {
            let first = *h
                .first_bearing_rad
                .get_or_insert((me - h.site).normalize_or(Vec2::X).to_angle());
            let bearing = first + HOLD_SIDES[h.moves as usize];
            h.moves += 1;
            h.partner_close_since = None;
            h.since_s = t;
            // The UGV parks on another side; the UAV keeps station over the UGV.
            if self.setup.robot == Sender::Ugv {
                act.events.push(AgentEvent::HoldMoved {
                    site_m: h.site,
                    bearing_rad: bearing,
                });
            }
        } else if let Some(why) = veto {
            act.events.push(AgentEvent::Vetoed {
                site_m: h.site,
                reason: why.into(),
            });
            self.belief.reject_site(h.site);
            self.inspected.push(h.site);
            act.outbox.push(self.say(
                Tag::NotFound,
                Some(h.site),
                format!("released hold at ({:.1}, {:.1}): {why}", h.site.x, h.site.y),
            ));
            return Mode::Sweep;
        }
        if h.partner_close_since
            .is_some_and(|s| t - s >= paper::DWELL_S)
            && !h.complete_sent
        {
            h.complete_sent = true;
            act.outbox.push(self.say(
                Tag::MissionComplete,
                Some(h.site),
                "both robots on station".into(),
            ));
        }
        // Park at the standoff on the ray from the target; turn to face it now and then.
        if self.setup.robot == Sender::Uav {
            let over = match self.partner_m {
                Some(p) if h.moves > 0 && p.distance(h.site) <= self.partner_radius() => p,
                _ => h.site,
            };
            act.command.target_m = over.extend(z);
        } else {
            let mut dir = h
                .park_bearing_rad()
                .map_or((me - h.site).normalize_or(Vec2::X), Vec2::from_angle);
            if t >= h.next_face_s {
                h.faces += 1;
                h.next_face_s = t + 8.0;
                dir = Vec2::from_angle(
                    dir.to_angle() + if h.faces.is_multiple_of(2) { 0.5 } else { -0.5 },
                );
            }
            let park = h.site + dir * paper::HOLD_STANDOFF_M;
            let target = if park.distance(me) < 0.3 {
                me + (h.site - me).normalize_or(Vec2::X) * 0.25
            } else {
                park
            };
            act.command.target_m = target.extend(z);
        }
        Mode::Hold(h)
    }

    /// The UAV broadcasts each committable track once as a [LEAD] (searcher only).
    fn broadcast_leads(&mut self, _t: f32, act: &mut Act) {
        if self.setup.robot != Sender::Uav || self.role != Role::Searcher {
            return;
        }
        let goal = self.setup.brief.goal.noun.clone();
        let mut new = Vec::new();
        for track in self.belief.rays.tracks() {
            if !track.committable() || self.broadcast_tracks.contains(&track.id) {
                continue;
            }
            if let Some(p) = track.position_m() {
                if !self.belief.blacklist.contains(p.truncate()) {
                    new.push((track.id, p.truncate(), track.sigma_m, track.rays.len()));
                }
            }
        }
        for (id, p, sigma, n) in new {
            self.broadcast_tracks.push(id);
            act.outbox.push(self.say(
                Tag::Lead,
                Some(p),
                format!("{goal} triangulated from {n} rays, sigma {sigma:.1} m"),
            ));
        }
    }

    /// The blind UAV: aerial triage (one container site per 25 s on a 6 m grid, ranked by
    /// the cue prior), then escort at 8 m from the UGV.
    fn blind_roles(&mut self, tick: &Tick<'_>, act: &mut Act) {
        let t = tick.t_s;
        if matches!(self.mode, Mode::Hold(_) | Mode::Investigate(_)) {
            return;
        }
        if let Some((site, since)) = self.guiding {
            self.route_guide(site, since, tick, act);
            return;
        }
        let survey_done = self.lawn_next + 1 >= self.lawn.len() || self.lawn_laps > 0;
        if t - self.last_triage_s >= paper::TRIAGE_LEAD_PERIOD_S {
            let grid = paper::TRIAGE_GRID_M;
            let mut best: Option<(Vec2, f32, String)> = None;
            for o in self.belief.context.objects() {
                let Some((_, w)) = self.cue_prior.iter().find(|(l, _)| *l == o.label) else {
                    continue;
                };
                if *w < 1.0 {
                    continue;
                }
                let site = (o.position_m / grid).round() * grid;
                if self.flagged.iter().any(|f| f.distance(site) < grid)
                    || self.belief.blacklist.contains(site)
                {
                    continue;
                }
                // Containers inside containers first (rubble within a collapsed house).
                let nested: f32 = self
                    .belief
                    .context
                    .objects()
                    .iter()
                    .filter(|q| q.label != o.label && q.position_m.distance(o.position_m) < 12.0)
                    .filter_map(|q| {
                        self.cue_prior
                            .iter()
                            .find(|(l, _)| *l == q.label)
                            .map(|(_, w)| *w)
                    })
                    .filter(|w| *w >= 1.0)
                    .sum();
                // Until the survey has seen the whole disk, flag only nested containers.
                if !survey_done && nested <= 0.0 {
                    continue;
                }
                let score = w * (1.0 + 0.1 * (o.count as f32).min(10.0)) + 0.5 * nested;
                if best.as_ref().is_none_or(|(_, s, _)| score > *s) {
                    best = Some((site, score, o.label.clone()));
                }
            }
            if let Some((site, _, label)) = best {
                self.last_triage_s = t;
                self.flagged.push(site);
                act.outbox.push(self.say(
                    Tag::Lead,
                    Some(site),
                    format!(
                        "triage: {label} at ({:.0}, {:.0}) may hide the {}",
                        site.x, site.y, self.setup.brief.goal.noun
                    ),
                ));
            }
        }
        let want = if !self.flagged.is_empty()
            && (survey_done || t - self.last_triage_s < 20.0)
            && self.partner_m.is_some()
        {
            Role::Escort
        } else {
            Role::Triage
        };
        if want != self.role {
            self.role = want;
            act.events.push(AgentEvent::RoleChanged { role: want });
        }
    }

    /// The route guide: hover over the site while the depth camera fills the height map,
    /// then plan from the UGV to the site and answer [GUIDE] with the waypoints.
    fn route_guide(&mut self, site: Vec2, since: f32, tick: &Tick<'_>, act: &mut Act) {
        let t = tick.t_s;
        act.command.target_m = site.extend(self.target_z(tick));
        let over = tick.state.position_m.truncate().distance(site) < 3.0;
        if !(over && t - since >= 6.0) && t - since < 60.0 {
            return;
        }
        self.guiding = None;
        let Some(from) = self.partner_m else { return };
        let Some(path) = self.route_search.plan(&self.belief.height_map, from, site) else {
            act.events.push(AgentEvent::PlannerTool {
                tool: "route_guide".into(),
                detail: format!("no route to ({:.1}, {:.1})", site.x, site.y),
            });
            return;
        };
        let mut waypoints: Vec<Vec2> = path.iter().step_by(6).copied().collect();
        if let Some(last) = path.last() {
            waypoints.push(*last);
        }
        waypoints.truncate(16);
        act.events.push(AgentEvent::PlannerTool {
            tool: "route_guide".into(),
            detail: format!(
                "{} waypoints to ({:.1}, {:.1})",
                waypoints.len(),
                site.x,
                site.y
            ),
        });
        let mut m = self.say(
            Tag::Guide,
            waypoints.first().copied(),
            format!("route to ({:.1}, {:.1}) around what I see", site.x, site.y),
        );
        m.waypoints_m = waypoints;
        act.outbox.push(m);
    }

    /// The UGV's wedge escape: keeps the breadcrumbs, notices when it has stayed within
    /// [`WEDGE_RADIUS_M`] for [`WEDGE_WINDOW_S`] while bound for a goal farther off (outside
    /// holds), and then retraces the trail until [`ESCAPE_DISTANCE_M`] from the wedge: the
    /// way it came is the one way it knows it can go. Returns whether it is escaping (the
    /// command is set).
    fn escape_wedge(&mut self, tick: &Tick<'_>, act: &mut Act) -> bool {
        let t = tick.t_s;
        let me = tick.state.position_m.truncate();
        if self.trail.back().is_none_or(|c| c.distance(me) >= 1.0) {
            self.trail.push_back(me);
            if self.trail.len() > TRAIL_LEN {
                self.trail.pop_front();
            }
        }
        self.recent.push_back((t, me));
        while self
            .recent
            .front()
            .is_some_and(|(t0, _)| t - *t0 > WEDGE_WINDOW_S)
        {
            self.recent.pop_front();
        }
        if t < self.trapped_until_s {
            act.command.target_m = tick.state.position_m;
            return true;
        }
        if let Some((path, next, until, from)) = &mut self.escape {
            while path.get(*next).is_some_and(|w| w.distance(me) < 1.0) {
                *next += 1;
            }
            match path.get(*next) {
                Some(w) if t < *until => {
                    act.command.target_m = w.extend(tick.state.position_m.z);
                    return true;
                }
                _ => {
                    if from.distance(me) < TRAPPED_MOVE_M {
                        self.trapped_until_s = t + TRAPPED_WAIT_S;
                        act.events.push(AgentEvent::Trapped { at_m: me });
                    }
                    self.escape = None;
                    self.recent.clear();
                    self.route = None;
                    return false;
                }
            }
        }
        let bound_elsewhere = act.command.target_m.truncate().distance(me) > 3.0;
        let spanned = self
            .recent
            .front()
            .is_some_and(|(t0, _)| t - *t0 >= WEDGE_WINDOW_S - 0.5);
        let wedged = !matches!(self.mode, Mode::Hold(_))
            && bound_elsewhere
            && spanned
            && self
                .recent
                .iter()
                .all(|(_, p)| p.distance(me) <= WEDGE_RADIUS_M);
        if !wedged {
            return false;
        }
        // Back along the trail, newest first, to the first crumb far enough away.
        let mut path = Vec::new();
        for c in self.trail.iter().rev() {
            path.push(*c);
            if c.distance(me) >= ESCAPE_DISTANCE_M {
                break;
            }
        }
        let Some(&to) = path.last().filter(|c| c.distance(me) >= ESCAPE_DISTANCE_M) else {
            self.recent.clear();
            return false;
        };
        act.events.push(AgentEvent::WedgeEscape {
            from_m: me,
            to_m: to,
        });
        self.escape = Some((path, 0, t + ESCAPE_TIMEOUT_S, me));
        self.escape_wedge(tick, act)
    }

    /// Stall watchdog and wedge back-off for the UGV; altitude for the UAV.
    fn drive_safely(&mut self, tick: &Tick<'_>, act: &mut Act) {
        let t = tick.t_s;
        let pos = tick.state.position_m;
        if self.setup.robot == Sender::Uav {
            if tick.stalled {
                // Blocked in flight: back off a little (it may be wedged under a crown,
                // where climbing alone cannot help) and climb over it.
                self.uav_last_stall_s = t;
                if self.law.altitude_m + self.climb_m < UAV_MAX_ALTITUDE_M {
                    self.climb_m += UAV_CLIMB_STEP_M;
                    act.events.push(AgentEvent::Climbed {
                        altitude_m: self.law.altitude_m + self.climb_m,
                    });
                }
                let back = Vec2::from_angle(tick.state.heading_rad + std::f32::consts::PI);
                self.backoff_target = pos.truncate() + back * 3.0;
                self.backoff_until_s = t + 2.0;
            } else if self.climb_m > 0.0 && t - self.uav_last_stall_s >= UAV_DESCEND_AFTER_S {
                // Clear for a while: come back down toward the law's altitude, where the
                // detector resolves the goal (a climb is a detour, not a new cruise).
                self.climb_m = (self.climb_m - UAV_CLIMB_STEP_M).max(0.0);
                self.uav_last_stall_s = t;
                act.events.push(AgentEvent::Climbed {
                    altitude_m: self.law.altitude_m + self.climb_m,
                });
            }
            if t < self.backoff_until_s {
                act.command.target_m = self.backoff_target.extend(0.0);
            }
            act.command.target_m.z = self.law.altitude_m + self.climb_m;
            return;
        }
        self.parked_short = false;
        if self.escape_wedge(tick, act) {
            return;
        }
        if tick.stalled && t >= self.backoff_until_s {
            // Mark the cell ahead blocked, back off, then try to one side.
            let ahead = pos.truncate() + Vec2::from_angle(tick.state.heading_rad) * 0.8;
            self.belief.height_map.mark_blocked(ahead);
            self.detours += 1;
            let side = if self.detours.is_multiple_of(2) {
                1.2
            } else {
                -1.2
            };
            let back = Vec2::from_angle(tick.state.heading_rad + std::f32::consts::PI + side * 0.4);
            self.backoff_target =
                pos.truncate() + back * 2.0 + Vec2::from_angle(tick.state.heading_rad + side) * 2.5;
            self.backoff_until_s = t + 4.0;
        }
        if t < self.backoff_until_s {
            act.command.target_m = self.backoff_target.extend(pos.z);
            return;
        }
        let me = pos.truncate();
        // A [GUIDE] is advice: follow its waypoints while investigating, then our own route.
        if let (Some((waypoints, next)), Mode::Investigate(_)) = (&mut self.guide, &self.mode) {
            while waypoints.get(*next).is_some_and(|w| w.distance(me) < 1.0) {
                *next += 1;
            }
            if let Some(w) = waypoints.get(*next) {
                act.command.target_m = w.extend(pos.z);
            } else {
                self.guide = None;
            }
        }
        // Route around what the height map knows when the straight line is blocked.
        let goal = act.command.target_m.truncate();
        let map = &self.belief.height_map;
        if goal.distance(me) < 1.0 || !route::segment_blocked(map, me, goal) {
            self.route = None;
            return;
        }
        let stale = self.route.as_ref().is_none_or(|(g, path)| {
            g.distance(goal) > ROUTE_KEEP_GOAL_SHIFT_M
                || path
                    .windows(2)
                    .any(|w| route::segment_blocked(map, w[0], w[1]))
        });
        // A search that just failed for this goal is not run again at once: the map
        // changes little in a second, and a failing search expands every cell in reach.
        let failed_lately = self.route_failed.is_some_and(|(g, when)| {
            g.distance(goal) <= ROUTE_KEEP_GOAL_SHIFT_M && t - when < ROUTE_RETRY_S
        });
        if stale && !failed_lately {
            self.route = self.route_search.plan(map, me, goal).map(|p| (goal, p));
            self.route_failed = self.route.is_none().then_some((goal, t));
        }
        if let Some((_, path)) = &self.route {
            if let Some(next) = route::lookahead(map, path, me, 3.0) {
                act.command.target_m = next.extend(pos.z);
            }
        }
        self.parked_short = goal.distance(me) > PARKED_SHORT_GOAL_M
            && act.command.target_m.truncate().distance(me) < PARKED_SHORT_STEP_M;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agent(robot: Sender, brief: &str) -> Agent {
        let (brief, law) = ScaleLaw::from_text(brief).unwrap();
        Agent::new(AgentSetup {
            robot,
            brief,
            law,
            disk_centre_m: Vec2::ZERO,
            disk_radius_m: 40.0,
            method: Method::Heroic,
            seed: 1,
        })
    }

    fn tick_at(agent: &mut Agent, t: f32, p: Vec3, messages: &[Message]) -> Act {
        agent.tick(&Tick {
            t_s: t,
            state: RobotState {
                position_m: p,
                heading_rad: 0.0,
            },
            observation: None,
            messages,
            stalled: false,
            verdict: None,
        })
    }

    #[test]
    fn roles_follow_the_blind_bit() {
        assert_eq!(
            agent(Sender::Uav, "Find the church.").role(),
            Role::Searcher
        );
        assert_eq!(
            agent(
                Sender::Uav,
                "Find the person trapped in the collapsed house."
            )
            .role(),
            Role::Triage
        );
        assert_eq!(agent(Sender::Ugv, "Find the church.").role(), Role::Ground);
    }

    /// Only a robot that may plan a ground route keeps a height map: the UGV and a blind
    /// UAV (the route guide). A searcher UAV stays a searcher whatever it is told (a
    /// [HELP], empty sweeps that lower nu), so its map would never be read.
    #[test]
    fn only_route_planners_keep_a_height_map() {
        let blind = agent(
            Sender::Uav,
            "Find the person trapped in the collapsed house.",
        );
        assert!(blind.belief.keeps_height_map);
        assert!(
            agent(Sender::Ugv, "Find the church.")
                .belief
                .keeps_height_map
        );
        let mut searcher = agent(Sender::Uav, "Find the church.");
        assert!(!searcher.belief.keeps_height_map);
        let help = Message::new(Sender::Ugv, Tag::Help, Some(Vec2::new(5.0, 5.0)), "stuck");
        for t in 0..3000 {
            let heard = if t % 50 == 0 {
                vec![help.clone()]
            } else {
                Vec::new()
            };
            let p = Vec3::new((t % 80) as f32 - 40.0, ((t / 80) % 80) as f32 - 40.0, 20.0);
            tick_at(&mut searcher, t as f32, p, &heard);
            assert_eq!(searcher.role(), Role::Searcher, "t = {t}");
        }
        assert!(!searcher.belief.keeps_height_map);
    }

    #[test]
    fn heartbeats_every_eight_seconds() {
        let mut a = agent(Sender::Ugv, "Find the church.");
        let beats: usize = (0..40)
            .map(|t| {
                tick_at(&mut a, t as f32, Vec3::ZERO, &[])
                    .outbox
                    .iter()
                    .filter(|m| m.tag == Some(Tag::Position))
                    .count()
            })
            .sum();
        assert_eq!(beats, 5);
    }

    #[test]
    fn a_partner_converge_pre_empts_the_sweep() {
        let mut a = agent(Sender::Ugv, "Find the church.");
        tick_at(&mut a, 0.0, Vec3::ZERO, &[]);
        let msg = Message::new(
            Sender::Uav,
            Tag::Converge,
            Some(Vec2::new(20.0, 5.0)),
            "verified church, holding",
        );
        let act = tick_at(&mut a, 1.0, Vec3::ZERO, &[msg]);
        assert_eq!(a.state_name(), "investigate");
        assert!(
            act.command
                .target_m
                .truncate()
                .distance(Vec2::new(20.0, 5.0))
                < 3.0
        );
    }

    #[test]
    fn an_operator_redirect_changes_the_next_goal() {
        let mut a = agent(Sender::Ugv, "Find the church.");
        tick_at(&mut a, 0.0, Vec3::ZERO, &[]);
        let before = a.goal_m();
        let msg = Message {
            tag: None,
            ..Message::new(
                Sender::Operator,
                Tag::Lead,
                None,
                "search the north-east corner first",
            )
        };
        let act = tick_at(&mut a, 1.0, Vec3::ZERO, &[msg]);
        let after = a.goal_m().unwrap();
        assert_ne!(before, Some(after));
        assert!(after.x > 15.0 && after.y > 15.0, "{after}");
        assert!(act
            .events
            .iter()
            .any(|e| matches!(e, AgentEvent::PlannerTool { .. })));
    }

    #[test]
    fn a_sweep_point_never_neared_is_given_up() {
        // A UGV held at a wall (its position never changes) gives up its sweep point after
        // the patience, once, and makes for another; a UGV still closing in does not.
        let mut a = agent(Sender::Ugv, "Find the person.");
        let here = Vec3::new(-30.0, -30.0, 0.0);
        tick_at(&mut a, 0.0, here, &[]);
        let first = a.goal_m();
        assert!(first.is_some());
        let mut abandoned = Vec::new();
        for k in 1..=40 {
            let act = tick_at(&mut a, k as f32, here, &[]);
            for e in &act.events {
                if let AgentEvent::SweepPointAbandoned { point_m } = e {
                    abandoned.push((k, *point_m));
                }
            }
        }
        assert_eq!(abandoned.len(), 1, "{abandoned:?}");
        let (when, point) = abandoned[0];
        assert_eq!(Some(point), first);
        assert!((SWEEP_PATIENCE_S as i32..=SWEEP_PATIENCE_S as i32 + 1).contains(&when));
        assert_ne!(a.goal_m(), first);

        let mut b = agent(Sender::Ugv, "Find the person.");
        tick_at(&mut b, 0.0, here, &[]);
        let goal = b.goal_m().unwrap_or_default();
        for k in 1..=40 {
            // A metre closer every few seconds: slow progress is progress.
            let p = here
                .truncate()
                .lerp(goal, (k / 3) as f32 * 1.2 / here.truncate().distance(goal));
            let act = tick_at(&mut b, k as f32, p.extend(0.0), &[]);
            assert!(!act
                .events
                .iter()
                .any(|e| matches!(e, AgentEvent::SweepPointAbandoned { .. })));
        }
    }

    #[test]
    fn a_wedged_ugv_retraces_its_trail() {
        // Ten metres east along y = -20, then held at a wall for a minute while its sweep
        // goal lies elsewhere: once the wedge window has passed it makes back along the
        // way it came, to a crumb six metres off.
        let mut a = agent(Sender::Ugv, "Find the person.");
        let mut t = 0.0;
        for k in 0..=10 {
            tick_at(&mut a, t, Vec3::new(-30.0 + k as f32, -20.0, 0.0), &[]);
            t += 1.0;
        }
        let wall = Vec3::new(-20.0, -20.0, 0.0);
        let mut escape = None;
        for _ in 0..60 {
            let act = tick_at(&mut a, t, wall, &[]);
            for e in &act.events {
                if let AgentEvent::WedgeEscape { from_m, to_m } = e {
                    escape = Some((t, *from_m, *to_m, act.command.target_m.truncate()));
                }
            }
            if escape.is_some() {
                break;
            }
            t += 1.0;
        }
        let Some((when, from, to, target)) = escape else {
            panic!("no escape");
        };
        // (The last two metres of the approach count as time at the wall.)
        assert!(when >= 10.0 + WEDGE_WINDOW_S - 3.0, "escaped at {when} s");
        assert_eq!(from, wall.truncate());
        assert!(
            to.distance(from) >= 6.0 && (to.y + 20.0).abs() < 1e-4,
            "{to}"
        );
        // The first crumb back toward it, on the trail.
        assert!(
            target.x < wall.x && (target.y + 20.0).abs() < 1e-4,
            "{target}"
        );
        // Held fast: the escape runs out without moving it, and it stands still a while.
        let mut trapped = None;
        for _ in 0..40 {
            t += 1.0;
            let act = tick_at(&mut a, t, wall, &[]);
            if act
                .events
                .iter()
                .any(|e| matches!(e, AgentEvent::Trapped { .. }))
            {
                trapped = Some(t);
                break;
            }
        }
        let Some(since) = trapped else {
            panic!("never trapped");
        };
        assert!(
            since >= when + 29.0,
            "trapped at {since} s, escape at {when} s"
        );
        for _ in 0..10 {
            t += 1.0;
            let act = tick_at(&mut a, t, wall, &[]);
            assert_eq!(act.command.target_m.truncate(), wall.truncate());
        }
    }
}
