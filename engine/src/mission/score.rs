//! Scoring: the co-arrival success criterion (paper, Eq. success) per victim, both robots
//! within their arrival radii for the dwell, and how a mission ended ([`Outcome`]).

use glam::Vec2;
use serde::{Deserialize, Serialize};

use crate::mission::events::Event;
use crate::paper;
use crate::scene::Scene;

/// How a mission ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Both robots held the primary victim's radii for the dwell within the budget.
    pub success: bool,
    /// T*, the time the dwell completed, seconds.
    pub t_star_s: Option<f32>,
    /// Mission time at the end, seconds.
    pub ended_s: f32,
    /// Final planar distance of the UAV to the primary victim, metres.
    pub uav_distance_m: f32,
    /// Final planar distance of the UGV, metres.
    pub ugv_distance_m: f32,
    /// Every victim co-arrived at, in order.
    pub victims_found: Vec<u32>,
}

impl Outcome {
    /// The outcome of a mission stopped at `ended_s` that never ended: no success, no
    /// distances.
    pub(crate) fn unended(ended_s: f32) -> Self {
        Self {
            success: false,
            t_star_s: None,
            ended_s,
            uav_distance_m: f32::NAN,
            ugv_distance_m: f32::NAN,
            victims_found: Vec::new(),
        }
    }
}

/// The scorer of one mission: each victim's dwell so far, the victims found, and the
/// outcome once the mission has ended.
pub(crate) struct Scorer {
    dwell_s: Vec<(u32, f32)>,
    found: Vec<u32>,
    outcome: Option<Outcome>,
}

impl Scorer {
    /// A scorer for every victim of `scene`, none dwelt at yet.
    pub(crate) fn new(scene: &Scene) -> Self {
        Self {
            dwell_s: scene.truth.target_ids.iter().map(|id| (*id, 0.0)).collect(),
            found: Vec::new(),
            outcome: None,
        }
    }

    /// The outcome, once the mission has ended.
    pub(crate) fn outcome(&self) -> Option<&Outcome> {
        self.outcome.as_ref()
    }

    /// The co-arrival criterion after a step of `dt_s` ending at `t`, per victim: both
    /// robots (at `team_xy_m`, UAV first) within their radii for the dwell. Finding the
    /// primary victim ends the mission in success.
    pub(crate) fn score(
        &mut self,
        scene: &Scene,
        team_xy_m: [Vec2; 2],
        dt_s: f32,
        t: f32,
        events: &mut Vec<Event>,
    ) {
        let [uav, ugv] = team_xy_m;
        let primary = scene.truth.primary_id;
        let mut primary_done = false;
        for k in 0..self.dwell_s.len() {
            let (id, dwell) = self.dwell_s[k];
            let Some(victim) = scene.entity(id).map(|e| e.position_xy()) else {
                continue;
            };
            let inside = uav.distance(victim) <= paper::ARRIVAL_RADIUS_UAV_M
                && ugv.distance(victim) <= paper::ARRIVAL_RADIUS_UGV_M;
            let dwell = if inside { dwell + dt_s } else { 0.0 };
            self.dwell_s[k].1 = dwell;
            if dwell + 1e-4 >= paper::DWELL_S && !self.found.contains(&id) {
                self.found.push(id);
                events.push(Event::VictimFound {
                    t_s: t,
                    id,
                    primary: id == primary,
                });
                primary_done |= id == primary;
            }
        }
        if primary_done {
            self.finish(scene, team_xy_m, t, true, events);
        }
    }

    /// Ends the mission at `t` with the team at `team_xy_m` (UAV first).
    pub(crate) fn finish(
        &mut self,
        scene: &Scene,
        team_xy_m: [Vec2; 2],
        t: f32,
        success: bool,
        events: &mut Vec<Event>,
    ) {
        let [uav, ugv] = team_xy_m;
        let victim = scene
            .primary_target()
            .map_or(Vec2::ZERO, |e| e.position_xy());
        events.push(Event::Outcome { t_s: t, success });
        self.outcome = Some(Outcome {
            success,
            t_star_s: success.then_some(t),
            ended_s: t,
            uav_distance_m: uav.distance(victim),
            ugv_distance_m: ugv.distance(victim),
            victims_found: self.found.clone(),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;

    /// The dwell completes only with both robots inside; the primary victim ends the
    /// mission in success, once.
    #[test]
    fn co_arrival_for_the_dwell_finds_the_primary_victim() {
        let Ok(scene) = Scene::generate(Tier::Standard, 1) else {
            panic!("scene");
        };
        let Some(victim) = scene.primary_target().map(|e| e.position_xy()) else {
            panic!("target");
        };
        let far = victim + Vec2::splat(100.0);
        let mut scorer = Scorer::new(&scene);
        let mut events = Vec::new();
        let steps = (paper::DWELL_S / 0.1).ceil() as u32 + 1;
        for n in 0..steps {
            scorer.score(&scene, [victim, far], 0.1, n as f32 * 0.1, &mut events);
        }
        assert!(scorer.outcome().is_none(), "the UGV was never there");
        for n in 0..steps {
            scorer.score(&scene, [victim, victim], 0.1, n as f32 * 0.1, &mut events);
        }
        let Some(outcome) = scorer.outcome() else {
            panic!("no outcome: {events:?}");
        };
        assert!(outcome.success);
        assert_eq!(outcome.victims_found, vec![scene.truth.primary_id]);
        assert_eq!(outcome.uav_distance_m, 0.0);
        assert_eq!(
            events
                .iter()
                .filter(|e| matches!(e, Event::Outcome { .. }))
                .count(),
            1
        );
    }
}
