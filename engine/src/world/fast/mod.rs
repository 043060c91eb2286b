//! The lite-mode casts of batch sensing: the scene's solid primitives intersected in closed
//! form (`occluders`) and the terrain marched over a fine raster of its analytic surface
//! (`ground`, `march`), for one ray ([`World::cast_ray_fast`], [`World::range_fast`]), a
//! camera's frame of rays (`frame`) or a sight line (`sight`). They agree with the exact
//! casts of `world::exact` to within the terrain mesh's interpolation error (centimetres).

mod frame;
pub(crate) mod ground;
mod march;
pub(crate) mod occluders;
mod sight;

use glam::Vec3;

pub use frame::FrameCast;
pub(crate) use sight::Sight;

use super::{RayHit, World};

impl World {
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
}
