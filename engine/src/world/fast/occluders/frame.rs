//! A camera's frame of rays met object by object ([`Occluders::cast_frame`]): the
//! primitives within reach of the eye and inside its frustum gathered once, each met only
//! by the rays through the pixels its bounds project onto.

use glam::{Mat3, Vec2, Vec3};

use super::primitive::{slab, Primitive};
use super::Occluders;

/// How far outside the box of a primitive's projected corners a pixel centre may lie and
/// still be tested, pixels: a ray through a pixel centre meets the bounds only where the
/// centre lies within that box (the projection of a convex set lies within its corners'
/// hull), so the margin is for rounding alone (the frame-cast test fails below 0).
const PIXEL_MARGIN_PX: f32 = 0.05;

impl Occluders {
    /// The nearest primitive along each of a camera's pixel rays, each to its own limit:
    /// what [`Occluders::cast`] gives ray by ray, found object by object. The primitives
    /// within reach of the eye and inside its frustum are gathered once for the frame;
    /// each is tested only against the rays through the pixels its bounds project onto
    /// (to within rounding). `rays[v * width + u]` is the unit ray through pixel (u, v)
    /// and its limit; `camera_from_world` and `k` are the camera's, with `width x height`
    /// pixels. The answers go to `best`; `memory` is reused from frame to frame.
    pub(crate) fn cast_frame(
        &self,
        eye_m: Vec3,
        camera_from_world: glam::Affine3A,
        k: &crate::camera::Intrinsics,
        rays: &[(Vec3, f32)],
        memory: &mut CastMemory,
        best: &mut Vec<Option<f32>>,
    ) {
        let (w, h) = (k.width_px as usize, k.height_px as usize);
        best.clear();
        if self.primitives.is_empty() {
            best.resize(rays.len(), None);
            return;
        }
        let reach_m = rays.iter().map(|(_, limit)| *limit).fold(0.0f32, f32::max);
        // Rays that are not one per pixel, or that look without limit: ray by ray.
        if !reach_m.is_finite() || rays.len() != w * h {
            best.extend(
                rays.iter()
                    .map(|(d, limit)| self.cast(eye_m, *d, *limit).map(|hit| hit.distance_m)),
            );
            return;
        }
        best.resize(rays.len(), None);
        let CastMemory { inv, seen, stamp } = memory;
        inv.clear();
        inv.extend(rays.iter().map(|(d, _)| d.recip()));
        let stamp = next_stamp(stamp, seen, self.primitives.len());
        let frame = FrameRays {
            eye_m,
            camera_from_world,
            k,
            rays,
            inv,
            reach_m,
            frustum: Frustum::new(camera_from_world, k),
        };
        // The cells within reach of the eye, each primitive once.
        let cell_of = |x: f32, o: f32, n: usize| {
            (((x - o) / self.cell_m).floor().max(0.0) as usize).min(n - 1)
        };
        let (lo, hi) = reach_bounds(eye_m, rays);
        for j in
            cell_of(lo.y, self.origin_m.y, self.rows)..=cell_of(hi.y, self.origin_m.y, self.rows)
        {
            for i in cell_of(lo.x, self.origin_m.x, self.cols)
                ..=cell_of(hi.x, self.origin_m.x, self.cols)
            {
                let Some(cell) = self.cells.get(j * self.cols + i) else {
                    continue;
                };
                let run = cell.start as usize..(cell.start + cell.len) as usize;
                for &item in self.items.get(run).unwrap_or(&[]) {
                    let kk = item as usize;
                    let (Some(p), Some(s)) = (self.primitives.get(kk), seen.get_mut(kk)) else {
                        continue;
                    };
                    if std::mem::replace(s, stamp) == stamp {
                        continue;
                    }
                    frame.meet(p, best);
                }
            }
        }
    }
}

/// Primitives met this frame carry this frame's stamp: the next stamp, with `seen` (one
/// stamp per primitive of `count`) cleared when the stamps wrap or the count changed.
fn next_stamp(stamp: &mut u32, seen: &mut Vec<u32>, count: usize) -> u32 {
    *stamp = stamp.wrapping_add(1);
    if *stamp == 0 || seen.len() != count {
        seen.clear();
        seen.resize(count, 0);
        *stamp = 1;
    }
    *stamp
}

/// Every ray runs from the eye to its own limit: what any can meet lies within the planar
/// bounds of those segments (tighter than the frustum's to the longest limit, where rays
/// drop below the terrain's lowest point early). Those bounds, a centimetre over for
/// rounding.
fn reach_bounds(eye_m: Vec3, rays: &[(Vec3, f32)]) -> (Vec2, Vec2) {
    let (lo, hi) = rays
        .iter()
        .filter(|(_, limit)| *limit > 0.0)
        .map(|(d, limit)| (eye_m + *d * *limit).truncate())
        .fold((eye_m.truncate(), eye_m.truncate()), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        });
    (lo - Vec2::splat(0.01), hi + Vec2::splat(0.01))
}

