//! The physics world: rapier/parry colliders for everything solid in a [`Scene`], ray
//! casts and visibility queries, and the two robots' bodies ([`Ugv`], [`Uav`]).
//!
//! The world owns only static geometry. Each robot's state lives in its own struct and is
//! passed with the world into its step, rapier style:
//! `ugv.drive(&world, velocity_xy_mps, dt_s)`.

mod ground;
mod occluders;
mod uav;
mod ugv;

use std::f32::consts::FRAC_PI_2;
use std::sync::OnceLock;

use glam::{Quat, Vec2, Vec3};
use rapier3d::control::KinematicCharacterController;
use rapier3d::parry::query::RayCast;
use rapier3d::parry::shape::{Shape as ColliderShape, TriMesh};
use rapier3d::prelude::{ColliderBuilder, ColliderHandle, PhysicsWorld, Pose, Ray, SharedShape};

pub use uav::{FlyReport, Uav, UavParams};
pub use ugv::{DriveReport, Ugv, UgvParams};

use crate::error::{EngineError, Result};
use crate::scene::terrain::TerrainField;
use crate::scene::{Scene, Shape, Terrain};

/// How far beyond a body's swept shape its character controller looks, with a margin,
/// metres. Rapier's controller first asks for contacts within its ground prediction (its
/// offset plus 0.05 m: 0.07 m for the UGV, 0.10 m for the UAV) and casts the shape along the
/// motion to within its offset; it probes for steps and snaps to the ground only after one
/// of those found something. With nothing that close, its answer is the commanded motion,
/// not grounded: exactly what [`World::move_body`] returns without asking it.
pub const CONTROLLER_REACH_M: f32 = 0.15;

/// Beyond a body's swept box, the farthest any query of one controller call reaches, with
/// a margin, metres: sideways a step probe (offset and step width, 0.17 m for the UGV), up a
/// step (offset and step height, 0.32 m) and down a snap to the ground (0.37 m), twice over
/// vertically in case one call climbs two steps.
pub const CONTROLLER_QUERY_REACH_M: Vec3 = Vec3::new(0.5, 0.5, 1.0);

/// Steps a terrain march takes at most (then the ray is taken to miss).
const MARCH_STEPS: u32 = 64;

/// Rays marched together over the terrain.
const MARCH_LANES: usize = 8;

/// One ray of an interleaved terrain march.
#[derive(Clone, Copy)]
struct Lane {
    dir: Vec3,
    max_m: f32,
    /// The drop toward the terrain per metre along the ray, at its steepest slope.
    closing: f32,
    t: f32,
    steps: u32,
}

/// The outcome of one step of a terrain march.
enum Step {
    /// Go on from this t.
    On(f32),
    /// Done: the hit, or none.
    Done(Option<f32>),
}

/// Rapier's character controller makes no motion of this length or less, metres.
const CONTROLLER_MIN_MOTION_M: f32 = 1.0e-5;

