//! The idle sweep: what a robot makes for when it has no lead (paper, Sec. "Ground Search
//! Policy" and "Comparison Methods"). The operator's redirect first, then the blind UAV's
//! escort point, then the method's chooser: the HEROIC UGV's value-ordered sweep points,
//! the boustrophedon lanes (the UAV's, and the lawnmower baseline's) with the nu-lowering
//! rule after an empty lap, the random baseline's goals, the frontier baselines'
//! frontiers ([`crate::agent::explore`]; the lanes where a robot has no frontier), or
//! SemGraph-LLM's survey and shadow (UAV) and graph tour then frontiers (UGV). A point the
//! robot gets no closer to for [`SWEEP_PATIENCE_S`] is given up.

use glam::Vec2;

use super::sweep_points;
use crate::agent::blind::standoff_point;
use crate::agent::explore::semgraph::GraphTour;
use crate::agent::explore::FrontierChooser;
use crate::agent::io::Said;
use crate::agent::me::Me;
use crate::agent::tuning::{
    SALIENCE_CUE_FLOOR, SALIENCE_RADIUS_M, SWEEP_PATIENCE_S, SWEEP_POINT_VISITED_M,
    SWEEP_PROGRESS_M, TRIAGE_SURVEY_SPACING_M, WAYPOINT_REACHED_M,
};
use crate::agent::{AgentEvent, AgentSetup, Method, Role};
use crate::belief::Belief;
use crate::camera::Intrinsics;
use crate::rng::Rng;
use crate::scale_law::ScaleLaw;

/// The sweep point being made for, the closest the robot has come to it and when it last
/// came a metre closer.
#[derive(Clone, Copy, Debug)]
struct SweepProgress {
    point_m: Vec2,
    closest_m: f32,
    since_s: f32,
}

/// What the sweep reads besides the robot itself.
pub(crate) struct SweepInputs<'a> {
    /// The robot's belief (posterior and context objects).
    pub belief: &'a Belief,
    /// The cue prior's weights per context label.
    pub cue_prior: &'a [(String, f32)],
    /// The escort point, while the blind UAV escorts.
    pub escort_m: Option<Vec2>,
    /// The UGV's last route ended short of its goal.
    pub parked_short: bool,
    /// The partner's last [POSITION] (SemGraph-LLM's UAV shadows the UGV).
    pub partner_m: Option<Vec2>,
}

/// The sweep's state.
#[derive(Clone, Debug)]
pub(crate) struct Sweeper {
    /// Boustrophedon lanes and the next one.
    lawn: Vec<Vec2>,
    /// The lanes are the blind UAV's triage survey (not spaced at s).
    triage_lanes: bool,
    lawn_next: usize,
    /// Full laps flown.
    lawn_laps: u32,
    /// The value-ordered sweep's points and which are visited.
    points: Vec<Vec2>,
    visited: Vec<bool>,
    /// The current sweep goal.
    goal: Option<Vec2>,
    progress: Option<SweepProgress>,
    /// The random baseline's stream.
    rng: Rng,
    /// The frontier baselines' chooser.
    pub frontier: FrontierChooser,
    /// SemGraph-LLM's graph tour (the UGV's).
    pub tour: GraphTour,
}

impl Sweeper {
    /// The sweep of `setup`'s robot starting in `role`.
    pub fn new(setup: &AgentSetup, role: Role) -> Self {
        let (c, r) = (setup.disk_centre_m, setup.disk_radius_m);
        let law = &setup.law;
        let spacing = if role == Role::Triage {
            TRIAGE_SURVEY_SPACING_M
        } else {
            law.sweep_spacing_m
        };
        let reverse = setup.is_uav() && setup.method == Method::Lawnmower;
        let lawn = sweep_points::boustrophedon(c, r, spacing, reverse);
        let points = sweep_points::sweep_points(c, r, law.sweep_spacing_m);
        let visited = vec![false; points.len()];
        Self {
            lawn,
            triage_lanes: role == Role::Triage,
            lawn_next: 0,
            lawn_laps: 0,
            points,
            visited,
            goal: None,
            progress: None,
            rng: Rng::new(setup.seed, &format!("agent/{}", setup.robot.name())),
            frontier: FrontierChooser::new(setup),
            tour: GraphTour::default(),
        }
    }

    /// How many value-ordered sweep points it lays.
    #[cfg(test)]
    pub fn point_count(&self) -> usize {
        self.points.len()
    }

    /// The current sweep goal.
    pub fn goal(&self) -> Option<Vec2> {
        self.goal
    }