/// One frame's pixel rays from one eye ([`Occluders::cast_frame`]): `rays[v * width + u]`
/// is the unit ray through pixel (u, v) and its limit, `inv` their reciprocals.
struct FrameRays<'a> {
    eye_m: Vec3,
    camera_from_world: glam::Affine3A,
    k: &'a crate::camera::Intrinsics,
    rays: &'a [(Vec3, f32)],
    inv: &'a [Vec3],
    /// The longest limit, metres.
    reach_m: f32,
    frustum: Frustum,
}

impl FrameRays<'_> {
    /// Meets primitive `p` with the rays through the pixels its bounds can cover, keeping
    /// each ray's nearest hit so far in `best`; a primitive out of every ray's reach or
    /// wholly outside the image's frustum is met by none.
    fn meet(&self, p: &Primitive, best: &mut [Option<f32>]) {
        let (w, h) = (self.k.width_px as usize, self.k.height_px as usize);
        let eye_m = self.eye_m;
        // Out of reach of every ray: nothing of it is within the limit.
        if eye_m.clamp(p.min_m, p.max_m).distance(eye_m) > self.reach_m {
            return;
        }
        // Wholly outside the image's frustum: no pixel ray meets it.
        if self.frustum.excludes(p.min_m, p.max_m) {
            return;
        }
        let Some((u0, u1, v0, v1)) = pixel_rect(self.camera_from_world, self.k, p) else {
            return;
        };
        let eye_local = p.local_origin(eye_m);
        for v in v0..=v1.min(h - 1) {
            for u in u0..=u1.min(w - 1) {
                let r = v * w + u;
                let (Some((dir, limit)), Some(inv_r), Some(b)) =
                    (self.rays.get(r), self.inv.get(r), best.get_mut(r))
                else {
                    continue;
                };
                let best_t = b.unwrap_or(*limit);
                if !slab(eye_m, *inv_r, p.min_m, p.max_m, best_t) {
                    continue;
                }
                if let Some((t, _)) = p.intersect_local(eye_local, *dir) {
                    if t <= best_t {
                        *b = Some(t);
                    }
                }
            }
        }
    }
}
/// Memory [`Occluders::cast_frame`] reuses from frame to frame: each ray's reciprocal
/// direction, and a stamp per primitive for "gathered this frame".
#[derive(Clone, Debug, Default)]
pub(crate) struct CastMemory {
    inv: Vec<Vec3>,
    seen: Vec<u32>,
    stamp: u32,
}

/// A camera's viewing frustum, for culling a frame's primitives: the four planes through
/// the eye and the image's edges (every pixel ray lies inside them, pixel centres being
/// half a pixel in from the edges) and the plane the rays leave the eye across, each as a
/// world-frame inward normal and offset.
struct Frustum {
    planes: [(Vec3, f32); 5],
}

impl Frustum {
    fn new(camera_from_world: glam::Affine3A, k: &crate::camera::Intrinsics) -> Self {
        let (w, h) = (k.width_px as f32, k.height_px as f32);
        let (left, right) = (-k.cx_px / k.fx_px, (w - k.cx_px) / k.fx_px);
        let (top, bottom) = (-k.cy_px / k.fy_px, (h - k.cy_px) / k.fy_px);
        // Camera-frame inward normals: x >= left z, x <= right z, y likewise, z >= 0.
        let normals_cam = [
            Vec3::new(1.0, 0.0, -left),
            Vec3::new(-1.0, 0.0, right),
            Vec3::new(0.0, 1.0, -top),
            Vec3::new(0.0, -1.0, bottom),
            Vec3::Z,
        ];
        // n . (C p + c) = (C^T n) . p + n . c, for any affine camera_from_world.
        let c = Mat3::from(camera_from_world.matrix3);
        let t = Vec3::from(camera_from_world.translation);
        Self {
            planes: normals_cam.map(|n| (c.transpose() * n, n.dot(t))),
        }
    }

    /// Whether the box `[min_m, max_m]` lies wholly outside one of the planes (by more
    /// than rounding: a box the planes graze is kept).
    fn excludes(&self, min_m: Vec3, max_m: Vec3) -> bool {
        let (centre, half) = (0.5 * (min_m + max_m), 0.5 * (max_m - min_m));
        self.planes.iter().any(|(n, d)| {
            let reach = n.abs().dot(half);
            let at = n.dot(centre) + d;
            at + reach < -1e-4 * (1.0 + at.abs() + reach)
        })
    }
}