/// Terrain triangles are laid on this grid, metres.
pub const TERRAIN_CELL_M: f32 = 2.0;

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
    occluders: occluders::Occluders,
    ground: ground::GroundRaster,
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
            ground: ground::GroundRaster::new(&terrain_field, scene.terrain.half_extent_m),
            terrain_field,
            terrain_mesh: OnceLock::new(),
            occluders: occluders::Occluders::from_scene(scene),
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

    fn terrain_mesh(&self) -> Option<&TriMesh> {
        self.terrain_mesh
            .get_or_init(|| match terrain_mesh(&self.terrain) {
                Ok(mesh) => Some(mesh),
                Err(e) => {
                    log::error!("world: {e}; exact ray casts see no terrain");
                    None
                }
            })
            .as_ref()
    }

    /// Casts a ray from `origin_m` along `direction` (normalized here) up to `max_m`, by
    /// parry against the colliders and the terrain's triangle mesh.
    pub fn cast_ray(&self, origin_m: Vec3, direction: Vec3, max_m: f32) -> Option<RayHit> {
        let dir = direction.try_normalize()?;
        if !origin_m.is_finite() || !max_m.is_finite() {
            return None;
        }
        let ray = Ray::new(origin_m, dir);
        let ground = self
            .terrain_mesh()
            .and_then(|mesh| mesh.cast_ray_and_get_normal(&Pose::IDENTITY, &ray, max_m, true));
        let limit = ground.map_or(max_m, |g| g.time_of_impact);
        let object = self
            .physics
            .query_pipeline()
            .cast_ray_and_get_normal(&ray, limit, true);
        let (hit, entity_id) = match (object, ground) {
            (Some((handle, hit)), _) => (hit, self.entity_of(handle)),
            (None, Some(hit)) => (hit, None),
            (None, None) => return None,
        };
        Some(RayHit {
            distance_m: hit.time_of_impact,
            point_m: origin_m + dir * hit.time_of_impact,
            normal: hit.normal,
            entity_id,
        })
    }

    /// Whether `to_m` is visible from `from_m`: nothing solid in between, except the
    /// entity `target` itself (whose own surface may be hit first).
    pub fn line_of_sight(&self, from_m: Vec3, to_m: Vec3, target: Option<u32>) -> bool {
        sight(from_m, to_m, target, |o, d, max| self.cast_ray(o, d, max))
    }

    /// A cheaper ray cast for batch (lite) sensing: the same solid primitives the
    /// colliders are built from, intersected in closed form along a planar grid walk, and
    /// the terrain on a fine raster of its analytic surface instead of its 2 m triangle
    /// mesh. Agrees with [`World::cast_ray`] to within the mesh's
    /// interpolation error (centimetres).
    pub fn cast_ray_fast(&self, origin_m: Vec3, direction: Vec3, max_m: f32) -> Option<RayHit> {
        let dir = direction.try_normalize()?;
        match self.nearest_fast(origin_m, dir, max_m)? {
            (distance_m, Some(hit)) => Some(RayHit {
                distance_m,
                point_m: origin_m + dir * distance_m,
                normal: hit.normal,
                entity_id: Some(hit.entity_id),
            }),
            (t, None) => {
                let p = origin_m + dir * t;
                Some(RayHit {
                    distance_m: t,
                    point_m: p,
                    normal: self.ground.normal_at(p.truncate()),
                    entity_id: None,
                })
            }
        }
    }

    /// The distance to what [`World::cast_ray_fast`] would hit, and nothing else (a depth
    /// pixel needs no normal or entity).
    pub fn range_fast(&self, origin_m: Vec3, direction: Vec3, max_m: f32) -> Option<f32> {
        let dir = direction.try_normalize()?;
        self.nearest_fast(origin_m, dir, max_m).map(|(t, _)| t)
    }

    /// [`World::range_fast`] for every pixel ray of one camera at once: `rays[v * width +
    /// u]` is the ray through pixel (u, v) of `k` and how far to look. The objects are
    /// gathered once for the frame and each met only by the rays through the pixels it
    /// can cover; the answers are those of `range_fast` ray by ray.
    pub fn ranges_fast_frame(
        &self,
        pose: &crate::camera::CameraPose,
        k: &crate::camera::Intrinsics,
        rays: &[(Vec3, f32)],
    ) -> Vec<Option<f32>> {
        let mut memory = FrameCast::default();
        self.ranges_fast_frame_with(pose, k, rays, &mut memory);
        memory.ranges
    }

    /// [`World::ranges_fast_frame`] in `memory`, kept from frame to frame (a camera's
    /// frames need no allocation of their own): the ranges, in the same order.
    pub fn ranges_fast_frame_with<'m>(
        &self,
        pose: &crate::camera::CameraPose,
        k: &crate::camera::Intrinsics,
        rays: &[(Vec3, f32)],
        memory: &'m mut FrameCast,
    ) -> &'m [Option<f32>] {
        let eye = pose.position_m();
        let valid = |d: Vec3, max_m: f32| eye.is_finite() && max_m.is_finite() && d.is_finite();
        let FrameCast {
            marches,
            limited,
            objects,
            terrain,
            ranges,
            cast,
        } = memory;
        // Each ray's unit direction and limit, where it has both.
        marches.clear();
        marches.extend(rays.iter().map(|(d, max_m)| {
            d.try_normalize()
                .filter(|dir| valid(*dir, *max_m))
                .map(|dir| (dir, *max_m))
        }));
        limited.clear();
        limited.extend(marches.iter().map(|march| match march {
            Some((dir, max_m)) => (*dir, self.object_limit(eye, *dir, *max_m)),
            None => (Vec3::Z, f32::NEG_INFINITY),
        }));
        self.occluders
            .cast_frame(eye, pose.camera_from_world(), k, limited, cast, objects);
        // The terrain is marched only up to each ray's first object.
        for (march, object) in marches.iter_mut().zip(objects.iter()) {
            if let (Some((_, max_m)), Some(t)) = (march.as_mut(), object) {
                *max_m = *t;
            }
        }
        self.terrain_hits(eye, marches, terrain);
        ranges.clear();
        ranges.extend(
            terrain
                .iter()
                .zip(marches.iter().zip(objects.iter()))
                .map(|(terrain, (march, object))| march.and(terrain.or(*object))),
        );
        ranges
    }

    /// [`World::terrain_hit`] for many rays from one origin (`None`: no ray), the same
    /// steps ray by ray, interleaved over [`MARCH_LANES`] rays at a time so that one ray's
    /// lookups and divisions overlap another's.
    fn terrain_hits(
        &self,
        origin_m: Vec3,
        rays: &[Option<(Vec3, f32)>],
        out: &mut Vec<Option<f32>>,
    ) {
        out.clear();
        out.resize(rays.len(), None);
        for (chunk, hits) in rays.chunks(MARCH_LANES).zip(out.chunks_mut(MARCH_LANES)) {
            let mut lanes: [Option<Lane>; MARCH_LANES] = [None; MARCH_LANES];
            for (lane, ray) in lanes.iter_mut().zip(chunk) {
                *lane = ray.and_then(|(dir, max_m)| {
                    let (closing, t) = self.march_start(origin_m, dir)?;
                    Some(Lane {
                        dir,
                        max_m,
                        closing,
                        t,
                        steps: 0,
                    })
                });
            }
            while lanes.iter().any(Option::is_some) {
                for (slot, hit) in lanes.iter_mut().zip(hits.iter_mut()) {
                    let Some(lane) = slot else {
                        continue;
                    };
                    match self.march_step(origin_m, lane.dir, lane.max_m, lane.closing, lane.t) {
                        Step::On(next) if lane.steps + 1 < MARCH_STEPS => {
                            lane.t = next;
                            lane.steps += 1;
                        }
                        Step::On(_) => *slot = None,
                        Step::Done(found) => {
                            *hit = found;
                            *slot = None;
                        }
                    }
                }
            }
        }
    }

    /// Where a march along the unit ray `dir` starts: the closing speed on the terrain
    /// (the drop per metre given its steepest slope) and the first t; `None` when the ray
    /// can never meet it.
    fn march_start(&self, origin_m: Vec3, dir: Vec3) -> Option<(f32, f32)> {
        let closing = -dir.z + self.max_slope * dir.truncate().length();
        if closing <= 1e-6 {
            return None;
        }
        let t = if origin_m.z > self.ground.top_m {
            if dir.z >= 0.0 {
                return None;
            }
            (self.ground.top_m - origin_m.z) / dir.z
        } else {
            0.0
        };
        Some((closing, t))
    }

    /// One step of a terrain march at `t`.
    #[inline]
    fn march_step(&self, origin_m: Vec3, dir: Vec3, max_m: f32, closing: f32, t: f32) -> Step {
        if t > max_m {
            return Step::Done(None);
        }
        let p = origin_m + dir * t;
        let gap = p.z - self.ground.height_at(p.truncate());
        if gap < 0.005 {
            let half = self.terrain.half_extent_m;
            let inside = p.x.abs() <= half && p.y.abs() <= half;
            return Step::Done(inside.then_some(t));
        }
        Step::On(t + gap / closing)
    }

    /// How far along the unit ray `dir` objects are looked for: `max_m`, or less where the
    /// ray drops below the terrain's lowest point (nothing is met beyond it).
    fn object_limit(&self, origin_m: Vec3, dir: Vec3, max_m: f32) -> f32 {
        if dir.z < 0.0 && origin_m.z > self.ground.bottom_m {
            max_m.min((self.ground.bottom_m - origin_m.z) / dir.z)
        } else {
            max_m
        }
    }

    /// The nearest object or terrain hit along the unit ray `dir`: its distance, and the
    /// object (`None` for the terrain).
    fn nearest_fast(
        &self,
        origin_m: Vec3,
        dir: Vec3,
        max_m: f32,
    ) -> Option<(f32, Option<occluders::PrimitiveHit>)> {
        if !origin_m.is_finite() || !max_m.is_finite() || !dir.is_finite() {
            return None;
        }
        // The terrain is marched only up to the first object.
        let object = self
            .occluders
            .cast(origin_m, dir, self.object_limit(origin_m, dir, max_m));
        match self.terrain_hit(origin_m, dir, object.map_or(max_m, |h| h.distance_m)) {
            Some(t) => Some((t, None)),
            None => object.map(|hit| (hit.distance_m, Some(hit))),
        }
    }

    /// Line of sight for batch sensing: what [`World::cast_ray_fast`] says of the sight
    /// line, as [`World::line_of_sight`] reads a cast.
    pub fn line_of_sight_fast(&self, from_m: Vec3, to_m: Vec3, target: Option<u32>) -> bool {
        self.sight_fast(from_m, to_m, target) == Sight::Clear
    }

    /// What the sight line from `from_m` to `to_m` meets first by
    /// [`World::cast_ray_fast`] (`target` itself does not block it). The terrain is not
    /// marched where another object is met first: a terrain hit short of it would block
    /// the line just the same, so an object is named whenever one blocks it (and the
    /// terrain may lie before it).
    pub(crate) fn sight_fast(&self, from_m: Vec3, to_m: Vec3, target: Option<u32>) -> Sight {
        let Some((dir, max_m, limit_m)) = self.sight_ray(from_m, to_m) else {
            return Sight::Clear;
        };
        match self.occluders.cast(from_m, dir, limit_m) {
            Some(hit) if Some(hit.entity_id) != target => Sight::Object {
                primitive: hit.primitive,
            },
            // Nothing, or the target itself: seen unless the terrain comes first.
            object => match self.terrain_hit(from_m, dir, object.map_or(max_m, |h| h.distance_m)) {
                Some(_) => Sight::Terrain,
                None => Sight::Clear,
            },
        }
    }

    /// Whether the bounds of object primitive `primitive` lie clear (by a centimetre) of
    /// the bounds of `target`'s primitives and of the points `a_m` and `b_m`: the test
    /// [`World::sight_blocked_by`] asks for.
    pub(crate) fn clear_of(&self, primitive: u32, target: u32, a_m: Vec3, b_m: Vec3) -> bool {
        let Some((lo, hi)) = self.occluders.bounds(primitive) else {
            return false;
        };
        let (mut t_lo, mut t_hi) = (a_m.min(b_m), a_m.max(b_m));
        if let Some((e_lo, e_hi)) = self.occluders.entity_bounds(target) {
            (t_lo, t_hi) = (t_lo.min(e_lo), t_hi.max(e_hi));
        }
        let (t_lo, t_hi) = (t_lo - Vec3::splat(0.01), t_hi + Vec3::splat(0.01));
        (0..3).any(|k| hi[k] < t_lo[k] || lo[k] > t_hi[k])
    }

    /// Whether object primitive `primitive` blocks the sight line from `from_m` to
    /// `to_m`: it meets the line before its end, by the cast's own tests. When the
    /// primitive is [`World::clear_of`] the target and `to_m`, this is what
    /// [`World::sight_fast`] would find, without the cast: the cast meets the primitive
    /// there or something else before it, and a plane between the two bounds has the eye
    /// and that hit on one side, the target on the other, so the target is not met first.
    /// (A blocker found for one sight line is tried on the next, as shadow rays do.)
    pub(crate) fn sight_blocked_by(&self, primitive: u32, from_m: Vec3, to_m: Vec3) -> bool {
        self.sight_ray(from_m, to_m)
            .is_some_and(|(dir, _, limit_m)| self.occluders.meets(primitive, from_m, dir, limit_m))
    }

    /// The sight line from `from_m` to `to_m` as [`World::cast_ray_fast`] casts it for
    /// [`World::line_of_sight`]'s reading: its unit direction, how far it looks (a
    /// millimetre short of its end) and how far objects are looked for; `None` for a line
    /// too short or not finite, which nothing blocks.
    fn sight_ray(&self, from_m: Vec3, to_m: Vec3) -> Option<(Vec3, f32, f32)> {
        let d = to_m - from_m;
        let length = d.length();
        if length < 1e-4 {
            return None;
        }
        let max_m = length - 1e-3;
        let dir = (d / length).try_normalize()?;
        if !from_m.is_finite() || !max_m.is_finite() || !dir.is_finite() {
            return None;
        }
        Some((dir, max_m, self.object_limit(from_m, dir, max_m)))
    }

    /// Where a ray meets the terrain (its 1 m raster): conservative steps along the ray
    /// (never farther than the height gap allows given the terrain's steepest slope), as
    /// sphere tracing does for distance fields, from where the ray drops below the
    /// terrain's highest point.
    fn terrain_hit(&self, origin_m: Vec3, dir: Vec3, max_m: f32) -> Option<f32> {
        let (closing, mut t) = self.march_start(origin_m, dir)?;
        for _ in 0..MARCH_STEPS {
            match self.march_step(origin_m, dir, max_m, closing, t) {
                Step::On(next) => t = next,
                Step::Done(found) => return found,
            }
        }
        None
    }

    /// The rapier query pipeline over the objects' colliders, terrain left out: the
    /// bodies' character controllers collide with objects there and follow the terrain
    /// analytically (a smooth height field needs no contact search).
    pub(crate) fn object_queries(&self) -> rapier3d::prelude::QueryPipeline<'_> {
        self.physics.query_pipeline()
    }

    /// Whether any object's collider meets the box `[min_m, max_m]` (its shape, tested
    /// exactly, not just its bounds: a rotated slab of rubble has bounds far wider than
    /// itself): where none does, a character controller has nothing to collide with and a
    /// body's motion is its commanded motion.
    pub(crate) fn objects_near(&self, min_m: Vec3, max_m: Vec3) -> bool {
        let (pose, probe) = box_probe(min_m, max_m);
        let queries = self.object_queries();
        let near = queries.intersect_shape(pose, &probe).next().is_some();
        near
    }

    /// Moves a body under `controller` by `desired` among the objects: the motion it
    /// makes and whether it ends standing on an object. Where no collider comes within
    /// reach of the swept box (the body's half extents plus [`CONTROLLER_REACH_M`]) the
    /// controller is not asked: the motion is the commanded one. (Without the mover's
    /// memory of its last answer: [`Mover::move_by`] adds that.)
    pub(crate) fn move_body(
        &self,
        mover: &mut Mover,
        centre_m: Vec3,
        desired: Vec3,
        dt_s: f32,
    ) -> (Vec3, bool) {
        let half_extent_m = mover.half_extent_m;
        let reach = half_extent_m + Vec3::splat(CONTROLLER_REACH_M);
        let (lo, hi) = (
            centre_m.min(centre_m + desired),
            centre_m.max(centre_m + desired),
        );
        if !self.objects_near(lo - reach, hi + reach) {
            // As the controller answers in free space: motions it deems too short to
            // make are not made.
            let made = if desired.length() > CONTROLLER_MIN_MOTION_M {
                desired
            } else {
                Vec3::ZERO
            };
            return (made, false);
        }
        // Only the colliders whose shapes come within reach of any query this call can
        // make are offered to the controller: the others it would find nothing against,
        // after a shape cast each (a slab of rubble's bounds are far wider than it).
        let (lo, hi) = (
            lo - half_extent_m - CONTROLLER_QUERY_REACH_M,
            hi + half_extent_m + CONTROLLER_QUERY_REACH_M,
        );
        let (pose, probe) = box_probe(lo, hi);
        let everything = self.object_queries();
        mover.near.clear();
        mover
            .near
            .extend(everything.intersect_shape(pose, &probe).map(|(h, _)| h));
        let near = &mover.near;
        let keep = |h: ColliderHandle, _: &rapier3d::prelude::Collider| near.contains(&h);
        let nearby = self
            .physics
            .query_pipeline_with_filter(rapier3d::prelude::QueryFilter {
                predicate: Some(&keep),
                ..rapier3d::prelude::QueryFilter::default()
            });
        Self::ask_controller(
            &nearby,
            &mover.controller,
            &*mover.shape,
            centre_m,
            desired,
            dt_s,
        )
    }

    /// The character controller's own answer among `queries`' colliders, with no shortcut.
    fn ask_controller(
        queries: &rapier3d::prelude::QueryPipeline<'_>,
        controller: &KinematicCharacterController,
        shape: &dyn ColliderShape,
        centre_m: Vec3,
        desired: Vec3,
        dt_s: f32,
    ) -> (Vec3, bool) {
        let movement = controller.move_shape(
            dt_s,
            queries,
            shape,
            &Pose::from_translation(centre_m),
            desired,
            |_| {},
        );
        if movement.translation.is_finite() {
            (movement.translation, movement.grounded)
        } else {
            (Vec3::ZERO, movement.grounded)
        }
    }

    /// The terrain's gradient (dz/dx, dz/dy) at a planar point.
    pub fn ground_gradient(&self, p: Vec2) -> Vec2 {
        self.terrain_field.gradient_at(p)
    }
}

