//! Regression: a UGV investigating a triaged container sometimes stood still for most of
//! a minute. Its orbit point lay inside rubble within 4.5 m, where a route to a blocked
//! cell ends, so the route ended where the UGV already stood: no motion, hence no stall,
//! hence nothing to break the wait until the refine window ran out (disaster seed 101: 48 s
//! motionless at one spot). A route that parks the UGV short of its goal now skips that
//! orbit point, counts as a stall on the approach, and retires a sweep goal. The same wait
//! hit the approach to a partner's [CONVERGE] at a hut ringed by trees (forest seed 109:
//! 180 s still, until the UAV's hold ran out): the approach bearing now turns until the
//! route gets somewhere.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::scene::{Scene, Tier};

/// The longest time the UGV stood still while investigating, seconds.
fn longest_standstill_s(tier: Tier, seed: u64) -> f32 {
    let scene = Scene::generate(tier, seed).unwrap();
    let config = MissionConfig {
        budget_s: 400.0,
        ..MissionConfig::default()
    };
    let mut mission = Mission::new(scene, config, Mode::Lite, None).unwrap();
    let mut events = Vec::new();
    let mut last = mission.ugv().position_m;
    let (mut still_s, mut longest_s) = (0.0_f32, 0.0_f32);
    while !mission.done() {
        for _ in 0..10 {
            mission.step(&mut events).unwrap();
        }
        let p = mission.ugv().position_m;
        let investigating = mission.agents()[1].state_name() == "investigate";
        still_s = if investigating && p.distance(last) < 0.05 {
            still_s + 1.0
        } else {
            0.0
        };
        longest_s = longest_s.max(still_s);
        last = p;
    }
    longest_s
}

#[test]
fn an_investigating_ugv_does_not_stand_still_for_long() {
    for (tier, seed) in [(Tier::Disaster, 101), (Tier::Forest, 109)] {
        let longest_s = longest_standstill_s(tier, seed);
        assert!(
            longest_s <= 30.0,
            "{} seed {seed}: the UGV stood still for {longest_s} s while investigating",
            tier.name()
        );
    }
}
