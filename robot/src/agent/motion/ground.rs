//! The UGV's pilot, in precedence order: a wedge escape ([`super::wedge`]), the stall
//! back-off (the cell ahead marked blocked, back off, then try to one side), a [GUIDE]
//! waypoint while investigating (advice: followed, then the UGV's own route), and the A*
//! route round what the height map knows when the straight line is blocked
//! ([`super::route`]). It also notices when its route parks it short of its goal.

use glam::Vec2;

use super::route::{self, RouteSearch};
use super::wedge::{Wedge, WedgeWatch};
use super::{Backoff, ReflexState};
use crate::agent::io::Said;
use crate::agent::me::Me;
use crate::agent::tuning::{
    PARKED_SHORT_GOAL_M, PARKED_SHORT_STEP_M, ROUTE_KEEP_GOAL_SHIFT_M, ROUTE_LOOKAHEAD_M,
    ROUTE_NEEDED_BEYOND_M, ROUTE_RETRY_S, STALL_AHEAD_M, UGV_BACKOFF_BACK_M,
    UGV_BACKOFF_BACK_TURN_FRACTION, UGV_BACKOFF_S, UGV_BACKOFF_SIDE_M, UGV_BACKOFF_TURN_RAD,
    WAYPOINT_PASSED_M,
};
use crate::belief::HeightMap;

/// [GUIDE] advice: the waypoints and the next one.
#[derive(Clone, Debug)]
struct GuideAdvice {
    waypoints: Vec<Vec2>,
    next: usize,
}

/// The UGV's route: the goal it was planned for and its cells.
#[derive(Clone, Debug, Default)]
struct Routes {
    current: Option<(Vec2, Vec<Vec2>)>,
    /// The route search's memory, kept between searches.
    search: RouteSearch,
    /// The goal of the last failed search and when it failed.
    failed: Option<(Vec2, f32)>,
}

/// The UGV's pilot state.
#[derive(Clone, Debug, Default)]
pub(crate) struct GroundPilot {
    backoff: Backoff,
    /// Back-offs so far (they alternate sides).
    detours: u32,
    routes: Routes,
    guide: Option<GuideAdvice>,
    wedge: WedgeWatch,
    /// The last route ended where the UGV stands, short of a goal it cannot reach (inside
    /// rubble or behind a wall): the goal is given up rather than waited for.
    parked_short: bool,
}

impl GroundPilot {
    /// The last route ended short of a goal it cannot reach.
    pub fn parked_short(&self) -> bool {
        self.parked_short
    }

    /// Takes a [GUIDE]'s waypoints as advice.
    pub fn guide(&mut self, waypoints: Vec<Vec2>) {
        self.guide = Some(GuideAdvice { waypoints, next: 0 });
    }

    /// Drops the [GUIDE] advice.
    pub fn drop_guide(&mut self) {
        self.guide = None;
    }

    /// The planar target toward `intent`.
    pub fn drive(
        &mut self,
        me: &Me<'_>,
        intent: Vec2,
        reflex: ReflexState,
        map: &mut HeightMap,
        said: &mut Said,
    ) -> Vec2 {
        self.parked_short = false;
        match self.wedge.watch(me, intent, reflex.holding, said) {
            Wedge::Steer(p) => return p,
            Wedge::Released => self.routes.current = None,
            Wedge::Free => {}
        }
        if let Some(p) = self.back_off(me, map) {
            return p;
        }
        let goal = if reflex.investigating {
            self.follow_guide(me.at_m).unwrap_or(intent)
        } else {
            intent
        };
        self.route(me, map, goal)
    }

    /// The stall back-off: on a stall, mark the cell ahead blocked and back off to one side
    /// (alternating); while it lasts, its target.
    fn back_off(&mut self, me: &Me<'_>, map: &mut HeightMap) -> Option<Vec2> {
        let (t, at, heading) = (me.t_s, me.at_m, me.heading_rad);
        if me.stalled && t >= self.backoff.until_s {
            let ahead = at + Vec2::from_angle(heading) * STALL_AHEAD_M;
            map.mark_blocked(ahead);
            self.detours += 1;
            let side = if self.detours.is_multiple_of(2) {
                UGV_BACKOFF_TURN_RAD
            } else {
                -UGV_BACKOFF_TURN_RAD
            };
            let back = Vec2::from_angle(
                heading + std::f32::consts::PI + side * UGV_BACKOFF_BACK_TURN_FRACTION,
            );
            self.backoff = Backoff {
                until_s: t + UGV_BACKOFF_S,
                target_m: at
                    + back * UGV_BACKOFF_BACK_M
                    + Vec2::from_angle(heading + side) * UGV_BACKOFF_SIDE_M,
            };
        }
        (t < self.backoff.until_s).then_some(self.backoff.target_m)
    }

    /// The next [GUIDE] waypoint not yet passed (the advice is dropped when all are).
    fn follow_guide(&mut self, at: Vec2) -> Option<Vec2> {
        let guide = self.guide.as_mut()?;
        while guide
            .waypoints
            .get(guide.next)
            .is_some_and(|w| w.distance(at) < WAYPOINT_PASSED_M)
        {
            guide.next += 1;
        }
        let next = guide.waypoints.get(guide.next).copied();
        if next.is_none() {
            self.guide = None;
        }
        next
    }

