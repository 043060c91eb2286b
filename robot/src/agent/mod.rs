//! The agent stack each robot runs, identical for both (paper, Sec. "Methodology"). An
//! agent sees only its own pose, its observations and its messages.
//!
//! One [`Agent::tick`] (1 Hz) runs its stages in a fixed order, each handed what it reads
//! and writes:
//!
//! 1. the observation into the [`Belief`];
//! 2. delivered messages ([`comms`]) to the state that owns them;
//! 3. a planner turn ([`turns`]), unless the reflex holds a motion target (HEROIC only:
//!    the baselines have no turn loop);
//! 4. the reflex ([`reflex`]): sweep, investigate (the arrival [`reflex::gate`]) or hold
//!    (the [`reflex::veto`]es);
//! 5. the UAV searcher's [LEAD]s ([`leads`]) and the blind UAV's roles ([`blind`]);
//! 6. the [POSITION] heartbeat;
//! 7. the motion command ([`motion`]), the one place it is decided.
//!
//! Where a new rule goes: its number in [`tuning`], its state in the sub-state that owns it,
//! its test beside it.

mod blind;
mod canopy;
mod comms;
pub mod cue_prior;
pub mod explore;
pub mod io;
mod leads;
mod link;
mod me;
pub mod motion;
pub mod planner;
pub mod reflex;
pub mod setup;
pub mod status;
pub mod tuning;
pub mod turns;

#[cfg(test)]
mod tests;

use glam::{Vec2, Vec3};

pub use io::{Act, AgentEvent, Command, RobotState, Tick};
pub use link::LinkStatus;
pub use motion::route;
pub use planner::{rank_by_word_overlap, Planner, PlannerContext, ScriptedPlanner, Tool};
pub use setup::{Ablation, Ablations, AgentSetup, Method, Role};
pub use status::AgentStatus;
pub use tuning::{SWEEP_PATIENCE_S, WEDGE_RADIUS_M, WEDGE_WINDOW_S};
pub use turns::{TurnAnswer, TurnFailure, TurnRequest};

use self::blind::{BlindInputs, BlindUav};
use self::canopy::CanopyGauge;
use self::comms::{Heard, Heartbeat};
use self::explore::semgraph::GraphBroadcast;
use self::io::Said;
use self::leads::LeadQueue;
use self::link::LinkWatch;
use self::me::Me;
use self::motion::Pilot;
use self::reflex::sweep::Sweeper;
use self::reflex::{Idle, Intent, Mode, Reflex, ReflexCtx};
use self::turns::context::TurnState;
use self::turns::TurnLoop;
use crate::belief::Belief;
use crate::perception::{Observation, Verdict};
use crate::protocol::Sender;
use crate::scale_law::ScaleLaw;

/// One robot's agent.
pub struct Agent {
    setup: AgentSetup,
    /// The robot's evidential belief.
    pub belief: Belief,
    parts: Parts,
}

/// The agent's sub-states besides its belief, each owned by the stage that writes it.
struct Parts {
    /// The scale law in force (the nu-lowering rule may re-derive it).
    law: ScaleLaw,
    turns: TurnLoop,
    /// Context-class weights from the planner's cue prior.
    cue_prior: Vec<(String, f32)>,
    reflex: Reflex,
    sweeper: Sweeper,
    leads: LeadQueue,
    /// The partner's last [POSITION].
    partner_m: Option<Vec2>,
    /// The partner link: last heard, silent, the UAV's relay leg.
    link: LinkWatch,
    heartbeat: Heartbeat,
    /// SemGraph-LLM's UAV: the object-graph nodes it has broadcast.
    graph: GraphBroadcast,
    /// The operator's redirect target, while one is in force.
    redirect: Option<Vec2>,
    /// The point the last tick asked the verifier about (this tick's answer is about it).
    asked_m: Option<Vec2>,
    /// The blind UAV's roles (only a UAV that starts blind has them).
    blind: Option<BlindUav>,
    /// The UAV's canopy gauge (canopy briefs only).
    canopy: Option<CanopyGauge>,
    pilot: Pilot,
}

impl Agent {
    /// An agent for `setup`, with the default scripted planner.
    pub fn new(setup: AgentSetup) -> Self {
        Self::with_planner(setup, Box::new(ScriptedPlanner::default()))
    }

    /// An agent with a given inline planner.
    pub fn with_planner(setup: AgentSetup, planner: Box<dyn Planner>) -> Self {
        // The cue prior is HEROIC's alone (paper, Sec. "Comparison Methods").
        let cue_prior = match (&setup.cue_prior, setup.method) {
            (_, m) if m != Method::Heroic => Vec::new(),
            (Some(written), _) => written.clone(),
            (None, _) => planner.cue_prior(&setup.brief),
        };
        Self::assemble(setup, TurnLoop::new(planner), cue_prior)
    }

