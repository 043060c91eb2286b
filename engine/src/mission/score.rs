//! Scoring: the co-arrival success criterion (paper, Eq. success) per victim, both robots
//! within their arrival radii for the dwell, and how a mission ended ([`Outcome`]); beside
//! it, the team's own claim ([`claim`](super::claim)): its [MISSION COMPLETE] messages and
//! gate passes, scored against the truth.

use glam::Vec2;

use crate::mission::claim::Claims;
use crate::mission::events::Event;
use crate::mission::failure::Diagnosis;
use crate::mission::outcome::Outcome;
use crate::paper;
use crate::scene::Scene;

/// The scorer of one mission: each victim's dwell so far, the victims found, the team's
/// claims so far, and the outcome once the mission has ended.
pub(crate) struct Scorer {
    dwell_s: Vec<(u32, f32)>,
    found: Vec<u32>,
    claims: Claims,
    diagnosis: Diagnosis,
    outcome: Option<Outcome>,
}

impl Scorer {
    /// A scorer for every victim of `scene`, none dwelt at yet.
    pub(crate) fn new(scene: &Scene) -> Self {
        Self {
            dwell_s: scene.truth.target_ids.iter().map(|id| (*id, 0.0)).collect(),
            found: Vec::new(),
            claims: Claims::default(),
            diagnosis: Diagnosis::default(),
            outcome: None,
        }
    }

    /// The outcome, once the mission has ended.
    pub(crate) fn outcome(&self) -> Option<&Outcome> {
        self.outcome.as_ref()
    }

    /// The outcome of a mission stopped at `ended_s` that never ended: no success, no
    /// distances, the claims scored so far.
    pub(crate) fn unended(&self, ended_s: f32) -> Outcome {
        Outcome {
            failure_cause: Some(self.diagnosis.cause()),
            ..Outcome::scored(false, ended_s, &self.claims)
        }
    }

    /// Notes what the agents' beliefs hold after a reflex tick (for a failure's cause).
    pub(crate) fn observe_beliefs(
        &mut self,
        scene: &Scene,
        agents: [&heroic_robot::agent::Agent; 2],
    ) {
        if self.outcome.is_none() {
            self.diagnosis.observe_beliefs(scene, agents);
        }
    }

    /// Scores the team's claims among `events`, the events of the step being scored (call
    /// before [`Scorer::score`], so that a claim made on the step of T* counts by T*).
    /// Nothing is scored once the mission has ended.
    pub(crate) fn observe(&mut self, scene: &Scene, events: &[Event]) {
        if self.outcome.is_none() {
            self.claims.observe(scene, events);
            self.diagnosis.observe(scene, events);
        }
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
        self.diagnosis.observe_ugv(scene, ugv);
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
            uav_distance_m: uav.distance(victim),
            ugv_distance_m: ugv.distance(victim),
            victims_found: self.found.clone(),
            failure_cause: (!success).then(|| self.diagnosis.cause()),
            ..Outcome::scored(success, t, &self.claims)
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;
    use heroic_robot::agent::AgentEvent;
    use heroic_robot::protocol::{self, Sender, Tag};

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

    /// The primary target's position on `scene` (standard tier, seed 1: one bench).
    fn scene_and_victim() -> (Scene, Vec2) {
        let Ok(scene) = Scene::generate(Tier::Standard, 1) else {
            panic!("scene");
        };
        let Some(victim) = scene.primary_target().map(|e| e.position_xy()) else {
            panic!("target");
        };
        (scene, victim)
    }

    /// The UGV's [MISSION COMPLETE] at `point_m`, as the log has it.
    fn complete(t_s: f32, point_m: Vec2) -> Event {
        let m = protocol::Message::new(Sender::Ugv, Tag::MissionComplete, Some(point_m), "");
        Event::Message {
            t_s,
            from: Sender::Ugv,
            tag: Some(Tag::MissionComplete),
            text: protocol::format(&m),
        }
    }

    /// Runs the team, both at the victim, through the dwell from t = 0, the events of
    /// `claims` (time, event) observed on their steps; the outcome.
    fn dwell_with(scene: &Scene, victim: Vec2, claims: Vec<(f32, Event)>) -> Outcome {
        let mut scorer = Scorer::new(scene);
        let mut events = Vec::new();
        let mut n = 0;
        while scorer.outcome().is_none() && n < 1000 {
            let t = n as f32 * 0.1;
            let logged = events.len();
            events.extend(
                claims
                    .iter()
                    .filter(|(at, _)| (at - t).abs() < 0.05)
                    .map(|c| c.1.clone()),
            );
            scorer.observe(scene, &events[logged..]);
            scorer.score(scene, [victim, victim], 0.1, t, &mut events);
            n += 1;
        }
        let Some(outcome) = scorer.outcome().cloned() else {
            panic!("no outcome");
        };
        outcome
    }

    /// A success without a [MISSION COMPLETE] is not declared; one with a true one is;
    /// one whose only [MISSION COMPLETE] is 11 m off counts it false and is not declared.
    #[test]
    fn a_success_is_declared_only_by_a_true_mission_complete() {
        let (scene, victim) = scene_and_victim();
        let silent = dwell_with(&scene, victim, Vec::new());
        assert!(silent.success);
        assert_eq!(
            silent.format_version,
            crate::mission::OUTCOME_FORMAT_VERSION
        );
        assert!(!silent.declared);
        assert_eq!(silent.mission_complete_messages, 0);
        let said = dwell_with(&scene, victim, vec![(1.0, complete(1.0, victim))]);
        assert!(said.declared);
        assert_eq!(
            (said.false_declarations, said.mission_complete_messages),
            (0, 1)
        );
        let off = victim + Vec2::new(11.0, 0.0);
        let wrong = dwell_with(&scene, victim, vec![(1.0, complete(1.0, off))]);
        assert!(wrong.success && !wrong.declared);
        assert_eq!(
            (wrong.false_declarations, wrong.mission_complete_messages),
            (1, 1)
        );
    }

    /// Claims after the end are not scored: a [MISSION COMPLETE] after T* neither declares
    /// the success nor counts.
    #[test]
    fn claims_after_the_end_are_not_scored() {
        let (scene, victim) = scene_and_victim();
        let mut scorer = Scorer::new(&scene);
        let mut events = Vec::new();
        scorer.finish(&scene, [victim, victim], 5.0, true, &mut events);
        scorer.observe(&scene, &[complete(6.0, victim)]);
        let Some(outcome) = scorer.outcome() else {
            panic!("no outcome");
        };
        assert!(!outcome.declared);
        assert_eq!(outcome.mission_complete_messages, 0);
    }

    /// A gate pass at the victim before T* identifies it; the unended outcome carries the
    /// claims scored so far.
    #[test]
    fn a_gate_pass_at_the_victim_identifies_it() {
        let (scene, victim) = scene_and_victim();
        let gate = |site_m: Vec2| Event::Agent {
            t_s: 1.0,
            robot: Sender::Ugv,
            decision: AgentEvent::Gate {
                site_m,
                passed: true,
                reason: "test".into(),
            },
        };
        let far = dwell_with(&scene, victim, vec![(1.0, gate(victim + Vec2::splat(8.0)))]);
        assert!(far.success && !far.identified);
        let near = dwell_with(&scene, victim, vec![(1.0, gate(victim))]);
        assert!(near.identified);
        let mut scorer = Scorer::new(&scene);
        scorer.observe(&scene, &[gate(victim), complete(2.0, victim)]);
        let unended = scorer.unended(3.0);
        assert!(unended.identified && !unended.success && !unended.declared);
        assert_eq!(unended.mission_complete_messages, 1);
    }
}
