//! Regression: the church's nave was 9 m wide, so its centre (the target point) lay more
//! than 5 m from any spot outside its walls and no UGV could ever co-arrive. A UGV driven
//! at a church must end within its 5 m arrival radius.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::paper;
use heroic_engine::scene::{Scene, Tier};
use heroic_engine::world::{Ugv, UgvParams, World};
use heroic_tests::drive_route;

#[test]
fn a_ugv_can_stand_within_five_metres_of_a_church() {
    let mut checked = 0;
    for seed in 0..40 {
        let scene = Scene::generate(Tier::Standard, seed).unwrap();
        let church = scene.primary_target().unwrap();
        if church.label != "church" {
            continue;
        }
        let world = World::from_scene(&scene).unwrap();
        // From the side of the nave, straight at its centre.
        let side = glam::Vec2::from_angle(church.yaw_rad).perp();
        let start = church.position_xy() + side * 12.0;
        let mut ugv = Ugv::new(&world, start, 0.0, UgvParams::default());
        drive_route(&world, &mut ugv, &[church.position_xy()], 30.0);
        let d = ugv.position_xy().distance(church.position_xy());
        assert!(
            d <= paper::ARRIVAL_RADIUS_UGV_M,
            "seed {seed}: stopped {d:.2} m from the church"
        );
        checked += 1;
    }
    assert!(checked >= 3);
}