/// Memory for a camera's frames of ray casts ([`World::ranges_fast_frame_with`]), kept
/// from frame to frame so that a frame allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct FrameCast {
    /// Each ray's unit direction and how far its terrain march goes (`None`: no ray).
    marches: Vec<Option<(Vec3, f32)>>,
    /// Each ray's unit direction and how far objects are looked for.
    limited: Vec<(Vec3, f32)>,
    objects: Vec<Option<f32>>,
    terrain: Vec<Option<f32>>,
    ranges: Vec<Option<f32>>,
    cast: occluders::CastMemory,
}

/// The last two ground heights a body asked for, by point: a body asks of the point it
/// moved to on one step again on the next, and a hovering UAV of the same points all
/// along; the terrain is a pure function, so the memory answers exactly.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GroundMemo {
    slots: [(Vec2, f32); 2],
    /// The slot the next new point replaces (not the one last asked for).
    evict: usize,
}

impl Default for GroundMemo {
    fn default() -> Self {
        Self {
            // NaN points are never equal to any asked for.
            slots: [(Vec2::NAN, 0.0); 2],
            evict: 0,
        }
    }
}

impl GroundMemo {
    /// [`World::ground_height_m`] at `p`.
    pub(crate) fn height_m(&mut self, world: &World, p: Vec2) -> f32 {
        if let Some(k) = self.slots.iter().position(|(q, _)| *q == p) {
            self.evict = 1 - k;
            return self.slots[k].1;
        }
        let h = world.ground_height_m(p);
        self.slots[self.evict] = (p, h);
        self.evict = 1 - self.evict;
        h
    }
}

