//! Regression (found by `fuzz_scene`): a scene file whose search disk lay far off the
//! terrain (centre (0, 3.4e38), finite, so it passed validation) loaded, and its lite
//! mission hung in its first second: the UGV's route check walked the segment toward the
//! disk sample by sample. Validation now refuses a search disk or a spawn that is not on
//! the terrain square, naming the field.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use glam::Vec2;
use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::scene::Scene;
use heroic_tests::{flat_scene, person_at};

fn load_error(scene: &Scene) -> String {
    let json = scene.to_json().unwrap();
    match Scene::from_json(&json, Path::new("edited.json")) {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_search_disk_or_spawn_off_the_terrain_is_refused_by_name() {
    // The terrain is 60 m either side of the origin; the disk 50 m about it.
    let base = flat_scene(vec![person_at(1, 10.0)]);
    for centre in [
        Vec2::new(0.0, 3.4e38),
        Vec2::new(11.0, 0.0),
        Vec2::new(-500.0, 2.0),
    ] {
        let mut s = base.clone();
        s.search_disk.centre_m = centre;
        let err = load_error(&s);
        assert!(
            err.contains("search_disk") && err.contains("terrain"),
            "{centre}: {err}"
        );
    }
    let mut s = base.clone();
    s.spawn.ugv_m = Vec2::new(1e30, 0.0);
    assert!(load_error(&s).contains("spawn.ugv_m"));
    let mut s = base.clone();
    s.spawn.uav_m = Vec2::new(0.0, -61.0);
    assert!(load_error(&s).contains("spawn.uav_m"));
}

#[test]
fn a_disk_on_the_terrain_still_loads_and_runs() {
    let mut s = flat_scene(vec![person_at(1, 10.0)]);
    s.search_disk.centre_m = Vec2::new(10.0, -10.0);
    assert_eq!(load_error(&s), "");
    let mut mission = Mission::new(s, MissionConfig::default(), Mode::Lite, None).unwrap();
    let mut events = Vec::new();
    for _ in 0..30 {
        mission.step(&mut events).unwrap();
    }
}
