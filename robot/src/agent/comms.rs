//! The robot's side of the channel: what a delivered message means to this robot
//! ([`hear`]), and the [POSITION] heartbeat. Routing what was heard to the state that owns
//! it is the agent's (`Parts::deliver` in `agent/mod.rs`); every message this robot writes
//! is worded where the decision behind it is made.

use glam::Vec2;

use super::leads::{Candidate, Source};
use super::me::Me;
use crate::agent::Method;
use crate::paper;
use crate::protocol::{graph_nodes, GraphNode, Message, Sender, Tag};
use crate::scale_law::ScaleLaw;

/// What one delivered message asks of this robot.
#[derive(Clone, Debug)]
pub(crate) enum Heard {
    /// Operator text, for the planner's next turn.
    Operator(Message),
    /// The partner's [POSITION].
    PartnerAt(Vec2),
    /// A partner [LEAD] (the queue drops it if the site is blacklisted), and what it is of:
    /// its label and whether it is tagged `VLM-confirmed`.
    Lead(Candidate, String),
    /// A partner's verified arrival ([CONVERGE]).
    Converge(Vec2),
    /// A partner's [NOT FOUND] for a site.
    NotFound(Vec2),
    /// A [HELP]: the UGV asks the UAV for a route to a site.
    Help(Vec2),
    /// A [GUIDE]: the UAV's waypoints for the UGV.
    Guide(Vec<Vec2>),
    /// A partner's [CLAIM]: the frontier it makes for (frontier-based baselines only).
    Claim(Vec2),
    /// The UAV's [GRAPH] nodes (SemGraph-LLM's UGV only).
    Graph(Vec<GraphNode>),
}

/// What `m` asks of `me`, if anything: operator text for HEROIC's planner (the baselines
/// have no turn loop to read it); from the partner, its tagged messages with a point;
/// nothing from anyone else.
pub(crate) fn hear(m: &Message, me: &Me<'_>, law: &ScaleLaw) -> Option<Heard> {
    if m.sender == Sender::Operator {
        return me.heroic().then(|| Heard::Operator(m.clone()));
    }
    if m.sender != me.partner() {
        return None;
    }
    let p = m.point_m?;
    match m.tag {
        Some(Tag::Position) => Some(Heard::PartnerAt(p)),
        Some(Tag::Lead) => {
            // A blind partner's leads are its aerial triage.
            let source = if me.air_role_switch() && me.is_ugv() && law.blind {
                Source::Triage
            } else {
                Source::Partner
            };
            let mut lead = Candidate::plain(p, source);
            lead.vlm_confirmed = m.body.contains(VLM_CONFIRMED);
            Some(Heard::Lead(lead, lead_label(&m.body, me.goal_noun())))
        }
        Some(Tag::Converge) => Some(Heard::Converge(p)),
        Some(Tag::NotFound) => Some(Heard::NotFound(p)),
        Some(Tag::Help) if me.is_uav() => Some(Heard::Help(p)),
        Some(Tag::Guide) if me.is_ugv() && !m.waypoints_m.is_empty() => {
            Some(Heard::Guide(m.waypoints_m.clone()))
        }
        // HEROIC never acts on the baselines' tags.
        Some(Tag::Claim) if me.setup.method.explores_frontiers() => Some(Heard::Claim(p)),
        Some(Tag::Graph) if me.setup.method == Method::SemGraph && me.is_ugv() => {
            Some(Heard::Graph(graph_nodes(&m.body)))
        }
        _ => None,
    }
}

/// The tag a [LEAD] carries when the sender's own verifier confirmed it (paper, Sec.
/// "Role Assignment": "tagged `VLM-confirmed`").
pub(crate) const VLM_CONFIRMED: &str = "VLM-confirmed";

/// What a [LEAD] is of: the container class a triage lead names ("triage: rubble at ..."),
/// else the goal.
fn lead_label(body: &str, goal: &str) -> String {
    body.strip_prefix("triage: ")
        .and_then(|rest| rest.split(" at (").next())
        .filter(|l| !l.is_empty())
        .unwrap_or(goal)
        .to_string()
}

/// The [POSITION] heartbeat, every [`paper::HEARTBEAT_PERIOD_S`].
#[derive(Clone, Debug)]
pub(crate) struct Heartbeat {
    last_s: f32,
}

impl Default for Heartbeat {
    fn default() -> Self {
        Self {
            last_s: f32::NEG_INFINITY,
        }
    }
}

impl Heartbeat {
    /// The heartbeat message, when one is due; `state` names the reflex state.
    pub fn beat(&mut self, me: &Me<'_>, state: &str) -> Option<Message> {
        if me.t_s - self.last_s < paper::HEARTBEAT_PERIOD_S {
            return None;
        }
        self.last_s = me.t_s;
        let at = me.at_m;
        Some(me.say(
            Tag::Position,
            Some(at),
            format!("{} at ({:.1}, {:.1}), {state}", me.setup.robot, at.x, at.y),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lead_names_its_container_or_else_the_goal() {
        let triage = "triage: collapsed house at (0, -6) may hide the person";
        assert_eq!(lead_label(triage, "person"), "collapsed house");
        assert_eq!(
            lead_label("person triangulated from 3 rays", "person"),
            "person"
        );
        let confirmed = format!("{VLM_CONFIRMED}: my verifier confirmed the hut at (1.0, 2.0)");
        assert_eq!(lead_label(&confirmed, "hut"), "hut");
    }
}