    /// An agent whose turns an external planner (a language model the mission runner
    /// calls) answers: each tick that starts a turn hands out a
    /// [`TurnRequest`](Act::turn_request), and [`Agent::answer_turn`] or
    /// [`Agent::turn_failed`] brings the answer back. The cue prior is the one the model
    /// wrote ([`AgentSetup::cue_prior`]), else the scripted planner's documented table.
    pub fn with_external_planner(setup: AgentSetup) -> Self {
        let cue_prior = match (&setup.cue_prior, setup.method) {
            (_, m) if m != Method::Heroic => Vec::new(),
            (Some(written), _) => written.clone(),
            (None, _) => ScriptedPlanner::default().cue_prior(&setup.brief),
        };
        Self::assemble(setup, TurnLoop::external(), cue_prior)
    }

    /// The agent of `setup` with its turn loop and cue prior.
    fn assemble(setup: AgentSetup, turns: TurnLoop, cue_prior: Vec<(String, f32)>) -> Self {
        let role = setup.initial_role();
        let mut belief = Belief::new(setup.disk_centre_m, setup.disk_radius_m);
        // A searcher UAV stays one (only the blind roles change, between themselves) and
        // never guides a route, the one use a UAV has for heights: it keeps no height map.
        belief.keeps_height_map = role != Role::Searcher;
        belief.goal_half_depth_m = 0.5 * setup.brief.goal.depth_m;
        if setup.ablated(Ablation::NoRayBelief) {
            belief.rays = crate::belief::RayTracker::single_view();
        }
        let parts = Parts {
            law: setup.law,
            turns,
            cue_prior,
            reflex: Reflex::default(),
            sweeper: Sweeper::new(&setup, role),
            leads: LeadQueue::default(),
            partner_m: None,
            link: LinkWatch::default(),
            heartbeat: Heartbeat::default(),
            graph: GraphBroadcast::default(),
            redirect: None,
            asked_m: None,
            blind: (role == Role::Triage).then(BlindUav::default),
            canopy: (setup.is_uav() && setup.law.inputs.canopy).then(CanopyGauge::default),
            pilot: Pilot::for_robot(&setup),
        };
        Self {
            setup,
            belief,
            parts,
        }
    }

    /// One reflex tick (1 Hz): the stages in their order.
    pub fn tick(&mut self, tick: &Tick<'_>) -> Act {
        let gimbal_decline_rad = self.parts.law.camera_decline_rad;
        let position_m = tick.state.position_m;
        if !(position_m.is_finite() && tick.t_s.is_finite()) {
            log::warn!("agent {}: non-finite state, holding", self.setup.robot);
            let command = Command {
                target_m: position_m,
                gimbal_decline_rad,
                yaw_rad: None,
            };
            return Said::default().into_act(command);
        }
        let sensing_radius_m = self.sensing_radius_m();
        let role = self.role();
        let mut me = Me::new(&self.setup, tick);
        let (belief, parts) = (&mut self.belief, &mut self.parts);
        let mut said = Said::default();
        belief.goal_visible_height_m = parts.law.visible_height_m;
        if let Some(obs) = tick.observation {
            belief.integrate(obs, me.goal_noun(), sensing_radius_m, me.t_s);
            parts.measure_canopy(obs, &me, &mut said);
        }
        for m in tick.messages {
            if me.heroic() && m.sender == me.partner() {
                parts.turns.hear_peer(m);
            }
            if let Some(heard) = comms::hear(m, &me, &parts.law) {
                parts.deliver(heard, &me, belief, &mut said);
            }
        }
        parts
            .link
            .hear(tick.messages, tick.partner_heard, &me, &mut said);
        me.partner_silent = parts.link.silent();
        // The baselines have no turn loop (paper, Sec. "Comparison Methods": "the
        // published methods have none").
        if me.heroic() {
            let state = TurnState {
                role,
                reflex: parts.reflex.state_name(),
                locked: parts.reflex.busy(),
                hold_m: match &parts.reflex.mode {
                    Mode::Hold(h) => Some(h.site_m),
                    _ => None,
                },
                leads_queued: parts.leads.queued(),
                belief,
                partner_m: parts.partner_m,
                heading_to_m: parts.redirect,
            };
            let law = parts.law;
            (parts.turns).take(&me, &law, &state, &mut parts.redirect, &mut said);
        }
        let answer = tick.verdict.zip(parts.asked_m.take());
        let intent = parts.reflex_step(&me, answer, belief, &mut said);
        let face_m = intent.face_m.zip(intent.target_m);
        let target_m = parts.team_roles(&me, role, intent, belief, &mut said);
        let busy = parts.reflex.busy();
        let target_m = (parts.link)
            .relay_target(&me, parts.partner_m, busy, &mut said)
            .unwrap_or(target_m);
        if let Some(beat) = parts.heartbeat.beat(&me, parts.reflex.state_name()) {
            said.send(beat);
        }
        let look = (parts.turns).look(&me, parts.reflex.busy(), gimbal_decline_rad);
        let target_m = look.and_then(|l| l.hold_m).unwrap_or(target_m);
        let state = parts.reflex.state();
        let Parts { pilot, law, .. } = parts;
        let target_m = pilot.drive(&me, target_m, state, law, &mut belief.height_map, &mut said);
        // The reflex's point to face, once at its own target (not a detour's waypoint).
        let face_yaw_rad = face_m
            .filter(|(_, to)| target_m.truncate().distance(*to) < 1e-3)
            .map(|(face, to)| (face - to).to_angle());
        let turn_request = parts.turns.take_request();
        let mut act = said.into_act(Command {
            target_m,
            gimbal_decline_rad: look
                .and_then(|l| l.decline_rad)
                .unwrap_or(gimbal_decline_rad),
            yaw_rad: look.and_then(|l| l.yaw_rad).or(face_yaw_rad),
        });
        act.turn_request = turn_request;
        parts.asked_m = act.verify_at.map(Vec3::truncate);
        act
    }

