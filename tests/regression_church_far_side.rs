//! Regression: robots that both stood at a church's near wall, holding the triangulated
//! estimate, never co-arrived: the estimate sits on the side the robots looked from, and
//! the church's centre lies across the nave, beyond the UGV's 5 m. After 20 s co-located
//! without success they released the hold and wandered off until the budget ran out.
//! Now the UGV tries the far side and both flanks first, with the UAV over it.
//!
//! (Found on standard seed 107; since the bodies follow the terrain analytically that
//! episode finds the church only near the end of the budget, so the test runs seed 121,
//! where the same near-wall hold happens early.)
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::agent::AgentEvent;
use heroic_engine::mission::{Event, Mission, MissionConfig, Mode};
use heroic_engine::scene::{Scene, Tier};

#[test]
fn a_hold_at_the_near_wall_of_a_church_moves_round_and_succeeds() {
    let scene = Scene::generate(Tier::Standard, 121).unwrap();
    assert_eq!(scene.primary_target().unwrap().label, "church");
    let mut mission = Mission::new(scene, MissionConfig::default(), Mode::Lite, None).unwrap();
    let (outcome, events) = mission.run().unwrap();
    let moved = events
        .iter()
        .filter(|e| {
            matches!(
                e,
                Event::Agent {
                    decision: AgentEvent::HoldMoved { .. },
                    ..
                }
            )
        })
        .count();
    assert!(moved >= 1, "the UGV never tried another side");
    assert!(outcome.success, "{outcome:?}");
    assert!(outcome.ugv_distance_m <= 5.0);
}