/// A body's character controller with its shape, and the last question it was asked:
/// the world is static, so the same question (position, motion, step) has the same
/// answer, and a body at rest or pressed still against a wall is not asked again.
#[derive(Clone, Debug)]
pub(crate) struct Mover {
    controller: KinematicCharacterController,
    shape: SharedShape,
    /// The shape's half extents about its centre.
    half_extent_m: Vec3,
    last: Option<(Vec3, Vec3, f32, (Vec3, bool))>,
    /// Memory for the colliders offered to the controller.
    near: Vec<ColliderHandle>,
}

impl Mover {
    /// A mover for `shape`, posed by its centre.
    pub(crate) fn new(controller: KinematicCharacterController, shape: SharedShape) -> Self {
        Self {
            controller,
            half_extent_m: shape.compute_local_aabb().half_extents(),
            shape,
            last: None,
            near: Vec::new(),
        }
    }

    /// [`World::move_body`] for this body, answered from memory when asked again.
    pub(crate) fn move_by(
        &mut self,
        world: &World,
        centre_m: Vec3,
        desired: Vec3,
        dt_s: f32,
    ) -> (Vec3, bool) {
        if let Some((c, d, t, answer)) = self.last {
            if c == centre_m && d == desired && t == dt_s {
                return answer;
            }
        }
        let answer = world.move_body(self, centre_m, desired, dt_s);
        self.last = Some((centre_m, desired, dt_s, answer));
        answer
    }
}

