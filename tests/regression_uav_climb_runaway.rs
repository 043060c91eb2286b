//! Regression: a UAV wedged under a tree crown stalled every second, and each stall raised
//! its cruise altitude by 4 m for good: in eight seconds a standard-tier searcher went from
//! 6 m to 38 m, where its detector could no longer resolve the bench it was looking for,
//! and never came down. A stall now also backs the UAV off, and a clear spell brings it
//! back down to the law's altitude.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::{Vec2, Vec3};
use heroic_engine::agent::{Agent, AgentEvent, AgentSetup, Method, RobotState, Tick};
use heroic_engine::protocol::Sender;
use heroic_engine::scale_law::ScaleLaw;

fn tick(agent: &mut Agent, t: f32, stalled: bool) -> f32 {
    let act = agent.tick(&Tick {
        t_s: t,
        state: RobotState {
            position_m: Vec3::new(5.0, 5.0, 6.0),
            heading_rad: 0.3,
        },
        observation: None,
        messages: &[],
        partner_heard: false,
        stalled,
        verdict: None,
    });
    assert!(act
        .events
        .iter()
        .all(|e| !matches!(e, AgentEvent::Climbed { altitude_m } if *altitude_m > 38.0)));
    act.command.target_m.z
}

#[test]
fn a_stalled_uav_climbs_within_bounds_and_comes_back_down() {
    let (brief, law) = ScaleLaw::from_text("Find the bench.").unwrap();
    assert!(!law.blind);
    let mut uav = Agent::new(AgentSetup {
        robot: Sender::Uav,
        brief,
        law,
        disk_centre_m: Vec2::ZERO,
        disk_radius_m: 60.0,
        method: Method::Heroic,
        seed: 3,
        ablations: Default::default(),
        cue_prior: None,
    });
    let cruise = tick(&mut uav, 1.0, false);
    assert!((cruise - law.altitude_m).abs() < 1e-3);
    let mut highest: f32 = 0.0;
    for k in 0..30 {
        highest = highest.max(tick(&mut uav, 2.0 + k as f32, true));
    }
    assert!(highest > cruise, "a stall must climb");
    assert!(highest <= 38.0 + 1e-3, "climbed to {highest} m");
    // Two minutes clear: back at the law's altitude, where the bench is resolvable.
    let mut z = highest;
    for k in 0..120 {
        z = tick(&mut uav, 40.0 + k as f32, false);
    }
    assert!((z - law.altitude_m).abs() < 1e-3, "still at {z} m");
}
