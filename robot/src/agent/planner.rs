//! The slower language turn loop (paper, Sec. "Control Loop Architecture"): a [`Planner`]
//! acts through the paper's narrow tool set, is locked out while the reflex holds a motion
//! target, and the agent degrades to reflex-only after 80 turns.
//!
//! The default [`ScriptedPlanner`] is deterministic and offline: it reads the brief and the
//! messages, writes the cue prior over the detector vocabulary, and turns operator
//! redirects ("search the barn first", "go to 12, -30", "the north-east corner") into
//! direct moves, and looks round ([`Tool::ScanArea`]) once there. A language model is an
//! external planner instead (`agent::turns`): the mission runner asks it asynchronously
//! and its answer enters the simulation at a simulated time.

use glam::Vec2;
use serde::{Deserialize, Serialize};

use crate::belief::ContextObject;
use crate::protocol::{GraphNode, Sender};
use crate::scale_law::MissionBrief;

/// The paper's tool set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tool {
    /// Go to a point.
    DirectMove(Vec2),
    /// Explore the nearest unexplored area.
    NextFrontier,
    /// Continue the coverage pattern.
    CoverageWaypoint,
    /// Sweep the gimbal.
    GimbalSweep,
    /// Look around the current position.
    ScanArea,
    /// Report a site worth checking to the partner (a [LEAD]): where, and what is there.
    ReportFinding(Vec2, String),
    /// Broadcast a free-text message.
    Broadcast(String),
    /// Think; no action.
    Strategize(String),
}

impl Tool {
    /// The tool's name.
    pub fn name(&self) -> &'static str {
        match self {
            Tool::DirectMove(_) => "direct_move",
            Tool::NextFrontier => "next_frontier",
            Tool::CoverageWaypoint => "coverage_waypoint",
            Tool::GimbalSweep => "gimbal_sweep",
            Tool::ScanArea => "scan_area",
            Tool::ReportFinding(..) => "report_finding",
            Tool::Broadcast(_) => "broadcast",
            Tool::Strategize(_) => "strategize",
        }
    }
}

/// What the planner sees at a turn.
pub use super::turns::context::TurnContext as PlannerContext;

/// A planner behind the turn loop.
pub trait Planner: Send {
    /// One turn: the tools to call, in order.
    fn turn(&mut self, ctx: &PlannerContext) -> Vec<Tool>;

    /// Context-class weights read from the brief once (the cue prior of aerial triage and
    /// the salience prior of the ground sweep).
    fn cue_prior(&self, brief: &MissionBrief) -> Vec<(String, f32)>;

    /// SemGraph-LLM's query (paper, Sec. "Comparison Methods": the UGV "asks the same
    /// local LLM to rank the graph's nodes against the mission text"): the indices of the
    /// `nodes` worth visiting for the `mission`, best first; nodes left out are not
    /// visited. `goal_class` is the goal noun the scale law parsed from the mission. The
    /// default is [`rank_by_word_overlap`].
    fn rank_nodes(&mut self, mission: &str, goal_class: &str, nodes: &[GraphNode]) -> Vec<usize> {
        rank_by_word_overlap(mission, goal_class, nodes)
    }
}

/// The offline stand-in for SemGraph-LLM's ranking: nodes of the goal class first, then
/// nodes by how many words of their label (three letters or more) the mission text holds,
/// in the order heard among equals; nodes sharing no word with the mission are left out.
/// It reads only the mission text and the labels: no cue prior, no scene knowledge.
pub fn rank_by_word_overlap(mission: &str, goal_class: &str, nodes: &[GraphNode]) -> Vec<usize> {
    let words = |text: &str| -> Vec<String> {
        text.split(|c: char| !c.is_alphanumeric())
            .filter(|w| w.chars().count() >= 3)
            .map(str::to_lowercase)
            .collect()
    };
    let mission_words = words(mission);
    let goal = goal_class.trim().to_lowercase();
    let mut scored: Vec<(usize, bool, usize)> = nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let label = n.label.trim().to_lowercase();
            let overlap = words(&label)
                .iter()
                .filter(|w| mission_words.contains(w))
                .count();
            (i, label == goal, overlap)
        })
        .filter(|(_, is_goal, overlap)| *is_goal || *overlap > 0)
        .collect();
    scored.sort_by(|a, b| b.1.cmp(&a.1).then(b.2.cmp(&a.2)).then(a.0.cmp(&b.0)));
    scored.into_iter().map(|(i, _, _)| i).collect()
}

/// The deterministic, offline default planner.
#[derive(Clone, Debug, Default)]
pub struct ScriptedPlanner {
    /// The place the operator last asked for, kept until reached or replaced.
    pub redirect_m: Option<Vec2>,
}

