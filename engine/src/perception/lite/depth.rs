//! Lite mode's depth sensor: a coarse depth image by ray casts against the world's solid
//! primitives and terrain, cast only as far as the belief reads, and remembered per robot
//! while its camera stands still.

use std::sync::Arc;

use glam::{Mat3A, Vec2, Vec3, Vec3A};

use heroic_robot::camera::{pixel_ray_camera, CameraPose, Intrinsics};
use heroic_robot::perception::{DepthImage, Detection};

use crate::world::{FrameCast, World};

/// Lite mode's depth resolution: one ray per 53x53 camera pixels. The belief reads every
/// pixel of so coarse an image (its strides are in camera pixels), so each ray cast is
/// used; this is lite's simplification, the full stack senses all 640x480.
pub const LITE_DEPTH_PX: (u32, u32) = (12, 9);

/// Returns this far beyond a belief's read range are still cast, metres (a margin over
/// the rounding of the belief's own range test).
const READ_RANGE_MARGIN_M: f32 = 1.0;

/// One robot's lite depth: what it saw at the pose it was last computed at, and the
/// memory its frames reuse.
#[derive(Default)]
pub(crate) struct LiteDepth {
    memo: Option<DepthMemo>,
    buffers: CastBuffers,
    depth: Vec<f32>,
    /// The intrinsics and each pixel's ray through them in the camera frame.
    camera_rays: Option<(Intrinsics, Vec<Vec3>)>,
}

/// The buffers a frame's casts refill (a camera's frames allocate nothing of their own).
#[derive(Default)]
struct CastBuffers {
    /// Each pixel's ray through the camera (unnormalized) and its length.
    pixels: Vec<(Vec3, f32)>,
    /// Each pixel's unit ray and limit.
    rays: Vec<(Vec3, f32)>,
    cast: FrameCast,
}

/// One robot's lite depth at the pose it was last computed at: every pixel's return within
/// the read range, and the full-range returns of pixels that have sat behind a box. The
/// world is static, so a camera that has not moved sees exactly this again (a hovering
/// UAV, a robot holding at a site).
pub(crate) struct DepthMemo {
    pose: CameraPose,
    read_range_m: f32,
    near: Vec<f32>,
    far: Vec<Option<f32>>,
}

/// Each pixel's ray of one frame: the rays through the camera turned into the world.
struct FrameRays<'a> {
    world: &'a World,
    eye_m: Vec3,
    world_from_camera: Mat3A,
    in_camera: &'a [Vec3],
}

impl FrameRays<'_> {
    /// Pixel `p`'s ray in the world (unnormalized: z-depth 1 in the camera) and its length.
    fn ray(&self, p: usize) -> (Vec3, f32) {
        let d_cam = self.in_camera.get(p).copied().unwrap_or(Vec3::Z);
        let d = Vec3::from(self.world_from_camera * Vec3A::from(d_cam));
        (d, d.length())
    }

    /// Pixel `p`'s z-depth to `limit_m`: the range along the unnormalized ray whose z
    /// component is 1 (0: no return).
    fn z_depth_m(&self, p: usize, limit_m: f32) -> f32 {
        let (d, len) = self.ray(p);
        self.world
            .range_fast(self.eye_m, d / len, (80.0 * len).min(limit_m))
            .map_or(0.0, |range_m| range_m / len)
    }
}

/// Lite mode's depth: a coarse image by ray casts against the world's solid primitives
/// and terrain (walls, rubble and stems occlude as they do), so negative evidence and the
/// height map see what the camera could. The lite detector's boxes are in the full image's
/// pixels.
///
/// Only what the belief reads is cast: returns within `read_range_m` everywhere, and to the
/// sensor's full range behind the detections' boxes (their back-projection); elsewhere a
/// farther return is left out, as no return. The belief's behaviour is the same as with
/// every return (`Belief::integrate` reads nothing else), and rays toward the sky or from
/// a UAV far above stop early.
pub(crate) fn lite_depth(
    world: &World,
    pose: &CameraPose,
    full: &Intrinsics,
    read_range_m: f32,
    detections: &[Detection],
    memory: &mut LiteDepth,
) -> DepthImage {
    let k = full.at_resolution(LITE_DEPTH_PX.0, LITE_DEPTH_PX.1);
    let LiteDepth {
        memo,
        buffers,
        depth,
        camera_rays,
    } = memory;
    let frame = FrameRays {
        world,
        eye_m: pose.position_m(),
        world_from_camera: pose.world_from_camera.matrix3,
        in_camera: camera_rays_of(camera_rays, &k),
    };
    let read_m = if read_range_m.is_finite() && read_range_m > 0.0 {
        read_range_m + READ_RANGE_MARGIN_M
    } else {
        f32::INFINITY
    };
    let memo = match memo {
        Some(m) if m.pose == *pose && m.read_range_m == read_m => m,
        stale => {
            let refilled = DepthMemo::cast(stale.take(), &frame, pose, &k, read_m, buffers);
            stale.insert(refilled)
        }
    };
    depth.clone_from(&memo.near);
    memo.fill_behind_boxes(&frame, &k, full, detections, depth);
    DepthImage {
        intrinsics: k,
        pose: *pose,
        depth_m: Arc::from(&depth[..]),
        sigma_k_per_m: 0.0,
    }
}

