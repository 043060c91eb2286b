//! Regression: a route to a target inside a building ended at the first cell it reached
//! within the 4.5 m end radius, the cheapest to reach, on the rim of that radius: a UGV
//! coming at a church from its end stood 4.5 m from the estimate while the long wall ran
//! 1 m from it. Now the route walks on inside the radius to the reachable cell nearest
//! the target.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::Vec2;
use heroic_engine::agent::route;
use heroic_engine::belief::HeightMap;

#[test]
fn a_route_into_a_building_ends_at_the_wall_nearest_the_target() {
    // A 24 x 8 m building centred on (20, 0); the UGV comes from its west end.
    let mut map = HeightMap::new(Vec2::ZERO, 40.0);
    for i in 0..=96 {
        for j in 0..=32 {
            map.mark_blocked(Vec2::new(8.0 + i as f32 * 0.25, -4.0 + j as f32 * 0.25));
        }
    }
    // Clear ground seen around it.
    let target = Vec2::new(11.0, 1.0);
    let path = route::plan(&map, Vec2::new(0.0, 0.0), target).unwrap();
    let end = *path.last().unwrap();
    assert!(end.distance(target) <= 4.5, "{end}");
    // The nearest free cell to (11, 1) is beside the north wall (y ~ 4.25), about 3.3 m
    // away, not on the 4.5 m rim west of the end wall.
    assert!(
        end.distance(target) < 3.6,
        "ended {} m away at {end}",
        end.distance(target)
    );
}
