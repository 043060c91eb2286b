//! The UGV's wedge escape (a rule beyond the paper's back-off): it keeps breadcrumbs,
//! notices when it has stayed within [`WEDGE_RADIUS_M`] for [`WEDGE_WINDOW_S`] while bound
//! for a goal farther off (outside holds), and then retraces the trail until
//! [`ESCAPE_DISTANCE_M`] from the wedge: the way it came is the one way it knows it can go.
//! An escape that gets it nowhere means it is trapped: it stands still a while.

use std::collections::VecDeque;

use glam::Vec2;

use crate::agent::io::Said;
use crate::agent::me::Me;
use crate::agent::tuning::{
    ESCAPE_DISTANCE_M, ESCAPE_TIMEOUT_S, TRAIL_LEN, TRAIL_SPACING_M, TRAPPED_MOVE_M,
    TRAPPED_WAIT_S, WAYPOINT_PASSED_M, WEDGE_BOUND_ELSEWHERE_M, WEDGE_RADIUS_M, WEDGE_SPAN_SLACK_S,
    WEDGE_WINDOW_S,
};
use crate::agent::AgentEvent;

/// A wedge escape under way.
#[derive(Clone, Debug)]
struct Escape {
    /// The breadcrumbs back, newest first.
    path: Vec<Vec2>,
    /// The next one.
    next: usize,
    /// When it gives up, seconds.
    until_s: f32,
    /// Where it started.
    from_m: Vec2,
}

/// What the watch decided this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Wedge {
    /// Not wedged: drive on.
    Free,
    /// An escape just ended: drive on, planning the route afresh.
    Released,
    /// Escaping (or trapped): make for this point.
    Steer(Vec2),
}

/// The UGV's breadcrumbs, its recent positions and any escape under way.
#[derive(Clone, Debug)]
pub(crate) struct WedgeWatch {
    /// Where it has been, a metre apart, newest last.
    trail: VecDeque<Vec2>,
    /// Its positions over the last [`WEDGE_WINDOW_S`], with their times.
    recent: VecDeque<(f32, Vec2)>,
    escape: Option<Escape>,
    /// Until when a UGV that could not get out of a wedge stands still, seconds.
    trapped_until_s: f32,
}

impl Default for WedgeWatch {
    fn default() -> Self {
        Self {
            trail: VecDeque::new(),
            recent: VecDeque::new(),
            escape: None,
            trapped_until_s: f32::NEG_INFINITY,
        }
    }
}

impl WedgeWatch {
    /// One tick: `intent` is where the reflex wants to go, `holding` whether it holds.
    pub fn watch(&mut self, me: &Me<'_>, intent: Vec2, holding: bool, said: &mut Said) -> Wedge {
        let (t, at) = (me.t_s, me.at_m);
        self.remember(t, at);
        if t < self.trapped_until_s {
            return Wedge::Steer(at);
        }
        if let Some(escape) = &mut self.escape {
            while escape
                .path
                .get(escape.next)
                .is_some_and(|w| w.distance(at) < WAYPOINT_PASSED_M)
            {
                escape.next += 1;
            }
            match escape.path.get(escape.next) {
                Some(w) if t < escape.until_s => return Wedge::Steer(*w),
                _ => {
                    if escape.from_m.distance(at) < TRAPPED_MOVE_M {
                        self.trapped_until_s = t + TRAPPED_WAIT_S;
                        said.event(AgentEvent::Trapped { at_m: at });
                    }
                    self.escape = None;
                    self.recent.clear();
                    return Wedge::Released;
                }
            }
        }
        if !self.wedged(t, at, intent, holding) {
            return Wedge::Free;
        }
        // Back along the trail, newest first, to the first crumb far enough away.
        let mut path = Vec::new();
        for c in self.trail.iter().rev() {
            path.push(*c);
            if c.distance(at) >= ESCAPE_DISTANCE_M {
                break;
            }
        }
        let Some(&to) = path.last().filter(|c| c.distance(at) >= ESCAPE_DISTANCE_M) else {
            self.recent.clear();
            return Wedge::Free;
        };
        said.event(AgentEvent::WedgeEscape {
            from_m: at,
            to_m: to,
        });
        self.escape = Some(Escape {
            path,
            next: 0,
            until_s: t + ESCAPE_TIMEOUT_S,
            from_m: at,
        });
        self.watch(me, intent, holding, said)
    }

    /// Whether an escape is under way.
    #[cfg(test)]
    pub fn escaping(&self) -> bool {
        self.escape.is_some()
    }

    /// Drops a breadcrumb a metre on and keeps the last [`WEDGE_WINDOW_S`] of positions.
    fn remember(&mut self, t: f32, at: Vec2) {
        if self
            .trail
            .back()
            .is_none_or(|c| c.distance(at) >= TRAIL_SPACING_M)
        {
            self.trail.push_back(at);
            if self.trail.len() > TRAIL_LEN {
                self.trail.pop_front();
            }
        }
        self.recent.push_back((t, at));
        while self
            .recent
            .front()
            .is_some_and(|(t0, _)| t - *t0 > WEDGE_WINDOW_S)
        {
            self.recent.pop_front();
        }
    }

    /// Whether it has stayed within [`WEDGE_RADIUS_M`] for the whole window while bound
    /// elsewhere (outside holds).
    fn wedged(&self, t: f32, at: Vec2, intent: Vec2, holding: bool) -> bool {
        let bound_elsewhere = intent.distance(at) > WEDGE_BOUND_ELSEWHERE_M;
        let spanned = self
            .recent
            .front()
            .is_some_and(|(t0, _)| t - *t0 >= WEDGE_WINDOW_S - WEDGE_SPAN_SLACK_S);
        !holding
            && bound_elsewhere
            && spanned
            && self
                .recent
                .iter()
                .all(|(_, p)| p.distance(at) <= WEDGE_RADIUS_M)
    }
}