    /// An external planner's answer, acted on at the next tick.
    pub fn answer_turn(&mut self, answer: TurnAnswer) {
        self.parts.turns.answer(answer);
    }

    /// An external turn that got no answer (logged at the next tick; `give_up` leaves the
    /// agent reflex-only).
    pub fn turn_failed(&mut self, failure: TurnFailure) {
        self.parts.turns.failed(failure);
    }
}

impl Parts {
    /// The UAV's canopy gauge (canopy briefs): the law follows the measured canopy.
    fn measure_canopy(&mut self, obs: &Observation, me: &Me<'_>, said: &mut Said) {
        let Some(gauge) = self.canopy.as_mut() else {
            return;
        };
        gauge.observe(obs, me);
        if let Some(law) = gauge.re_derived(&self.law) {
            said.event(AgentEvent::CanopyMeasured {
                overhead_m: law.inputs.overhead_m.unwrap_or(0.0),
                altitude_m: law.altitude_m,
            });
            self.law = law;
        }
    }

    /// Routes one delivered message to the state that owns it.
    fn deliver(&mut self, heard: Heard, me: &Me<'_>, belief: &mut Belief, said: &mut Said) {
        let t_s = me.t_s;
        match heard {
            Heard::Operator(m) => {
                if self.turns.hear_operator(m, me.setup.robot, said) {
                    if let Some(ended) = self.reflex.preempt_for_operator() {
                        self.pilot.drop_guide();
                        said.event(AgentEvent::OperatorPreempted {
                            ended: ended.into(),
                        });
                    }
                }
            }
            Heard::PartnerAt(p) => self.partner_m = Some(p),
            Heard::Lead(mut lead, label) => {
                lead.label = Some(self.leads.label(&label));
                self.leads.push(lead, belief);
            }
            Heard::Converge(p) => {
                self.leads.converge(p);
                self.reflex.preempt_for_converge();
            }
            Heard::NotFound(p) => {
                belief.reject_site(p);
                self.leads.not_found(p);
                if self.reflex.cancel_at(p) {
                    self.pilot.drop_guide();
                }
            }
            Heard::Help(p) => {
                if let Some(b) = &mut self.blind {
                    b.help(p, t_s);
                }
            }
            Heard::Guide(waypoints) => self.pilot.guide(waypoints),
            Heard::Claim(p) => self.sweeper.frontier.hear_claim(p, t_s),
            Heard::Graph(nodes) => {
                // SemGraph-LLM: the grown graph is ranked against the mission text again.
                let tour = &mut self.sweeper.tour;
                if tour.add(nodes) {
                    let brief = &me.setup.brief;
                    let order = (self.turns).rank_nodes(&brief.text, me.goal_noun(), tour.nodes());
                    tour.set_order(order);
                }
            }
        }
    }

    /// The reflex's step; a lead given up drops the [GUIDE] advice for it.
    fn reflex_step(
        &mut self,
        me: &Me<'_>,
        answer: Option<(Verdict, Vec2)>,
        belief: &mut Belief,
        said: &mut Said,
    ) -> Intent {
        let escort_m = self
            .blind
            .as_ref()
            .and_then(|b| b.escort_point(me.at_m, self.partner_m));
        let mut cx = ReflexCtx {
            me: *me,
            partner_m: self.partner_m,
            parked_short: self.pilot.parked_short(),
            answer,
            belief,
            leads: &mut self.leads,
            said,
        };
        let idle = Idle {
            sweeper: &mut self.sweeper,
            cue_prior: &self.cue_prior,
            escort_m,
            redirect: &mut self.redirect,
        };
        let intent = self.reflex.step(&mut cx, &mut self.law, idle);
        if intent.gave_up {
            self.pilot.drop_guide();
        }
        intent
    }