    /// Routes round what the height map knows when the straight line to `goal` is
    /// blocked: the route is kept while its goal moves little and no segment is blocked,
    /// and a failed search is not rerun for the same goal at once (the map changes little
    /// in a second, and a failing search expands every cell in reach).
    fn route(&mut self, me: &Me<'_>, map: &HeightMap, goal: Vec2) -> Vec2 {
        let (t, at) = (me.t_s, me.at_m);
        if goal.distance(at) < ROUTE_NEEDED_BEYOND_M || !route::segment_blocked(map, at, goal) {
            self.routes.current = None;
            return goal;
        }
        let routes = &mut self.routes;
        let stale = routes.current.as_ref().is_none_or(|(g, path)| {
            g.distance(goal) > ROUTE_KEEP_GOAL_SHIFT_M
                || path
                    .windows(2)
                    .any(|w| route::segment_blocked(map, w[0], w[1]))
        });
        let failed_lately = routes.failed.is_some_and(|(g, when)| {
            g.distance(goal) <= ROUTE_KEEP_GOAL_SHIFT_M && t - when < ROUTE_RETRY_S
        });
        if stale && !failed_lately {
            routes.current = routes.search.plan(map, at, goal).map(|p| (goal, p));
            routes.failed = routes.current.is_none().then_some((goal, t));
        }
        let target = routes
            .current
            .as_ref()
            .and_then(|(_, path)| route::lookahead(map, path, at, ROUTE_LOOKAHEAD_M))
            .unwrap_or(goal);
        self.parked_short =
            goal.distance(at) > PARKED_SHORT_GOAL_M && target.distance(at) < PARKED_SHORT_STEP_M;
        target
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::{AgentSetup, RobotState, Tick};
    use crate::protocol::Sender;

    fn setup() -> AgentSetup {
        crate::agent::tests::setup(Sender::Ugv, "Find the person.")
    }

    /// One drive at `t_s` from `at` toward `intent`.
    fn drive(
        pilot: &mut GroundPilot,
        setup: &AgentSetup,
        t_s: f32,
        at: Vec2,
        stalled: bool,
        intent: Vec2,
        investigating: bool,
    ) -> Vec2 {
        let tick = Tick {
            t_s,
            state: RobotState {
                position_m: at.extend(0.0),
                heading_rad: 0.0,
            },
            observation: None,
            messages: &[],
            partner_heard: false,
            stalled,
            verdict: None,
        };
        let me = Me::new(setup, &tick);
        let mut map = HeightMap::new(Vec2::ZERO, 40.0);
        let reflex = ReflexState {
            investigating,
            holding: false,
        };
        pilot.drive(&me, intent, reflex, &mut map, &mut Said::default())
    }

    #[test]
    fn the_precedence_is_wedge_then_back_off_then_guide_then_the_intent() {
        let setup = setup();
        let goal = Vec2::new(20.0, 0.0);
        let mut pilot = GroundPilot::default();
        // Nothing in the way: the intent itself.
        assert_eq!(
            drive(&mut pilot, &setup, 0.0, Vec2::ZERO, false, goal, false),
            goal
        );
        // A [GUIDE] is followed while investigating, not while sweeping.
        pilot.guide(vec![Vec2::new(0.0, 5.0), Vec2::new(5.0, 5.0)]);
        assert_eq!(
            drive(&mut pilot, &setup, 1.0, Vec2::ZERO, false, goal, false),
            goal
        );
        let guided = drive(&mut pilot, &setup, 2.0, Vec2::ZERO, false, goal, true);
        assert_eq!(guided, Vec2::new(0.0, 5.0));
        // A stall backs off, over the guide, for the back-off's length.
        let backed = drive(&mut pilot, &setup, 3.0, Vec2::ZERO, true, goal, true);
        assert!(backed.x < 0.0, "backs away from its heading: {backed}");
        let still = drive(
            &mut pilot,
            &setup,
            3.0 + UGV_BACKOFF_S - 0.5,
            Vec2::ZERO,
            false,
            goal,
            true,
        );
        assert_eq!(still, backed);
        let after = drive(
            &mut pilot,
            &setup,
            3.0 + UGV_BACKOFF_S,
            Vec2::ZERO,
            false,
            goal,
            true,
        );
        assert_eq!(after, Vec2::new(0.0, 5.0));

        // Wedged (ten metres of trail, then a wall for the wedge window): the escape goes
        // first, stall or no stall.
        let mut pilot = GroundPilot::default();
        let mut t = 0.0;
        for k in 0..=10 {
            drive(
                &mut pilot,
                &setup,
                t,
                Vec2::new(k as f32 - 10.0, 0.0),
                false,
                goal,
                false,
            );
            t += 1.0;
        }
        let wall = Vec2::ZERO;
        let mut escaped = None;
        for _ in 0..60 {
            let target = drive(&mut pilot, &setup, t, wall, true, goal, true);
            if pilot.wedge.escaping() {
                escaped = Some(target);
                break;
            }
            t += 1.0;
        }
        let target = escaped.expect("no wedge escape");
        assert!(
            target.x < wall.x && target.y.abs() < 1e-4,
            "back along the trail: {target}"
        );
    }
}
