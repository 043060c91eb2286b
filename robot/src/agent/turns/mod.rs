//! The planner's turn loop (paper, Sec. "Control Loop Architecture"): every
//! [`TURN_PERIOD_S`] of sim time, or at once when operator text waits, the planner takes
//! a turn, unless the reflex holds a motion target (the lockout) or the planner's
//! [`paper::MAX_PLANNER_TURNS`] model turns are spent. Operator text outranks the budget:
//! it is read at the next turn even after the model's turns are spent.
//!
//! Two kinds of planner sit behind it. An inline [`Planner`] (the deterministic
//! [`ScriptedPlanner`](crate::agent::ScriptedPlanner)) answers within the tick. An
//! external one (a language model the mission runner calls asynchronously) is handed a
//! [`TurnRequest`] in the tick's [`Act`](crate::agent::Act); its [`TurnAnswer`] arrives at
//! a later tick and is validated ([`answer`]) and acted on then; while it is out no other
//! turn starts. A backend that keeps failing ([`TurnFailure::give_up`]) leaves the agent
//! reflex-only, the scripted planner reading operator text alone. Each tool has its
//! effect here ([`TurnLoop::apply`]).

pub mod answer;
pub mod context;
pub mod look;
pub mod operator;
pub mod prompt;
pub mod tools;

#[cfg(test)]
mod tests;

use glam::Vec2;
use serde::{Deserialize, Serialize};

use self::context::{PartnerView, TurnContext, TurnState};
use self::look::{Look, LookCommand, LookKind};
use self::operator::OperatorText;
use self::prompt::Prompt;
use super::io::Said;
use super::me::Me;
use super::tuning::TURN_PERIOD_S;
use super::{AgentEvent, Planner, ScriptedPlanner, Tool};
use crate::paper;
use crate::protocol::{GraphNode, Message, Sender, Tag};
use crate::scale_law::ScaleLaw;

/// A turn for an external planner: what it is asked, and which turn it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TurnRequest {
    /// Which robot asks.
    pub robot: Sender,
    /// The robot's turn number (1 for its first).
    pub turn: u32,
    /// When it asked, sim seconds.
    pub t_s: f32,
    /// What it sees.
    pub context: TurnContext,
    /// The words it sends.
    pub prompt: Prompt,
}

/// An external planner's answer to a [`TurnRequest`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TurnAnswer {
    /// The turn it answers.
    pub turn: u32,
    /// The answer as the backend gave it (validated when it is acted on).
    pub text: String,
}

/// An external planner gave no answer to a turn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TurnFailure {
    /// The turn.
    pub turn: u32,
    /// Why.
    pub reason: String,
    /// The backend is given up: the agent goes reflex-only.
    pub give_up: bool,
}

/// Which planner takes the turns.
enum Source {
    /// Answers within the tick.
    Inline(Box<dyn Planner>),
    /// Answers through [`TurnRequest`]s.
    External,
}

/// The planner and its turns.
pub(crate) struct TurnLoop {
    source: Source,
    last_turn_s: f32,
    /// Turns taken, operator turns included.
    turns: u32,
    /// Turns the model took on its own (the 80-turn budget's count).
    model_turns: u32,
    last_tool: String,
    /// Operator messages waiting for the next turn.
    pending_operator: Vec<Message>,
    /// Partner messages since the last turn.
    pending_peer: Vec<Message>,
    partner: PartnerView,
    /// The external turn out, and when it was asked.
    in_flight: Option<(u32, f32)>,
    /// An external answer (or failure) waiting to be acted on at the next tick.
    arrived: Option<Result<TurnAnswer, TurnFailure>>,
    /// The request this tick makes, for the tick's [`Act`](crate::agent::Act).
    request: Option<TurnRequest>,
    /// Why the agent is reflex-only, once it is.
    reflex_only: Option<String>,
    /// The camera command in progress.
    look: Option<Look>,
}

/// Partner messages a turn keeps at most (the latest).
const PEER_KEPT: usize = 6;

impl TurnLoop {
    /// The loop over an inline `planner`.
    pub fn new(planner: Box<dyn Planner>) -> Self {
        Self::with_source(Source::Inline(planner))
    }

    /// The loop over an external planner.
    pub fn external() -> Self {
        Self::with_source(Source::External)
    }

    fn with_source(source: Source) -> Self {
        Self {
            source,
            last_turn_s: f32::NEG_INFINITY,
            turns: 0,
            model_turns: 0,
            last_tool: String::new(),
            pending_operator: Vec::new(),
            pending_peer: Vec::new(),
            partner: PartnerView::default(),
            in_flight: None,
            arrived: None,
            request: None,
            reflex_only: None,
            look: None,
        }
    }

    /// Turns taken.
    pub fn turns(&self) -> u32 {
        self.turns
    }

    /// The last tool called.
    pub fn last_tool(&self) -> &str {
        &self.last_tool
    }

    /// Operator messages waiting for the next turn.
    pub fn operator_pending(&self) -> usize {
        self.pending_operator.len()
    }