    /// Whether the lanes have been flown to their end at least once.
    pub fn survey_done(&self) -> bool {
        self.lawn_next + 1 >= self.lawn.len() || self.lawn_laps > 0
    }

    /// The idle waypoint: the operator's `redirect` (cleared once reached), else the escort
    /// point, else the method's chooser. `law` is re-derived by the nu-lowering rule.
    pub fn idle_target(
        &mut self,
        me: &Me<'_>,
        inputs: &SweepInputs<'_>,
        law: &mut ScaleLaw,
        redirect: &mut Option<Vec2>,
        said: &mut Said,
    ) -> Vec2 {
        let at = me.at_m;
        if let Some(p) = *redirect {
            if p.distance(at) < WAYPOINT_REACHED_M {
                *redirect = None;
            } else {
                return p;
            }
        }
        if let Some(p) = inputs.escort_m {
            return p;
        }
        let stale = self.goal_stale(me, said);
        let parked_short = inputs.parked_short;
        match me.setup.method {
            Method::Random => {
                let reached = stale
                    || parked_short
                    || self
                        .goal
                        .is_none_or(|g| g.distance(at) < WAYPOINT_REACHED_M);
                if reached {
                    let (c, r) = (me.setup.disk_centre_m, me.setup.disk_radius_m);
                    self.goal = Some(sweep_points::random_goal(&mut self.rng, c, r));
                }
                self.goal.unwrap_or(at)
            }
            Method::Heroic if !me.is_uav() => {
                self.value_ordered_goal(me, stale || parked_short, inputs, law, said)
            }
            Method::Frontier | Method::Vlfm => {
                self.frontier_goal(me, stale || parked_short, inputs, law, said)
            }
            Method::SemGraph => self.semgraph_goal(me, stale || parked_short, inputs, law, said),
            Method::Heroic | Method::Lawnmower => {
                self.lawn_goal(me, stale || parked_short, law, said)
            }
        }
    }

    /// The frontier baselines' goal: the chosen frontier, else (nothing observed yet, as
    /// for a UAV too high to see the ground within its sensing radius, or everything) the
    /// boustrophedon lanes at s. `skip` gives the current goal up.
    fn frontier_goal(
        &mut self,
        me: &Me<'_>,
        skip: bool,
        inputs: &SweepInputs<'_>,
        law: &mut ScaleLaw,
        said: &mut Said,
    ) -> Vec2 {
        match self.frontier.next(me, law, inputs.belief, skip, said) {
            Some(p) => {
                self.goal = Some(p);
                p
            }
            None => self.lawn_goal(me, skip, law, said),
        }
    }

    /// SemGraph-LLM's fixed roles: the UAV flies its one coverage survey (the lanes at s),
    /// then shadows the UGV at the escort standoff; the UGV visits the graph's nodes in the
    /// planner's order, then explores frontiers. `skip` gives the current goal up.
    fn semgraph_goal(
        &mut self,
        me: &Me<'_>,
        skip: bool,
        inputs: &SweepInputs<'_>,
        law: &mut ScaleLaw,
        said: &mut Said,
    ) -> Vec2 {
        if me.is_uav() {
            if self.survey_done() {
                self.goal = None;
                return inputs
                    .partner_m
                    .map_or(me.at_m, |p| standoff_point(me.at_m, p));
            }
            return self.lawn_goal(me, skip, law, said);
        }
        let skip_node = skip && self.goal.is_some() && self.goal == self.tour.current_m();
        if let Some(p) = self.tour.next(me.at_m, skip_node) {
            self.goal = Some(p);
            return p;
        }
        self.frontier_goal(me, skip && !skip_node, inputs, law, said)
    }

    /// Whether the current sweep goal has outlasted [`SWEEP_PATIENCE_S`] without the robot
    /// coming a metre closer (then it is given up, with an event).
    fn goal_stale(&mut self, me: &Me<'_>, said: &mut Said) -> bool {
        let t = me.t_s;
        let Some(goal) = self.goal else {
            self.progress = None;
            return false;
        };
        let d = goal.distance(me.at_m);
        match &mut self.progress {
            Some(p) if p.point_m == goal => {
                if d < p.closest_m - SWEEP_PROGRESS_M {
                    (p.closest_m, p.since_s) = (d, t);
                }
                if t - p.since_s < SWEEP_PATIENCE_S {
                    return false;
                }
            }
            _ => {
                self.progress = Some(SweepProgress {
                    point_m: goal,
                    closest_m: d,
                    since_s: t,
                });
                return false;
            }
        }
        self.progress = None;
        said.event(AgentEvent::SweepPointAbandoned { point_m: goal });
        true
    }