/// The box `[min_m, max_m]` as a shape to test colliders against: its pose and cuboid.
fn box_probe(min_m: Vec3, max_m: Vec3) -> (Pose, rapier3d::parry::shape::Cuboid) {
    (
        Pose::from_translation(0.5 * (min_m + max_m)),
        rapier3d::parry::shape::Cuboid::new(0.5 * (max_m - min_m)),
    )
}

/// What a sight line meets first ([`World::sight_fast`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sight {
    /// Nothing before its end but the target.
    Clear,
    /// The terrain, and no object.
    Terrain,
    /// An object's primitive (the terrain may come before it).
    Object {
        /// The primitive, for [`World::sight_blocked_by`].
        primitive: u32,
    },
}

/// Line of sight by a given ray cast: nothing hit before `to_m`, or only `target` itself.
fn sight(
    from_m: Vec3,
    to_m: Vec3,
    target: Option<u32>,
    cast: impl Fn(Vec3, Vec3, f32) -> Option<RayHit>,
) -> bool {
    let d = to_m - from_m;
    let length = d.length();
    if length < 1e-4 {
        return true;
    }
    match cast(from_m, d / length, length - 1e-3) {
        None => true,
        Some(hit) => target.is_some() && hit.entity_id == target,
    }
}

fn pose(translation: Vec3, rotation: Quat) -> Pose {
    Pose::from_parts(translation, rotation)
}