const COMPASS: &[(&str, (f32, f32))] = &[
    ("north-east", (1.0, 1.0)),
    ("north east", (1.0, 1.0)),
    ("northeast", (1.0, 1.0)),
    ("north-west", (-1.0, 1.0)),
    ("north west", (-1.0, 1.0)),
    ("northwest", (-1.0, 1.0)),
    ("south-east", (1.0, -1.0)),
    ("south east", (1.0, -1.0)),
    ("southeast", (1.0, -1.0)),
    ("south-west", (-1.0, -1.0)),
    ("south west", (-1.0, -1.0)),
    ("southwest", (-1.0, -1.0)),
    ("north", (0.0, 1.0)),
    ("south", (0.0, -1.0)),
    ("east", (1.0, 0.0)),
    ("west", (-1.0, 0.0)),
];

/// A point the operator's words name: explicit coordinates ("go to 12, -30"), a context
/// object the robot has seen ("the barn"), or a part of the disk ("the north-east corner").
pub fn redirect_target(text: &str, context: &[ContextObject], disk: (Vec2, f32)) -> Option<Vec2> {
    let lower = text.to_lowercase();
    // Coordinates: two numbers, with or without parentheses.
    let nums: Vec<f32> = lower
        .split(|c: char| !(c.is_ascii_digit() || c == '-' || c == '.'))
        .filter_map(|t| t.parse::<f32>().ok())
        .filter(|x| x.is_finite())
        .collect();
    if let [x, y, ..] = nums[..] {
        let p = Vec2::new(x, y);
        if p.distance(disk.0) <= disk.1 + 10.0 {
            return Some(p);
        }
    }
    // A context object by label, latest-seen first.
    let mut named: Vec<&ContextObject> = context
        .iter()
        .filter(|o| lower.contains(o.label.as_str()))
        .collect();
    named.sort_by(|a, b| b.last_seen_s.total_cmp(&a.last_seen_s));
    if let Some(o) = named.first() {
        return Some(o.position_m);
    }
    // A compass part of the disk.
    COMPASS
        .iter()
        .find(|(word, _)| lower.contains(word))
        .map(|(_, (x, y))| disk.0 + Vec2::new(*x, *y).normalize() * (0.7 * disk.1))
}

impl Planner for ScriptedPlanner {
    fn turn(&mut self, ctx: &PlannerContext) -> Vec<Tool> {
        let mut tools = Vec::new();
        for m in ctx.messages.iter().filter(|m| m.sender == Sender::Operator) {
            if let Some(p) = m
                .point_m
                .or_else(|| redirect_target(&m.body, &ctx.objects, ctx.disk))
            {
                self.redirect_m = Some(p);
                tools.push(Tool::Strategize(format!(
                    "operator asked for ({:.0}, {:.0}): going there first",
                    p.x, p.y
                )));
            }
        }
        if let Some(p) = self.redirect_m {
            if p.distance(ctx.position_m) < 3.0 {
                self.redirect_m = None;
                tools.push(Tool::ScanArea);
            } else {
                tools.push(Tool::DirectMove(p));
            }
        } else {
            tools.push(Tool::CoverageWaypoint);
        }
        tools
    }

    /// The documented general table for the brief's goal class
    /// ([`super::cue_prior::CueTable`]); none if it cannot be read.
    fn cue_prior(&self, brief: &MissionBrief) -> Vec<(String, f32)> {
        match super::cue_prior::CueTable::builtin() {
            Ok(table) => table.prior(&brief.goal.noun),
            Err(e) => {
                log::warn!("planner: no cue prior: {e}");
                Vec::new()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scripted_ranking_puts_the_goal_class_first_then_word_overlap() {
        let node = |label: &str| GraphNode {
            label: label.into(),
            position_m: Vec2::ZERO,
        };
        let nodes = [
            node("rock"),
            node("house"),
            node("collapsed house"),
            node("car"),
            node("person"),
            node("rubble"),
        ];
        let mission = "Find the person trapped in the collapsed house.";
        let mut planner = ScriptedPlanner::default();
        assert_eq!(planner.rank_nodes(mission, "person", &nodes), vec![4, 2, 1]);
        // Without the goal class in the graph, the best-matching label leads.
        assert_eq!(
            planner.rank_nodes(mission, "person", &nodes[..4]),
            vec![2, 1]
        );
        assert!(planner
            .rank_nodes("Find the hut.", "hut", &nodes)
            .is_empty());
    }

    #[test]
    fn operator_words_become_places() {
        let disk = (Vec2::ZERO, 50.0);
        assert_eq!(
            redirect_target("go to 12, -30", &[], disk),
            Some(Vec2::new(12.0, -30.0))
        );
        let ne = redirect_target("search the north-east corner first", &[], disk).unwrap();
        assert!(ne.x > 20.0 && ne.y > 20.0);
        let barn = ContextObject {
            label: "barn".into(),
            position_m: Vec2::new(-5.0, 8.0),
            count: 3,
            last_seen_s: 10.0,
        };
        assert_eq!(
            redirect_target("search the barn first", &[barn], disk),
            Some(Vec2::new(-5.0, 8.0))
        );
        assert_eq!(redirect_target("hello", &[], disk), None);
    }
}