    /// The next boustrophedon lane point; `skip` gives up the current goal. A full lap that
    /// found nothing applies the nu-lowering rule (HEROIC), then the lanes start again.
    fn lawn_goal(&mut self, me: &Me<'_>, skip: bool, law: &mut ScaleLaw, said: &mut Said) -> Vec2 {
        let at = me.at_m;
        if self.lawn.is_empty() {
            return at;
        }
        if let Some(p) = self.lawn.get(self.lawn_next) {
            if p.distance(at) < WAYPOINT_REACHED_M || (skip && self.goal == Some(*p)) {
                self.lawn_next += 1;
            }
        }
        if self.lawn_next >= self.lawn.len() {
            self.lawn_next = 0;
            self.lawn_laps += 1;
            self.lower_nu(me, law, said);
        }
        let p = self.lawn.get(self.lawn_next).copied().unwrap_or(at);
        self.goal = Some(p);
        p
    }

    /// The nu-lowering rule after an empty sweep (HEROIC, either robot, on its own sweep):
    /// the law is re-derived at the lowered nu and the sweep's lanes and points are laid
    /// again at its spacing s. (The role a UAV started in is kept: a lowered nu only makes
    /// a blind UAV blinder, as on every brief where it applies, at 50% visible.)
    fn lower_nu(&mut self, me: &Me<'_>, law: &mut ScaleLaw, said: &mut Said) {
        if !me.heroic() {
            return;
        }
        let Some(lowered) = law.after_empty_sweep(&Intrinsics::PAPER) else {
            return;
        };
        *law = lowered;
        said.event(AgentEvent::NuLowered {
            visible_fraction: lowered.inputs.visible_fraction,
        });
        let (c, r) = (me.setup.disk_centre_m, me.setup.disk_radius_m);
        if !self.triage_lanes {
            let reverse = me.is_uav() && me.setup.method == Method::Lawnmower;
            self.lawn = sweep_points::boustrophedon(c, r, law.sweep_spacing_m, reverse);
            self.lawn_next = 0;
        }
        self.points = sweep_points::sweep_points(c, r, law.sweep_spacing_m);
        self.visited = vec![false; self.points.len()];
        self.goal = None;
    }

    /// The value-ordered sweep's next point; `skip` marks the current goal visited. A sweep
    /// that visited every point without a lead is an empty sweep: the nu-lowering rule.
    fn value_ordered_goal(
        &mut self,
        me: &Me<'_>,
        skip: bool,
        inputs: &SweepInputs<'_>,
        law: &mut ScaleLaw,
        said: &mut Said,
    ) -> Vec2 {
        let at = me.at_m;
        let unreachable = self.goal.filter(|_| skip);
        for (p, v) in self.points.iter().zip(self.visited.iter_mut()) {
            if p.distance(at) < SWEEP_POINT_VISITED_M || Some(*p) == unreachable {
                *v = true;
            }
        }
        if let Some(g) = self.goal {
            let open = self
                .points
                .iter()
                .zip(&self.visited)
                .any(|(p, v)| *p == g && !v);
            if g.distance(at) >= SWEEP_POINT_VISITED_M && open {
                return g;
            }
        }
        if self.visited.iter().all(|v| *v) {
            self.visited.iter_mut().for_each(|v| *v = false);
            self.lower_nu(me, law, said);
        }
        let spacing = law.sweep_spacing_m;
        let salience = |p: Vec2| salience(inputs, p);
        let choice = sweep_points::value_ordered(
            &self.points,
            &self.visited,
            at,
            &inputs.belief.grid,
            &salience,
            spacing,
        );
        let g = choice
            .and_then(|i| self.points.get(i).copied())
            .unwrap_or(at);
        self.goal = Some(g);
        g
    }
}

/// The salience of a sweep point: 1 plus, for each context object near it whose label the
/// cue prior weighs above [`SALIENCE_CUE_FLOOR`], that excess fading with distance.
fn salience(inputs: &SweepInputs<'_>, p: Vec2) -> f32 {
    let mut s = 1.0;
    for o in inputs.belief.context.objects() {
        if let Some((_, w)) = inputs.cue_prior.iter().find(|(l, _)| *l == o.label) {
            let d = o.position_m.distance(p);
            if d < SALIENCE_RADIUS_M {
                s += (w - SALIENCE_CUE_FLOOR).max(0.0) * (1.0 - d / SALIENCE_RADIUS_M);
            }
        }
    }
    s
}