/// The pixels (u0..=u1, v0..=v1) a primitive's bounds can cover: the box of its corners'
/// projections widened by [`PIXEL_MARGIN_PX`], or every pixel when a corner is not in
/// front of the camera; `None` when the bounds lie wholly behind it or off the image.
fn pixel_rect(
    camera_from_world: glam::Affine3A,
    k: &crate::camera::Intrinsics,
    p: &Primitive,
) -> Option<(usize, usize, usize, usize)> {
    let (w, h) = (k.width_px as usize, k.height_px as usize);
    let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
    let (mut nearest_z, mut farthest_z) = (f32::INFINITY, f32::NEG_INFINITY);
    for c in 0..8 {
        let corner = Vec3::new(
            if c & 1 == 0 { p.min_m.x } else { p.max_m.x },
            if c & 2 == 0 { p.min_m.y } else { p.max_m.y },
            if c & 4 == 0 { p.min_m.z } else { p.max_m.z },
        );
        let q = camera_from_world.transform_point3(corner);
        nearest_z = nearest_z.min(q.z);
        farthest_z = farthest_z.max(q.z);
        if let Some((px, _)) = crate::camera::project_camera(k, q) {
            lo = lo.min(px);
            hi = hi.max(px);
        }
    }
    // Pixel rays leave the eye forward (camera z grows along them).
    if farthest_z < 0.0 {
        return None;
    }
    if nearest_z <= crate::camera::NEAR_M {
        return Some((0, w - 1, 0, h - 1));
    }
    if hi.x < -1.0 || hi.y < -1.0 || lo.x > w as f32 + 1.0 || lo.y > h as f32 + 1.0 {
        return None;
    }
    // Pixel u is the ray through u + 0.5: it is kept when u + 0.5 lies within the margin
    // of [lo, hi].
    let m = PIXEL_MARGIN_PX;
    let first = |x: f32| (x - m - 0.5).ceil().max(0.0) as usize;
    let last = |x: f32, n: usize| ((x + m - 0.5).floor().max(0.0) as usize).min(n - 1);
    Some((first(lo.x), last(hi.x, w), first(lo.y), last(hi.y, h)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Object by object over a frame, the same ranges as ray by ray, on every tier.
    #[test]
    fn a_frame_cast_object_by_object_matches_the_rays_one_by_one() {
        use crate::camera::{pixel_ray_camera, CameraPose, Intrinsics};
        use crate::rng::Rng;
        use crate::scene::{Scene, Tier};
        let k = Intrinsics::PAPER.at_resolution(12, 9);
        let mut rng = Rng::new(9, "frame cast");
        let (mut hits, mut rays_cast) = (0, 0);
        let mut memory = crate::world::FrameCast::default();
        for tier in Tier::ALL {
            let Ok(scene) = Scene::generate(tier, 4) else {
                panic!("scene");
            };
            let Ok(world) = crate::world::World::from_scene(&scene) else {
                panic!("world");
            };
            let r = scene.search_disk.radius_m;
            for n in 0..200 {
                let xy = scene.search_disk.centre_m + Vec2::new(rng.range(-r, r), rng.range(-r, r));
                let lift = if n % 2 == 0 {
                    0.7
                } else {
                    rng.range(2.0, 30.0)
                };
                let eye = xy.extend(world.ground_height_m(xy) + lift);
                let pose =
                    CameraPose::from_yaw_decline(eye, rng.range(-3.2, 3.2), rng.range(-0.2, 1.57));
                let limit = rng.range(5.0, 40.0);
                let m = pose.world_from_camera.matrix3;
                let rays: Vec<(Vec3, f32)> = (0..108)
                    .map(|p| {
                        let px = Vec2::new((p % 12) as f32 + 0.5, (p / 12) as f32 + 0.5);
                        let d = Vec3::from(m * glam::Vec3A::from(pixel_ray_camera(&k, px)));
                        (d / d.length(), limit)
                    })
                    .collect();
                let frame = world.ranges_fast_frame(&pose, &k, &rays);
                // Memory kept from frame to frame, and across worlds, answers the same.
                let reused = world.ranges_fast_frame_with(&pose, &k, &rays, &mut memory);
                assert_eq!(reused, &frame[..], "{tier:?} eye {eye}");
                for ((d, max_m), got) in rays.iter().zip(frame) {
                    let want = world.range_fast(eye, *d, *max_m);
                    assert_eq!(got, want, "{tier:?} eye {eye} dir {d}");
                    hits += usize::from(want.is_some());
                    rays_cast += 1;
                }
            }
        }
        assert!(hits > rays_cast / 4, "{hits} of {rays_cast} rays hit");
    }
}
