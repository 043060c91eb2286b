//! A camera's frame of fast ray casts at once ([`World::ranges_fast_frame`]): the objects
//! gathered once for the frame and met only by the rays through the pixels they can cover,
//! the terrain marched for every ray up to its first object, in memory kept from frame to
//! frame ([`FrameCast`]).

use glam::Vec3;

use super::occluders;
use crate::world::World;

impl World {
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
