//! Regression (found by `fuzz_scene`): a scene file with a part of finite but enormous size
//! (a cone's `half_height_m` of 3.4e38) passed validation, and the physics panicked in the
//! first second of the mission (parry's EPA, "index out of bounds", under the UGV's
//! character controller). Validation now bounds part sizes (half extents up to 2000 m, the
//! largest terrain's half side) and every coordinate and entity size (4000 m), naming the
//! part.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use glam::{Quat, Vec3};
use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::scene::{EntityKind, Material, Part, Scene, Shape};
use heroic_tests::{entity, flat_scene, person_at};

fn cone(half_height_m: f32, centre_m: Vec3) -> Part {
    Part {
        shape: Shape::Cone {
            radius_m: 1.0,
            half_height_m,
        },
        centre_m,
        rotation: Quat::IDENTITY,
        material: Material::Roof,
        solid: true,
        hidden_ends: false,
    }
}

fn scene_with(part: Part) -> Scene {
    let pole = entity(
        2,
        "pole",
        EntityKind::Prop,
        Vec3::new(4.0, 4.0, 0.0),
        vec![part],
    );
    flat_scene(vec![person_at(1, 10.0), pole])
}

fn load(scene: &Scene) -> heroic_engine::Result<Scene> {
    Scene::from_json(&scene.to_json().unwrap(), Path::new("edited.json"))
}

#[test]
fn an_enormous_part_is_refused_by_name() {
    for part in [
        cone(3.4e38, Vec3::new(4.0, 4.0, 1.0)),
        cone(2001.0, Vec3::new(4.0, 4.0, 1.0)),
        cone(1.0, Vec3::new(4.0, 1e30, 1.0)),
    ] {
        let err = load(&scene_with(part)).unwrap_err().to_string();
        assert!(err.contains("entities[1] ('pole').parts[0]"), "{err}");
    }
}

#[test]
fn a_large_part_within_the_bounds_loads_and_the_mission_steps() {
    let scene = load(&scene_with(cone(1500.0, Vec3::new(4.0, 4.0, 1.0)))).unwrap();
    let mut mission = Mission::new(scene, MissionConfig::default(), Mode::Lite, None).unwrap();
    let mut events = Vec::new();
    for _ in 0..30 {
        mission.step(&mut events).unwrap();
    }
}
