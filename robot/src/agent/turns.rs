//! The planner's turn loop (paper, Sec. "Control Loop Architecture"): every
//! [`TURN_PERIOD_S`] of sim time, or at once when operator text waits, the [`Planner`]
//! takes a turn, unless the reflex holds a motion target (the lockout) or the planner's
//! [`paper::MAX_PLANNER_TURNS`] are spent (reflex-only). Its tools act here.

use glam::Vec2;

use super::io::Said;
use super::me::Me;
use super::tuning::TURN_PERIOD_S;
use super::{AgentEvent, Planner, PlannerContext, Tool};
use crate::belief::ContextObject;
use crate::paper;
use crate::protocol::{GraphNode, Message};

/// The planner and its turns.
pub(crate) struct TurnLoop {
    planner: Box<dyn Planner>,
    last_turn_s: f32,
    turns: u32,
    last_tool: String,
    /// Operator messages waiting for the next turn.
    pending_operator: Vec<Message>,
}

impl TurnLoop {
    /// The loop over `planner`.
    pub fn new(planner: Box<dyn Planner>) -> Self {
        Self {
            planner,
            last_turn_s: f32::NEG_INFINITY,
            turns: 0,
            last_tool: String::new(),
            pending_operator: Vec::new(),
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

    /// SemGraph-LLM's query to the planner (outside the turn loop, which the baselines do
    /// not get): the object graph's `nodes` ranked against the `mission` text.
    pub fn rank_nodes(
        &mut self,
        mission: &str,
        goal_class: &str,
        nodes: &[GraphNode],
    ) -> Vec<usize> {
        self.planner.rank_nodes(mission, goal_class, nodes)
    }

    /// Operator text for the next turn.
    pub fn hear_operator(&mut self, m: Message) {
        self.pending_operator.push(m);
    }

    /// A turn, when one is due and allowed (`locked`: the reflex holds a motion target);
    /// its direct moves set (and its scans clear) the operator `redirect`.
    pub fn take(
        &mut self,
        me: &Me<'_>,
        locked: bool,
        context: &[ContextObject],
        redirect: &mut Option<Vec2>,
        said: &mut Said,
    ) {
        let t = me.t_s;
        let due = t - self.last_turn_s >= TURN_PERIOD_S || !self.pending_operator.is_empty();
        if locked || !due || self.turns >= paper::MAX_PLANNER_TURNS {
            return;
        }
        self.last_turn_s = t;
        self.turns += 1;
        let messages = std::mem::take(&mut self.pending_operator);
        let ctx = PlannerContext {
            t_s: t,
            robot: me.setup.robot,
            position_m: me.at_m,
            messages: &messages,
            context,
            disk: (me.setup.disk_centre_m, me.setup.disk_radius_m),
        };
        for tool in self.planner.turn(&ctx) {
            self.last_tool = tool.name().to_string();
            let logged = |detail: String| AgentEvent::PlannerTool {
                tool: tool.name().into(),
                detail,
            };
            match &tool {
                Tool::DirectMove(p) => {
                    if *redirect != Some(*p) {
                        said.event(logged(format!("({:.1}, {:.1})", p.x, p.y)));
                    }
                    *redirect = Some(*p);
                }
                Tool::Strategize(s) | Tool::Broadcast(s) | Tool::ReportFinding(s) => {
                    said.event(logged(s.clone()));
                }
                Tool::ScanArea => *redirect = None,
                _ => {}
            }
        }
    }
}