    /// The UAV's team roles after the reflex: the searcher's [LEAD]s, the blind UAV's
    /// triage, escort and route guide (whose target overrides the reflex's). Returns the
    /// tick's intended target, world x and y.
    fn team_roles(
        &mut self,
        me: &Me<'_>,
        role: Role,
        intent: Intent,
        belief: &Belief,
        said: &mut Said,
    ) -> Vec2 {
        let mut target_m = intent.target_m.unwrap_or(me.at_m);
        if me.is_uav() && role == Role::Searcher {
            self.leads.broadcast(me, belief, said);
        }
        if me.is_uav() && me.setup.method == Method::SemGraph {
            self.graph.step(me, belief, said);
        }
        if let Some(b) = self.blind.as_mut().filter(|_| !self.reflex.busy()) {
            let inputs = BlindInputs {
                belief,
                cue_prior: &self.cue_prior,
                survey_done: self.sweeper.survey_done(),
                partner_m: self.partner_m,
            };
            if let Some(p) = b.step(me, &inputs, said) {
                target_m = p;
            }
        }
        target_m
    }
}

/// What the console and tests read of an agent.
impl Agent {
    /// Which robot.
    pub fn robot(&self) -> Sender {
        self.setup.robot
    }

    /// The current role.
    pub fn role(&self) -> Role {
        self.parts
            .blind
            .as_ref()
            .map_or_else(|| self.setup.initial_role(), BlindUav::role)
    }

    /// The scale law in force.
    pub fn law(&self) -> &ScaleLaw {
        &self.parts.law
    }

    /// The cue prior aerial triage ranks by (labels and weights; empty for a baseline).
    pub fn cue_prior(&self) -> &[(String, f32)] {
        &self.parts.cue_prior
    }

    /// The radius of this robot's negative evidence, metres: the UAV's R_max, the UGV's
    /// sensing radius.
    pub fn sensing_radius_m(&self) -> f32 {
        if self.setup.is_uav() {
            self.parts.law.r_max_m
        } else {
            self.parts.law.ugv_sensing_radius_m
        }
    }

    /// The farthest range at which this robot's belief reads depth outside its detections'
    /// boxes, metres ([`crate::belief::depth_read_range_m`]).
    pub fn depth_read_range_m(&self) -> f32 {
        crate::belief::depth_read_range_m(self.sensing_radius_m())
    }

    /// A one-word description of the reflex state.
    pub fn state_name(&self) -> &'static str {
        self.parts.reflex.state_name()
    }

    /// The current goal point, if any (for the console and tests).
    pub fn goal_m(&self) -> Option<Vec2> {
        match &self.parts.reflex.mode {
            Mode::Investigate(i) => Some(i.site_m),
            Mode::Hold(h) => Some(h.site_m),
            Mode::Sweep => self.parts.redirect.or(self.parts.sweeper.goal()),
        }
    }

    /// The operator's redirect target, while one is in force.
    pub fn redirect_m(&self) -> Option<Vec2> {
        self.parts.redirect
    }

    /// The committed target, while the agent holds one.
    pub fn committed_m(&self) -> Option<Vec2> {
        match &self.parts.reflex.mode {
            Mode::Hold(h) => Some(h.site_m),
            _ => None,
        }
    }

    /// While holding: when the hold (or its latest side) began, and since when the partner
    /// has been on station, sim seconds.
    pub fn hold_times_s(&self) -> Option<(f32, Option<f32>)> {
        match &self.parts.reflex.mode {
            Mode::Hold(h) => Some((h.since_s, h.partner_close_since_s)),
            _ => None,
        }
    }

    /// Operator messages waiting for the planner's next turn (the planner is locked out
    /// while the reflex holds a motion target).
    pub fn operator_pending(&self) -> usize {
        self.parts.turns.operator_pending()
    }

    /// Planner turns taken.
    pub fn turns(&self) -> u32 {
        self.parts.turns.turns()
    }

    /// The last tool the planner called.
    pub fn last_tool(&self) -> &str {
        self.parts.turns.last_tool()
    }

    /// The external turn out, if any: its number and when it was asked, sim seconds.
    pub fn turn_in_flight(&self) -> Option<(u32, f32)> {
        self.parts.turns.in_flight()
    }

    /// Why the agent is reflex-only, once its planner backend was given up.
    pub fn reflex_only(&self) -> Option<&str> {
        self.parts.turns.reflex_only()
    }

    /// The partner link as this robot sees it.
    pub fn link(&self) -> LinkStatus {
        self.parts.link.status()
    }
}
