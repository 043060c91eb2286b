//! Regression: robots that both stood at a church's near wall, holding the triangulated
//! estimate, never co-arrived: the estimate sits on the side the robots looked from, and
//! the church's centre lies across the nave, beyond the UGV's 5 m. After 20 s co-located
//! without success they released the hold and wandered off until the budget ran out
//! (standard seed 107). Now the UGV tries the far side and both flanks first, with the UAV
//! over it.
//!
//! Checked over several church missions rather than the one seed it was found on, so the
//! test keeps its grip when the physics or the sensing shift a trajectory: a co-located
//! hold is released only after the UGV moved round, and moving round does reach the church.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::agent::AgentEvent;
use heroic_engine::mission::{Event, Mission, MissionConfig, Mode};
use heroic_engine::protocol::Sender;
use heroic_engine::scene::{Scene, Tier};

#[test]
fn a_hold_at_the_near_wall_of_a_church_moves_round_before_it_is_released() {
    let mut moved_and_succeeded = 0;
    for seed in [0, 11, 27, 29, 54, 55, 107, 121] {
        let scene = Scene::generate(Tier::Standard, seed).unwrap();
        assert_eq!(scene.primary_target().unwrap().label, "church");
        let mut mission = Mission::new(scene, MissionConfig::default(), Mode::Lite, None).unwrap();
        let (outcome, events) = mission.run().unwrap();
        let mut moves_this_hold = 0;
        let mut moves = 0;
        for e in &events {
            match e {
                Event::Agent {
                    robot: Sender::Ugv,
                    decision,
                    ..
                } => match decision {
                    AgentEvent::HoldStarted { .. } => moves_this_hold = 0,
                    AgentEvent::HoldMoved { .. } => {
                        moves_this_hold += 1;
                        moves += 1;
                    }
                    _ => {}
                },
                Event::Message {
                    from: Sender::Ugv,
                    text,
                    t_s,
                    ..
                } if text.contains("released hold") && text.contains("co-located") => {
                    assert!(
                        moves_this_hold >= 1,
                        "seed {seed}: at {t_s} s the UGV released a co-located hold without moving round"
                    );
                }
                _ => {}
            }
        }
        if moves > 0 && outcome.success {
            assert!(outcome.ugv_distance_m <= 5.0, "seed {seed}: {outcome:?}");
            moved_and_succeeded += 1;
        }
    }
    assert!(
        moved_and_succeeded >= 3,
        "moving round reached the church in only {moved_and_succeeded} of the missions"
    );
}