/// Each pixel's ray through `k` in the camera frame, worked out once for these intrinsics.
fn camera_rays_of<'a>(
    known: &'a mut Option<(Intrinsics, Vec<Vec3>)>,
    k: &Intrinsics,
) -> &'a [Vec3] {
    let (w, h) = (k.width_px as usize, k.height_px as usize);
    if known.as_ref().is_some_and(|(known_k, _)| known_k != k) {
        *known = None;
    }
    let (_, camera_rays) = known.get_or_insert_with(|| {
        let rays = (0..w * h).map(|p| {
            let (u, v) = ((p % w) as f32, (p / w) as f32);
            pixel_ray_camera(k, Vec2::new(u + 0.5, v + 0.5))
        });
        (*k, rays.collect())
    });
    camera_rays
}

impl DepthMemo {
    /// Casts every pixel of `k` from `pose` to the read range `read_m`, reusing the
    /// allocations of the `stale` memo and of the frame buffers.
    fn cast(
        stale: Option<DepthMemo>,
        frame: &FrameRays<'_>,
        pose: &CameraPose,
        k: &Intrinsics,
        read_m: f32,
        buffers: &mut CastBuffers,
    ) -> Self {
        let (w, h) = (k.width_px as usize, k.height_px as usize);
        let CastBuffers { pixels, rays, cast } = buffers;
        pixels.clear();
        pixels.extend((0..w * h).map(|p| frame.ray(p)));
        rays.clear();
        rays.extend(
            pixels
                .iter()
                .map(|(d, len)| (*d / *len, (80.0 * len).min(read_m))),
        );
        let ranges = frame.world.ranges_fast_frame_with(pose, k, rays, cast);
        // The last memo's allocations, refilled.
        let (mut near, mut far) = stale.map(|m| (m.near, m.far)).unwrap_or_default();
        near.clear();
        near.extend(
            ranges
                .iter()
                .zip(pixels.iter())
                .map(|(range_m, (_, len))| range_m.map_or(0.0, |r| r / len)),
        );
        far.clear();
        far.resize(w * h, None);
        Self {
            pose: *pose,
            read_range_m: read_m,
            near,
            far,
        }
    }

