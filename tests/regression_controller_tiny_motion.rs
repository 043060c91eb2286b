//! Regression: where no collider was in reach, `World::move_body` skipped rapier's
//! character controller and made the commanded motion, however short; the controller
//! itself makes no motion of 1e-5 m or less. A UAV hovering in the hiker tier's canopy was
//! asked the controller in one place and skipped it a few centimetres on, so it crept by
//! 1e-7 m steps in one and not in the other, and the event log depended on whether a
//! collider's bounds (not its shape) reached the body. The skip now answers as the
//! controller does.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::{Vec2, Vec3};
use heroic_engine::scene::{Scene, Tier};
use heroic_engine::world::{Uav, UavParams, World};

#[test]
fn a_hovering_uav_in_free_space_does_not_creep() {
    let scene = Scene::generate(Tier::Standard, 0).unwrap();
    let world = World::from_scene(&scene).unwrap();
    let xy = Vec2::new(0.0, 0.0);
    let mut uav = Uav::hovering(&world, xy, 30.0, 0.0, 1.0, UavParams::default());
    let start = uav.position_m;
    for _ in 0..100 {
        // A target a hair's breadth away, as a hover's command often is after rounding.
        uav.fly_toward(&world, start + Vec3::new(2.0e-7, 0.0, 0.0), 0.1);
    }
    assert_eq!(
        uav.position_m, start,
        "crept from {start} to {}",
        uav.position_m
    );
    // A real motion is still made in full.
    uav.fly_toward(&world, start + Vec3::new(0.3, 0.0, 0.0), 0.1);
    assert!(
        (uav.position_m.x - start.x - 0.3).abs() < 1e-4,
        "{}",
        uav.position_m
    );
}