    /// The external turn out, if any: its number and when it was asked.
    pub fn in_flight(&self) -> Option<(u32, f32)> {
        self.in_flight
    }

    /// Why the agent is reflex-only, once it is.
    pub fn reflex_only(&self) -> Option<&str> {
        self.reflex_only.as_deref()
    }

    /// The request this tick made, taken once.
    pub fn take_request(&mut self) -> Option<TurnRequest> {
        self.request.take()
    }

    /// An external answer, acted on at the next tick.
    pub fn answer(&mut self, answer: TurnAnswer) {
        self.arrived = Some(Ok(answer));
    }

    /// An external turn that got no answer.
    pub fn failed(&mut self, failure: TurnFailure) {
        self.arrived = Some(Err(failure));
    }

    /// SemGraph-LLM's query to the planner (outside the turn loop, which the baselines do
    /// not get): the object graph's `nodes` ranked against the `mission` text.
    pub fn rank_nodes(
        &mut self,
        mission: &str,
        goal_class: &str,
        nodes: &[GraphNode],
    ) -> Vec<usize> {
        match &mut self.source {
            Source::Inline(p) => p.rank_nodes(mission, goal_class, nodes),
            Source::External => super::rank_by_word_overlap(mission, goal_class, nodes),
        }
    }

    /// Operator text for `robot`'s next turn: its prefixes read (text for the other robot
    /// is dropped), an attempt to override the mission refused and logged. Returns whether
    /// it is urgent (the caller pre-empts the reflex's motion target).
    pub fn hear_operator(&mut self, mut m: Message, robot: Sender, said: &mut Said) -> bool {
        let read = OperatorText::read(&m.body);
        if !read.is_for(robot) {
            return false;
        }
        if let Some(reason) = operator::override_attempt(&read.text) {
            said.event(AgentEvent::PlannerRejected { reason });
            return false;
        }
        m.body = read.text;
        self.pending_operator.push(m);
        read.urgent
    }

    /// A message from the partner, for the next turn's context.
    pub fn hear_peer(&mut self, m: &Message) {
        context::remember(&mut self.partner, m);
        self.pending_peer.push(m.clone());
        if self.pending_peer.len() > PEER_KEPT {
            self.pending_peer.remove(0);
        }
    }

    /// The tick's turn: an arrived answer acted on, then a new turn when one is due and
    /// allowed (`state.locked`: the reflex holds a motion target).
    pub fn take(
        &mut self,
        me: &Me<'_>,
        law: &ScaleLaw,
        state: &TurnState<'_>,
        redirect: &mut Option<Vec2>,
        said: &mut Said,
    ) {
        if let Some(arrived) = self.arrived.take() {
            self.act_on(arrived, me, law, state, redirect, said);
        }
        let t = me.t_s;
        let operator_waiting = !self.pending_operator.is_empty();
        let model_due =
            t - self.last_turn_s >= TURN_PERIOD_S && self.model_turns < paper::MAX_PLANNER_TURNS;
        if state.locked || self.in_flight.is_some() || !(operator_waiting || model_due) {
            return;
        }
        self.last_turn_s = t;
        self.turns += 1;
        if !operator_waiting {
            self.model_turns += 1;
        }
        let mut messages = std::mem::take(&mut self.pending_operator);
        messages.extend(std::mem::take(&mut self.pending_peer));
        let ctx = self.context(me, law, state, messages);
        match &mut self.source {
            Source::Inline(planner) => {
                let tools = planner.turn(&ctx);
                for tool in tools {
                    self.apply(tool, None, me, law, state, redirect, said);
                }
            }
            Source::External => {
                let prompt = prompt::render(&ctx);
                self.in_flight = Some((self.turns, t));
                self.request = Some(TurnRequest {
                    robot: me.setup.robot,
                    turn: self.turns,
                    t_s: t,
                    context: ctx,
                    prompt,
                });
            }
        }
    }

    /// The context of a turn now.
    fn context(
        &self,
        me: &Me<'_>,
        law: &ScaleLaw,
        state: &TurnState<'_>,
        messages: Vec<Message>,
    ) -> TurnContext {
        let setup = me.setup;
        TurnContext {
            t_s: me.t_s,
            robot: setup.robot,
            role: state.role,
            mission: setup.brief.text.clone(),
            goal: setup.brief.goal.noun.clone(),
            altitude_m: law.altitude_m,
            spacing_m: law.sweep_spacing_m,
            blind: law.blind,
            disk: (setup.disk_centre_m, setup.disk_radius_m),
            position_m: me.at_m,
            reflex: state.reflex.to_string(),
            locked: state.locked,
            heading_to_m: state.heading_to_m,
            hold_m: state.hold_m,
            leads_queued: state.leads_queued,
            blacklist_m: state.belief.blacklist.sites().to_vec(),
            observed_share: 1.0 - state.belief.grid.unobserved_share(),
            tracks: state.tracks(),
            objects: state.belief.context.objects().to_vec(),
            partner: PartnerView {
                position_m: state.partner_m.or(self.partner.position_m),
                said: self.partner.said.clone(),
            },
            messages,
            turns_left: paper::MAX_PLANNER_TURNS.saturating_sub(self.model_turns),
        }
    }