    /// Gives each pixel behind a detection's box (in `full`'s pixels) with no return within
    /// the read range its full-range return, cast once per memo.
    fn fill_behind_boxes(
        &mut self,
        frame: &FrameRays<'_>,
        k: &Intrinsics,
        full: &Intrinsics,
        detections: &[Detection],
        depth: &mut [f32],
    ) {
        let (w, h) = (k.width_px as usize, k.height_px as usize);
        let (sx, sy) = (
            w as f32 / full.width_px as f32,
            h as f32 / full.height_px as f32,
        );
        let pixel = |x: f32, n: usize| ((x.max(0.0)) as usize).min(n - 1);
        for det in detections.iter().filter(|d| d.bbox.is_valid()) {
            let b = det.bbox;
            for v in pixel(b.v0 * sy, h)..=pixel(b.v1 * sy, h) {
                for u in pixel(b.u0 * sx, w)..=pixel(b.u1 * sx, w) {
                    let p = v * w + u;
                    // A return within the read range is the nearest at any range.
                    if self.near[p] == 0.0 {
                        depth[p] =
                            *self.far[p].get_or_insert_with(|| frame.z_depth_m(p, f32::INFINITY));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;
    use heroic_robot::perception::PixelBox;

    /// A person's box over pixels `u0..u1` x `v0..v1` of the full image.
    fn person_box(u0: f32, v0: f32, u1: f32, v1: f32, confidence: f32) -> Detection {
        Detection {
            label: "person".into(),
            bbox: PixelBox { u0, v0, u1, v1 },
            confidence,
        }
    }

    /// Lite depth cast to a read range keeps every return within it exactly, leaves out
    /// only farther ones, and keeps every return behind a box.
    #[test]
    fn lite_depth_leaves_out_only_returns_beyond_the_read_range() {
        let (_, world) = crate::world::test_world(Tier::Standard, 1);
        let k = Intrinsics::PAPER;
        let ground = world.ground_height_m(Vec2::ZERO);
        let box_px = person_box(0.0, 0.0, 200.0, 150.0, 0.9);
        let (mut limited_out, mut kept_behind_box) = (0, 0);
        for (eye, yaw, decline) in [
            (Vec3::new(0.0, 0.0, ground + 0.7), 0.3, 0.0),
            (Vec3::new(5.0, -8.0, ground + 0.7), 2.0, 0.2),
            (Vec3::new(0.0, 0.0, ground + 25.0), 0.0, 1.2),
        ] {
            let pose = CameraPose::from_yaw_decline(eye, yaw, decline);
            let fresh = |range_m: f32, boxes: &[Detection]| {
                lite_depth(&world, &pose, &k, range_m, boxes, &mut LiteDepth::default())
            };
            let full = fresh(f32::INFINITY, &[]);
            let near = fresh(15.0, &[]);
            let boxed = fresh(15.0, std::slice::from_ref(&box_px));
            let w = full.width() as usize;
            for (p, ((f, n), b)) in full
                .depth_m
                .iter()
                .zip(near.depth_m.iter())
                .zip(boxed.depth_m.iter())
                .enumerate()
            {
                let (u, v) = ((p % w) as u32, (p / w) as u32);
                let range = full
                    .point_at(u, v)
                    .map_or(f32::INFINITY, |q| q.distance(eye));
                if range <= 15.0 + READ_RANGE_MARGIN_M {
                    assert_eq!(f, n, "pixel {p} at {range} m");
                } else {
                    assert_eq!(*n, 0.0, "pixel {p} at {range} m");
                    limited_out += usize::from(*f > 0.0);
                }
                // The box covers the image's top-left quarter (3x3 of the 12x9 pixels).
                if u < 4 && v < 3 {
                    assert_eq!(f, b, "pixel {p} behind the box");
                    kept_behind_box += usize::from(*f > 0.0 && *n == 0.0);
                } else {
                    assert_eq!(n, b, "pixel {p} outside the box");
                }
            }
        }
        assert!(limited_out > 10, "far returns left out: {limited_out}");
        assert!(
            kept_behind_box > 0,
            "far returns kept behind the box: {kept_behind_box}"
        );
    }

    /// A camera that has not moved gets its image again, box pixels included.
    #[test]
    fn a_still_camera_reuses_its_depth() {
        let (_, world) = crate::world::test_world(Tier::Disaster, 2);
        let k = Intrinsics::PAPER;
        let eye = Vec3::new(3.0, 4.0, world.ground_height_m(Vec2::new(3.0, 4.0)) + 0.7);
        let pose = CameraPose::from_yaw_decline(eye, 1.0, 0.1);
        let det = [person_box(300.0, 100.0, 420.0, 300.0, 0.8)];
        let mut memo = LiteDepth::default();
        let fresh = |pose: &CameraPose, boxes: &[Detection]| {
            lite_depth(&world, pose, &k, 13.8, boxes, &mut LiteDepth::default())
        };
        let first = lite_depth(&world, &pose, &k, 13.8, &[], &mut memo);
        let again = lite_depth(&world, &pose, &k, 13.8, &det, &mut memo);
        assert_eq!(again.depth_m, fresh(&pose, &det).depth_m);
        let moved = CameraPose::from_yaw_decline(eye + Vec3::X, 1.0, 0.1);
        let elsewhere = lite_depth(&world, &moved, &k, 13.8, &[], &mut memo);
        assert_eq!(elsewhere.depth_m, fresh(&moved, &[]).depth_m);
        assert_ne!(first.depth_m, elsewhere.depth_m);
    }
}
