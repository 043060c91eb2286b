//! SemGraph-LLM's object graph (Cladera et al. 2025; paper, Sec. "Comparison Methods"):
//! fixed roles. The UAV's [`GraphBroadcast`] sends the objects its detector finds as
//! [GRAPH] nodes while it flies its one coverage survey (and after, while it shadows the
//! UGV); the UGV's [`GraphTour`] collects them, keeps the order the planner ranked them in
//! ([`crate::agent::Planner::rank_nodes`]) and visits them in it, before frontier
//! exploration takes over. No negotiation, no re-tasking, no co-arrival reasoning beyond
//! the baselines' bolt-on convergence rule ([`crate::agent::Method::bolt_on_convergence`]).

use glam::Vec2;

use crate::agent::io::Said;
use crate::agent::me::Me;
use crate::agent::tuning::{
    GRAPH_MIN_SIGHTINGS, GRAPH_NODES_PER_MESSAGE, GRAPH_NODE_VISITED_M, GRAPH_PERIOD_S,
    GRAPH_SAME_NODE_M,
};
use crate::belief::Belief;
use crate::protocol::{graph_body, GraphNode, Tag};

/// Whether `nodes` already holds `n` (same label, within [`GRAPH_SAME_NODE_M`]).
fn holds(nodes: &[GraphNode], n: &GraphNode) -> bool {
    nodes
        .iter()
        .any(|m| m.label == n.label && m.position_m.distance(n.position_m) < GRAPH_SAME_NODE_M)
}

/// The UAV's side: the nodes sent so far and when.
#[derive(Clone, Debug)]
pub(crate) struct GraphBroadcast {
    sent: Vec<GraphNode>,
    last_s: f32,
}

impl Default for GraphBroadcast {
    fn default() -> Self {
        Self {
            sent: Vec::new(),
            last_s: f32::NEG_INFINITY,
        }
    }
}

impl GraphBroadcast {
    /// Every [`GRAPH_PERIOD_S`]: the objects seen since the last [GRAPH]s, as nodes, in
    /// messages of up to [`GRAPH_NODES_PER_MESSAGE`]: goal-class tracks (where they lie)
    /// and context objects the detector reported [`GRAPH_MIN_SIGHTINGS`] times, inside
    /// the disk.
    pub fn step(&mut self, me: &Me<'_>, belief: &Belief, said: &mut Said) {
        if me.t_s - self.last_s < GRAPH_PERIOD_S {
            return;
        }
        self.last_s = me.t_s;
        let (c, r) = (me.setup.disk_centre_m, me.setup.disk_radius_m);
        let goal = me.goal_noun();
        let tracks = belief.rays.tracks().iter().filter_map(|t| {
            let p = t.position_m()?.truncate();
            Some(GraphNode {
                label: goal.to_string(),
                position_m: p,
            })
        });
        let context = (belief.context.objects().iter())
            .filter(|o| o.count >= GRAPH_MIN_SIGHTINGS)
            .map(|o| GraphNode {
                label: o.label.clone(),
                position_m: o.position_m,
            });
        let mut fresh: Vec<GraphNode> = Vec::new();
        for n in tracks.chain(context) {
            if n.position_m.distance(c) <= r && !holds(&self.sent, &n) && !holds(&fresh, &n) {
                fresh.push(n);
            }
        }
        for batch in fresh.chunks(GRAPH_NODES_PER_MESSAGE) {
            let at = batch.first().map(|n| n.position_m);
            said.send(me.say(Tag::Graph, at, graph_body(batch)));
        }
        self.sent.extend(fresh);
    }
}

/// The UGV's side: the graph heard so far, the planner's order and the nodes visited.
#[derive(Clone, Debug, Default)]
pub(crate) struct GraphTour {
    nodes: Vec<GraphNode>,
    /// Indices into `nodes`, best first (the planner's answer; nodes it left out are not
    /// visited).
    order: Vec<usize>,
    visited: Vec<bool>,
    /// The node being made for.
    current: Option<usize>,
}

impl GraphTour {
    /// Every node heard, in the order heard.
    pub fn nodes(&self) -> &[GraphNode] {
        &self.nodes
    }

    /// The node being made for, if any.
    pub fn current_m(&self) -> Option<Vec2> {
        self.current
            .and_then(|i| self.nodes.get(i))
            .map(|n| n.position_m)
    }

    /// Adds the nodes not yet in the graph; returns whether it grew (then the planner
    /// ranks it again).
    pub fn add(&mut self, nodes: Vec<GraphNode>) -> bool {
        let before = self.nodes.len();
        for n in nodes {
            if !holds(&self.nodes, &n) {
                self.nodes.push(n);
                self.visited.push(false);
            }
        }
        self.nodes.len() > before
    }

    /// The planner's ranking: indices into [`GraphTour::nodes`], best first (out-of-range
    /// and repeated indices are dropped).
    pub fn set_order(&mut self, order: Vec<usize>) {
        self.order.clear();
        for i in order {
            if i < self.nodes.len() && !self.order.contains(&i) {
                self.order.push(i);
            }
        }
    }

    /// The next node to visit from `at_m`: the current one until it is within
    /// [`GRAPH_NODE_VISITED_M`] (or `skip` gives it up), then the best unvisited one in
    /// the planner's order; `None` once every ranked node is visited.
    pub fn next(&mut self, at_m: Vec2, skip: bool) -> Option<Vec2> {
        if let Some(i) = self.current {
            let reached = self
                .nodes
                .get(i)
                .is_some_and(|n| n.position_m.distance(at_m) < GRAPH_NODE_VISITED_M);
            if reached || skip {
                if let Some(v) = self.visited.get_mut(i) {
                    *v = true;
                }
            }
        }
        self.current =
            (self.order.iter().copied()).find(|i| !self.visited.get(*i).copied().unwrap_or(true));
        self.current
            .and_then(|i| self.nodes.get(i))
            .map(|n| n.position_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(label: &str, x: f32, y: f32) -> GraphNode {
        GraphNode {
            label: label.into(),
            position_m: Vec2::new(x, y),
        }
    }

    #[test]
    fn the_tour_follows_the_planner_order_and_skips_the_unranked() {
        let mut tour = GraphTour::default();
        assert!(tour.add(vec![node("rock", 1.0, 1.0), node("house", 10.0, 0.0)]));
        assert!(!tour.add(vec![node("rock", 2.0, 1.0)]), "the same rock");
        assert!(tour.add(vec![node("person", -10.0, 0.0)]));
        tour.set_order(vec![2, 1, 7, 2]);
        let at = Vec2::ZERO;
        assert_eq!(tour.next(at, false), Some(Vec2::new(-10.0, 0.0)));
        assert_eq!(
            tour.next(Vec2::new(-8.0, 0.0), false),
            Some(Vec2::new(10.0, 0.0))
        );
        // A node given up is not made for again; the rock was never ranked.
        assert_eq!(tour.next(at, true), None);
        assert_eq!(tour.next(at, false), None);
    }
}