/// Parry's cylinders and cones stand on local +y; ours on local +z.
fn z_axis_from_y(rotation: Quat) -> Quat {
    rotation * Quat::from_rotation_x(FRAC_PI_2)
}

/// The terrain as a triangle mesh on a [`TERRAIN_CELL_M`] grid (the renderer's terrain
/// chunks use the same grid).
fn terrain_mesh(terrain: &Terrain) -> Result<TriMesh> {
    let half = terrain.half_extent_m;
    let n = ((2.0 * half / TERRAIN_CELL_M).ceil() as u32).max(1);
    let step = 2.0 * half / n as f32;
    let mut vertices = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    for j in 0..=n {
        for i in 0..=n {
            let p = Vec2::new(-half + i as f32 * step, -half + j as f32 * step);
            vertices.push(p.extend(terrain.height_at(p)));
        }
    }
    let mut indices = Vec::with_capacity((2 * n * n) as usize);
    let at = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            indices.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            indices.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    TriMesh::new(vertices, indices).map_err(|e| EngineError::World(format!("terrain mesh: {e:?}")))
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

/// For the bodies' tests: how to probe a body's controller.
#[cfg(test)]
pub(crate) struct SkipProbe {
    /// The body's half extents about its centre, metres.
    pub half_extent_m: Vec3,
    /// Range of heights of the body's bottom above the terrain, metres.
    pub lift_m: (f32, f32),
    /// Longest step tried, metres.
    pub max_step_m: f32,
    /// Moves tried.
    pub samples: usize,
}

/// For the bodies' tests: moves bodies from random points beside the scene's solid parts
/// by random steps, and checks that wherever [`World::move_body`] skips the controller the
/// controller itself would have answered the same, bit for bit. Returns how many moves
/// were skipped and how many were asked.
#[cfg(test)]
pub(crate) fn check_controller_skip(
    world: &World,
    scene: &Scene,
    mover: &Mover,
    probe: &SkipProbe,
) -> (usize, usize) {
    let mut rng = crate::rng::Rng::new(11, "controller skip");
    let mut mover = mover.clone();
    let parts: Vec<Vec3> = scene
        .entities
        .iter()
        .flat_map(|e| e.parts.iter().filter(|p| p.solid).map(|p| p.centre_m))
        .collect();
    let half = probe.half_extent_m;
    let (mut skipped, mut asked) = (0, 0);
    for _ in 0..probe.samples {
        let Some(&part) = parts.get(rng.range_usize(0, parts.len().saturating_sub(1))) else {
            break;
        };
        let offset = Vec2::from_angle(rng.range(0.0, std::f32::consts::TAU)) * rng.range(0.3, 3.0);
        let xy = part.truncate() + offset;
        let lift = rng.range(probe.lift_m.0, probe.lift_m.1);
        let centre = xy.extend(world.ground_height_m(xy) + lift + half.z);
        // One move in ten is tiny, about the controller's shortest.
        let scale = if rng.chance(0.1) {
            2.0 * CONTROLLER_MIN_MOTION_M
        } else {
            probe.max_step_m
        };
        let step = Vec2::from_angle(rng.range(0.0, std::f32::consts::TAU)) * rng.range(0.0, scale);
        let desired = step.extend(rng.range(-0.3, 0.3) * scale);
        let shortcut = world.move_body(&mut mover, centre, desired, 0.1);
        let answer = World::ask_controller(
            &world.object_queries(),
            &mover.controller,
            &*mover.shape,
            centre,
            desired,
            0.1,
        );
        let reach = half + Vec3::splat(CONTROLLER_REACH_M);
        let (lo, hi) = (centre.min(centre + desired), centre.max(centre + desired));
        if world.objects_near(lo - reach, hi + reach) {
            asked += 1;
            // Asked, among the nearby colliders only: the answer among all of them.
            assert_eq!(shortcut, answer, "near {centre} moving {desired}");
        } else {
            skipped += 1;
            assert_eq!(shortcut, answer, "at {centre} moving {desired}");
        }
    }
    (skipped, asked)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body's remembered ground heights are the world's, whatever the order of asking:
    /// repeats, alternations, new points, the origin and its negative zero.
    #[test]
    fn remembered_ground_heights_are_the_worlds() {
        let (_, world) = test_world(crate::scene::Tier::Hiker, 3);
        let mut rng = crate::rng::Rng::new(4, "ground memo");
        let mut memo = GroundMemo::default();
        let mut points = vec![Vec2::ZERO, Vec2::new(-0.0, 0.0), Vec2::new(3.0, -7.5)];
        for _ in 0..40 {
            points.push(Vec2::new(rng.range(-60.0, 60.0), rng.range(-60.0, 60.0)));
        }
        let mut remembered = 0;
        for _ in 0..2000 {
            let p = points[rng
                .range_usize(0, points.len() - 1)
                .min(rng.range_usize(0, 3))];
            remembered += usize::from(memo.slots.iter().any(|(q, _)| *q == p));
            let h = memo.height_m(&world, p);
            assert_eq!(h.to_bits(), world.ground_height_m(p).to_bits(), "{p}");
        }
        assert!(remembered > 500, "{remembered} answered from memory");
    }
}
