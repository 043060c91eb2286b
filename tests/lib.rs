//! Shared helpers for the integration tests: small hand-built scenes, a waypoint driver,
//! what the fuzz targets share ([`fuzz_support`]) and the language-model tests
//! ([`model_support`]).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::{Quat, Vec2, Vec3};
use heroic_engine::scene::{
    Entity, EntityKind, GroundTruth, Material, Part, Scene, SearchDisk, Shape, Spawn, Terrain,
    Tier, FORMAT_VERSION,
};
use heroic_engine::world::{Ugv, World};

pub mod fuzz_support;
pub mod model_support;

/// A box part.
pub fn cuboid(centre: Vec3, half: Vec3, yaw: f32) -> Part {
    Part {
        shape: Shape::Cuboid {
            half_extents_m: half,
        },
        centre_m: centre,
        rotation: Quat::from_rotation_z(yaw),
        material: Material::Concrete,
        solid: true,
        hidden_ends: false,
    }
}

/// An entity made of `parts`.
pub fn entity(id: u32, label: &str, kind: EntityKind, position: Vec3, parts: Vec<Part>) -> Entity {
    Entity {
        id,
        label: label.to_string(),
        kind,
        position_m: position,
        yaw_rad: 0.0,
        size_m: Vec3::ONE,
        visible_fraction: None,
        parts,
    }
}

/// A 1.7 m person-sized box standing at (x, 0), entity `id`.
pub fn person_at(id: u32, x: f32) -> Entity {
    let part = cuboid(Vec3::new(x, 0.0, 0.85), Vec3::new(0.2, 0.25, 0.85), 0.0);
    entity(
        id,
        "person",
        EntityKind::Target,
        Vec3::new(x, 0.0, 0.0),
        vec![part],
    )
}

/// A 3 m tall, 8 m wide wall across the x axis at `x`, entity `id`.
pub fn wall_at(id: u32, x: f32) -> Entity {
    let part = cuboid(Vec3::new(x, 0.0, 1.5), Vec3::new(0.15, 4.0, 1.5), 0.0);
    entity(
        id,
        "wall",
        EntityKind::Structure,
        Vec3::new(x, 0.0, 0.0),
        vec![part],
    )
}

/// A flat scene holding `entities`; the first entity is the target.
pub fn flat_scene(entities: Vec<Entity>) -> Scene {
    let first = entities.first().map_or(1, |e| e.id);
    Scene {
        format_version: FORMAT_VERSION,
        tier: Tier::Standard,
        seed: 0,
        mission: "Find the person.".to_string(),
        search_disk: SearchDisk {
            centre_m: Vec2::ZERO,
            radius_m: 50.0,
        },
        spawn: Spawn {
            ugv_m: Vec2::ZERO,
            uav_m: Vec2::X,
            heading_rad: 0.0,
        },
        terrain: Terrain::flat(60.0),
        entities,
        truth: GroundTruth {
            target_ids: vec![first],
            primary_id: first,
            description: "test".to_string(),
            cue: None,
            entries: Vec::new(),
        },
    }
}

/// Drives the UGV through `waypoints` at 10 Hz for at most `max_s`; returns the planar
/// path and whether the last drive step reported a stall.
pub fn drive_route(
    world: &World,
    ugv: &mut Ugv,
    waypoints: &[Vec2],
    max_s: f32,
) -> (Vec<Vec2>, bool) {
    let dt = 0.1;
    let mut path = vec![ugv.position_xy()];
    let mut stalled = false;
    let mut next = 0;
    let mut t = 0.0;
    while t < max_s {
        let Some(wp) = waypoints.get(next) else { break };
        if ugv.position_xy().distance(*wp) < 0.4 {
            next += 1;
            continue;
        }
        let report = ugv.drive_toward(world, *wp, ugv.params.max_speed_mps, dt);
        stalled = report.stalled;
        path.push(ugv.position_xy());
        if stalled {
            break;
        }
        t += dt;
    }
    (path, stalled)
}
