//! The physics world: rapier/parry colliders for everything solid in a [`Scene`], the
//! queries robots and sensors ask of them, and the two robots' bodies ([`Ugv`], [`Uav`]).
//!
//! Rooms: this file holds [`World`] itself (built from a scene, the collider bookkeeping,
//! the terrain's height and gradient) and [`RayHit`]; `exact` the parry ray casts
//! ([`World::cast_ray`], [`World::line_of_sight`]); `fast` the closed-form casts of batch
//! (lite) sensing ([`World::cast_ray_fast`], [`World::ranges_fast_frame`],
//! [`World::line_of_sight_fast`]); `bodies` the robots' bodies and their character
//! controllers.
//!
//! The world owns only static geometry. Each robot's state lives in its own struct and is
//! passed with the world into its step, rapier style:
//! `ugv.drive(&world, velocity_xy_mps, dt_s)`.

mod bodies;
mod exact;
mod fast;

use std::f32::consts::FRAC_PI_2;
use std::sync::OnceLock;

use glam::{Quat, Vec2, Vec3};
use rapier3d::parry::shape::TriMesh;
use rapier3d::prelude::{ColliderBuilder, ColliderHandle, PhysicsWorld, Pose};

pub(crate) use bodies::{Body, UavBody};
pub use bodies::{
    DriveReport, FlyReport, Uav, UavParams, Ugv, UgvParams, CONTROLLER_QUERY_REACH_M,
    CONTROLLER_REACH_M,
};
pub use exact::TERRAIN_CELL_M;
pub use fast::FrameCast;
pub(crate) use fast::Sight;

use crate::error::Result;
use crate::scene::terrain::TerrainField;
use crate::scene::{Scene, Shape, Terrain};

/// The first thing a ray meets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Distance along the (unit) ray, metres.
    pub distance_m: f32,
    /// Hit point, world frame, metres.
    pub point_m: Vec3,
    /// Surface normal at the hit, world frame.
    pub normal: Vec3,
    /// The entity hit, or `None` for the terrain.
    pub entity_id: Option<u32>,
}

/// Static colliders of a scene and the queries robots and sensors need.
pub struct World {
    physics: PhysicsWorld,
    terrain: Terrain,
    terrain_field: TerrainField,
    /// The terrain as parry's triangle mesh on a [`TERRAIN_CELL_M`] grid, built on the first
    /// exact ray cast (the bodies and batch sensing never need it).
    terrain_mesh: OnceLock<Option<TriMesh>>,
    occluders: fast::occluders::Occluders,
    ground: fast::ground::GroundRaster,
    /// The terrain's steepest possible slope (sum of the waves' amplitude x wavenumber).
    max_slope: f32,
    collider_count: usize,
}

impl World {
    /// Builds colliders for the terrain and every solid part of every entity.
    pub fn from_scene(scene: &Scene) -> Result<Self> {
        let mut physics = PhysicsWorld::default();
        let terrain_field = scene.terrain.field();
        let mut collider_count = 1;
        for entity in &scene.entities {
            for part in entity.parts.iter().filter(|p| p.solid) {
                let builder = match part.shape {
                    Shape::Cuboid { half_extents_m: h } => ColliderBuilder::cuboid(h.x, h.y, h.z)
                        .position(pose(part.centre_m, part.rotation)),
                    Shape::Cylinder {
                        radius_m,
                        half_height_m,
                    } => ColliderBuilder::cylinder(half_height_m, radius_m)
                        .position(pose(part.centre_m, z_axis_from_y(part.rotation))),
                    Shape::Cone {
                        radius_m,
                        half_height_m,
                    } => ColliderBuilder::cone(half_height_m, radius_m)
                        .position(pose(part.centre_m, z_axis_from_y(part.rotation))),
                    Shape::Sphere { radius_m } => ColliderBuilder::ball(radius_m)
                        .position(pose(part.centre_m, Quat::IDENTITY)),
                };
                physics.insert_collider(builder.user_data(u128::from(entity.id)), None);
                collider_count += 1;
            }
        }
        physics.detect_collisions(&(), &());
        Ok(Self {
            physics,
            terrain: scene.terrain.clone(),
            ground: fast::ground::GroundRaster::new(&terrain_field, scene.terrain.half_extent_m),
            terrain_field,
            terrain_mesh: OnceLock::new(),
            occluders: fast::occluders::Occluders::from_scene(scene),
            max_slope: scene
                .terrain
                .waves
                .iter()
                .map(|w| w.amplitude_m.abs() * std::f32::consts::TAU / w.wavelength_m)
                .sum(),
            collider_count,
        })
    }

    /// How many colliders the world holds, the terrain counted as one (its mesh is built
    /// only for exact ray casts).
    pub fn collider_count(&self) -> usize {
        self.collider_count
    }

    /// The terrain height at a planar point, metres.
    pub fn ground_height_m(&self, p: Vec2) -> f32 {
        self.terrain_field.height_at(p)
    }

    /// Half the side of the terrain square, metres.
    pub fn half_extent_m(&self) -> f32 {
        self.terrain.half_extent_m
    }

    fn entity_of(&self, handle: ColliderHandle) -> Option<u32> {
        let data = self.physics.colliders.get(handle)?.user_data;
        u32::try_from(data).ok()
    }

    /// The terrain's gradient (dz/dx, dz/dy) at a planar point.
    pub fn ground_gradient(&self, p: Vec2) -> Vec2 {
        self.terrain_field.gradient_at(p)
    }
}

fn pose(translation: Vec3, rotation: Quat) -> Pose {
    Pose::from_parts(translation, rotation)
}

/// Parry's cylinders and cones stand on local +y; ours on local +z.
fn z_axis_from_y(rotation: Quat) -> Quat {
    rotation * Quat::from_rotation_x(FRAC_PI_2)
}

/// For tests: a generated scene and its world.
#[cfg(test)]
pub(crate) fn test_world(tier: crate::scene::Tier, seed: u64) -> (Scene, World) {
    let Ok(scene) = Scene::generate(tier, seed) else {
        panic!("{tier:?} scene {seed}");
    };
    let Ok(world) = World::from_scene(&scene) else {
        panic!("{tier:?} world {seed}");
    };
    (scene, world)
}