    /// An external answer acted on (or its failure logged).
    fn act_on(
        &mut self,
        arrived: Result<TurnAnswer, TurnFailure>,
        me: &Me<'_>,
        law: &ScaleLaw,
        state: &TurnState<'_>,
        redirect: &mut Option<Vec2>,
        said: &mut Said,
    ) {
        self.in_flight = None;
        match arrived {
            Ok(a) => {
                let disk = (me.setup.disk_centre_m, me.setup.disk_radius_m);
                let parsed = answer::parse(&a.text, disk);
                for reason in parsed.rejections {
                    said.event(AgentEvent::PlannerRejected { reason });
                }
                for (tool, reason) in parsed.tools.into_iter().zip(parsed.reasons) {
                    self.apply(tool, reason, me, law, state, redirect, said);
                }
            }
            Err(f) => {
                said.event(AgentEvent::PlannerRejected {
                    reason: format!("turn {}: no answer: {}", f.turn, f.reason),
                });
                if f.give_up && self.reflex_only.is_none() {
                    let why = format!("the planner backend keeps failing ({})", f.reason);
                    said.event(AgentEvent::ReflexOnly {
                        reason: why.clone(),
                    });
                    self.reflex_only = Some(why);
                    // Operator text is still read, by the scripted planner; the model's
                    // turns are over.
                    self.source = Source::Inline(Box::new(ScriptedPlanner::default()));
                    self.model_turns = paper::MAX_PLANNER_TURNS;
                }
            }
        }
    }

    /// One tool's effect. Motion tools wait out the lockout (refused while the reflex
    /// holds a motion target).
    #[allow(clippy::too_many_arguments)]
    fn apply(
        &mut self,
        tool: Tool,
        reason: Option<String>,
        me: &Me<'_>,
        law: &ScaleLaw,
        state: &TurnState<'_>,
        redirect: &mut Option<Vec2>,
        said: &mut Said,
    ) {
        self.last_tool = tool.name().to_string();
        let name = tool.name();
        let log = |said: &mut Said, detail: String| {
            let detail = match &reason {
                Some(r) => format!("{detail} ({r})"),
                None => detail,
            };
            said.event(AgentEvent::PlannerTool {
                tool: name.into(),
                detail,
            });
        };
        let moves = matches!(
            tool,
            Tool::DirectMove(_) | Tool::NextFrontier | Tool::ScanArea | Tool::GimbalSweep
        );
        if moves && state.locked {
            said.event(AgentEvent::PlannerRejected {
                reason: format!("{name}: locked out while the reflex holds a motion target"),
            });
            return;
        }
        let at = |p: Vec2| format!("({:.1}, {:.1})", p.x, p.y);
        match tool {
            Tool::DirectMove(p) => {
                if *redirect != Some(p) {
                    log(said, at(p));
                }
                *redirect = Some(p);
            }
            Tool::NextFrontier => {
                match super::explore::frontier_for_planner(me, law, state.belief) {
                    Some(p) => {
                        log(said, at(p));
                        *redirect = Some(p);
                    }
                    None => log(said, "no frontier left: the sweep goes on".into()),
                }
            }
            Tool::CoverageWaypoint => {
                // A look in progress ends by itself.
                if redirect.take().is_some() {
                    log(said, "back to the coverage sweep".into());
                }
            }
            Tool::GimbalSweep => {
                self.look = Some(Look::new(LookKind::Gimbal, me));
                log(said, String::new());
            }
            Tool::ScanArea => {
                *redirect = None;
                self.look = Some(Look::new(LookKind::Scan, me));
                log(said, at(me.at_m));
            }
            Tool::ReportFinding(p, label) => {
                let robot = me.setup.robot;
                said.send(me.say(
                    Tag::Lead,
                    Some(p),
                    format!("{label} reported by the {robot} planner"),
                ));
                log(said, format!("{label} at {}", at(p)));
            }
            Tool::Broadcast(text) => {
                let robot = me.setup.robot;
                said.send(me.say(
                    Tag::Position,
                    Some(me.at_m),
                    format!("{robot} at {}, {}; {text}", at(me.at_m), state.reflex),
                ));
                log(said, text);
            }
            Tool::Strategize(text) => log(said, text),
        }
    }

    /// The camera command in force this tick, if any: it ends when done or when the
    /// reflex takes a motion target of its own (`busy`).
    pub fn look(&mut self, me: &Me<'_>, busy: bool, law_decline_rad: f32) -> Option<LookCommand> {
        let look = self.look.filter(|l| !busy && !l.done(me.t_s));
        self.look = look;
        look.map(|l| l.command(me.t_s, me.is_uav(), law_decline_rad))
    }
}
