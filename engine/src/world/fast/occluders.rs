//! Analytic ray casts against the scene's solid parts, for batch sensing (lite depth,
//! lite visibility): the same boxes, cylinders, cones and spheres the rapier colliders
//! are built from, bucketed in a uniform planar grid and intersected in closed form
//! (slabs and quadrics) instead of by GJK. The grid is walked cell by cell along the ray
//! (Amanatides-Woo), so a cast stops at the first cell that holds its nearest hit.
//!
//! Agreement with parry's ray casts on the colliders is a test (`tests/world.rs`).

use glam::{Mat3, Vec2, Vec3};

use crate::scene::{Scene, Shape};

/// Planar grid cell, metres: about a tree crown's width.
const CELL_M: f32 = 2.5;
/// Cells along a side at most (coarser cells for areas wider than 2.5 km).
const MAX_CELLS: usize = 1024;

/// How far outside the box of a primitive's projected corners a pixel centre may lie and
/// still be tested, pixels: a ray through a pixel centre meets the bounds only where the
/// centre lies within that box (the projection of a convex set lies within its corners'
/// hull), so the margin is for rounding alone (the frame-cast test fails below 0).
const PIXEL_MARGIN_PX: f32 = 0.05;

/// Directions closer than this to a plane count as parallel to it.
const PARALLEL: f32 = 1e-9;

/// One solid primitive in its own frame.
#[derive(Clone, Copy, Debug)]
struct Primitive {
    centre_m: Vec3,
    part_from_world: Mat3,
    kind: Kind,
    entity_id: u32,
    min_m: Vec3,
    max_m: Vec3,
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Cuboid { half_m: Vec3 },
    Cylinder { radius_m: f32, half_height_m: f32 },
    Cone { radius_m: f32, half_height_m: f32 },
    Sphere { radius_m: f32 },
}

/// A grid cell: a run of primitive indices and the highest point of what it holds.
#[derive(Clone, Copy, Debug, Default)]
struct Cell {
    start: u32,
    len: u32,
    top_m: f32,
}

/// The first primitive a ray meets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PrimitiveHit {
    /// Distance along the unit ray, metres (0 when the ray starts inside).
    pub distance_m: f32,
    /// Outward surface normal, world frame.
    pub normal: Vec3,
    /// The entity the primitive belongs to.
    pub entity_id: u32,
    /// The primitive, for [`Occluders::bounds`].
    pub primitive: u32,
}

/// The solid parts of a scene in a planar grid, for analytic ray casts.
#[derive(Clone, Debug)]
pub(crate) struct Occluders {
    /// Grid cell side, metres.
    cell_m: f32,
    primitives: Vec<Primitive>,
    /// The bounds (min, max) of the primitive of each entry of `items`, in the same order,
    /// so a cell's quick tests read one contiguous run.
    item_bounds: Vec<[Vec3; 2]>,
    origin_m: Vec2,
    cols: usize,
    rows: usize,
    cells: Vec<Cell>,
    items: Vec<u32>,
    top_m: f32,
    /// (entity id, primitive index) for every primitive, sorted.
    by_entity: Vec<(u32, u32)>,
}

impl Occluders {
    /// Buckets every solid part of `scene`.
    pub(crate) fn from_scene(scene: &Scene) -> Self {
        let mut primitives = Vec::new();
        for entity in &scene.entities {
            for part in entity.parts.iter().filter(|p| p.solid) {
                let kind = match part.shape {
                    Shape::Cuboid { half_extents_m } => Kind::Cuboid {
                        half_m: half_extents_m,
                    },
                    Shape::Cylinder {
                        radius_m,
                        half_height_m,
                    } => Kind::Cylinder {
                        radius_m,
                        half_height_m,
                    },
                    Shape::Cone {
                        radius_m,
                        half_height_m,
                    } => Kind::Cone {
                        radius_m,
                        half_height_m,
                    },
                    Shape::Sphere { radius_m } => Kind::Sphere { radius_m },
                };
                let (min_m, max_m) = part.world_aabb();
                if !(min_m.is_finite() && max_m.is_finite()) {
                    continue;
                }
                primitives.push(Primitive {
                    centre_m: part.centre_m,
                    part_from_world: Mat3::from_quat(part.rotation.inverse()),
                    kind,
                    entity_id: entity.id,
                    min_m,
                    max_m,
                });
            }
        }
        let (lo, hi) = primitives.iter().fold(
            (
                Vec2::splat(-scene.terrain.half_extent_m),
                Vec2::splat(scene.terrain.half_extent_m),
            ),
            |(lo, hi), p| (lo.min(p.min_m.truncate()), hi.max(p.max_m.truncate())),
        );
        let cell_m = CELL_M.max((hi - lo).max_element() / MAX_CELLS as f32);
        let cols = (((hi.x - lo.x) / cell_m).ceil() as usize).clamp(1, MAX_CELLS);
        let rows = (((hi.y - lo.y) / cell_m).ceil() as usize).clamp(1, MAX_CELLS);
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); cols * rows];
        let mut tops = vec![f32::NEG_INFINITY; cols * rows];
        let cell_of =
            |x: f32, n: usize, o: f32| (((x - o) / cell_m).floor().max(0.0) as usize).min(n - 1);
        for (k, p) in primitives.iter().enumerate() {
            for j in cell_of(p.min_m.y, rows, lo.y)..=cell_of(p.max_m.y, rows, lo.y) {
                for i in cell_of(p.min_m.x, cols, lo.x)..=cell_of(p.max_m.x, cols, lo.x) {
                    buckets[j * cols + i].push(k as u32);
                    tops[j * cols + i] = tops[j * cols + i].max(p.max_m.z);
                }
            }
        }
        let mut cells = Vec::with_capacity(buckets.len());
        let mut items = Vec::new();
        for (bucket, top_m) in buckets.into_iter().zip(tops) {
            cells.push(Cell {
                start: items.len() as u32,
                len: bucket.len() as u32,
                top_m,
            });
            items.extend(bucket);
        }
        let top_m = primitives
            .iter()
            .map(|p| p.max_m.z)
            .fold(f32::NEG_INFINITY, f32::max);
        let mut by_entity: Vec<(u32, u32)> = primitives
            .iter()
            .enumerate()
            .map(|(k, p)| (p.entity_id, k as u32))
            .collect();
        by_entity.sort_unstable();
        let item_bounds = items
            .iter()
            .filter_map(|&k| primitives.get(k as usize))
            .map(|p| [p.min_m, p.max_m])
            .collect();
        Self {
            cell_m,
            item_bounds,
            primitives,
            origin_m: lo,
            cols,
            rows,
            cells,
            items,
            top_m,
            by_entity,
        }
    }

    /// The nearest primitive along the unit ray `origin_m + t * dir` with `t <= max_m`.
    pub(crate) fn cast(&self, origin_m: Vec3, dir: Vec3, max_m: f32) -> Option<PrimitiveHit> {
        if self.primitives.is_empty() {
            return None;
        }
        // Clip to the grid's planar bounds and below the highest primitive.
        let size = Vec2::new(self.cols as f32, self.rows as f32) * self.cell_m;
        let (mut t0, mut t1) = (0.0f32, max_m);
        for axis in 0..2 {
            let (o, d, lo) = (origin_m[axis], dir[axis], self.origin_m[axis]);
            let hi = lo + size[axis];
            if d.abs() < PARALLEL {
                if o < lo || o > hi {
                    return None;
                }
            } else {
                let (a, b) = ((lo - o) / d, (hi - o) / d);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        if origin_m.z > self.top_m {
            if dir.z >= 0.0 {
                return None;
            }
            t0 = t0.max((self.top_m - origin_m.z) / dir.z);
        } else if dir.z > 0.0 {
            t1 = t1.min((self.top_m - origin_m.z) / dir.z);
        }
        if t0 > t1 {
            return None;
        }

        // Walk the cells from t0.
        let start = origin_m + dir * t0;
        let cell_m = self.cell_m;
        let local = (start.truncate() - self.origin_m) / cell_m;
        let mut i = (local.x.floor().max(0.0) as usize).min(self.cols - 1) as isize;
        let mut j = (local.y.floor().max(0.0) as usize).min(self.rows - 1) as isize;
        let step = |d: f32| if d > 0.0 { 1isize } else { -1 };
        let (si, sj) = (step(dir.x), step(dir.y));
        let next = |cell: isize, s: isize, o: f32, d: f32, lo: f32| {
            if d.abs() < PARALLEL {
                f32::INFINITY
            } else {
                let edge = lo + (cell + isize::from(s > 0)) as f32 * cell_m;
                (edge - o) / d
            }
        };
        let mut tx = next(i, si, origin_m.x, dir.x, self.origin_m.x);
        let mut ty = next(j, sj, origin_m.y, dir.y, self.origin_m.y);
        let dtx = if dir.x.abs() < PARALLEL {
            f32::INFINITY
        } else {
            cell_m / dir.x.abs()
        };
        let dty = if dir.y.abs() < PARALLEL {
            f32::INFINITY
        } else {
            cell_m / dir.y.abs()
        };
        let inv = dir.recip();

        // The nearest hit so far: distance, primitive, normal in the primitive's frame
        // (turned into the world frame once, for the winner).
        let mut best: Option<(f32, usize, Vec3)> = None;
        let mut best_t = t1;
        let mut enter = t0;
        loop {
            let exit = tx.min(ty).min(t1);
            let cell = self.cells[j as usize * self.cols + i as usize];
            let low_z = origin_m.z + dir.z * if dir.z < 0.0 { exit } else { enter };
            if cell.len > 0 && low_z <= cell.top_m {
                let run = cell.start as usize..(cell.start + cell.len) as usize;
                let (Some(items), Some(bounds)) =
                    (self.items.get(run.clone()), self.item_bounds.get(run))
                else {
                    break;
                };
                for (&k, [lo, hi]) in items.iter().zip(bounds) {
                    if !slab(origin_m, inv, *lo, *hi, best_t) {
                        continue;
                    }
                    let Some(p) = self.primitives.get(k as usize) else {
                        continue;
                    };
                    if let Some((t, n)) = p.intersect(origin_m, dir) {
                        if t <= best_t {
                            best_t = t;
                            best = Some((t, k as usize, n));
                        }
                    }
                }
            }
            if best_t <= exit || exit >= t1 {
                break;
            }
            enter = exit;
            if tx < ty {
                i += si;
                tx += dtx;
            } else {
                j += sj;
                ty += dty;
            }
            if i < 0 || j < 0 || i as usize >= self.cols || j as usize >= self.rows {
                break;
            }
        }
        let (distance_m, k, n) = best?;
        let p = self.primitives.get(k)?;
        Some(PrimitiveHit {
            distance_m,
            normal: p.part_from_world.transpose() * n,
            entity_id: p.entity_id,
            primitive: k as u32,
        })
    }

    /// Whether primitive `primitive` meets the unit ray `origin_m + t * dir` with
    /// `t <= max_m`, by the same tests [`Occluders::cast`] makes of it.
    pub(crate) fn meets(&self, primitive: u32, origin_m: Vec3, dir: Vec3, max_m: f32) -> bool {
        self.primitives.get(primitive as usize).is_some_and(|p| {
            slab(origin_m, dir.recip(), p.min_m, p.max_m, max_m)
                && p.intersect(origin_m, dir).is_some_and(|(t, _)| t <= max_m)
        })
    }

    /// The bounds (min, max) of primitive `primitive`, world frame.
    pub(crate) fn bounds(&self, primitive: u32) -> Option<(Vec3, Vec3)> {
        let p = self.primitives.get(primitive as usize)?;
        Some((p.min_m, p.max_m))
    }

    /// The bounds (min, max) of every primitive of entity `entity_id`; `None` when it has
    /// none.
    pub(crate) fn entity_bounds(&self, entity_id: u32) -> Option<(Vec3, Vec3)> {
        let first = self.by_entity.partition_point(|(id, _)| *id < entity_id);
        self.by_entity[first..]
            .iter()
            .take_while(|(id, _)| *id == entity_id)
            .filter_map(|(_, k)| self.primitives.get(*k as usize))
            .map(|p| (p.min_m, p.max_m))
            .reduce(|(lo, hi), (a, b)| (lo.min(a), hi.max(b)))
    }
}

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
        // Primitives met this frame carry this frame's stamp.
        *stamp = stamp.wrapping_add(1);
        if *stamp == 0 || seen.len() != self.primitives.len() {
            seen.clear();
            seen.resize(self.primitives.len(), 0);
            *stamp = 1;
        }
        let stamp = *stamp;
        // The cells within reach of the eye, each primitive once.
        let cell_of = |x: f32, o: f32, n: usize| {
            (((x - o) / self.cell_m).floor().max(0.0) as usize).min(n - 1)
        };
        let frustum = Frustum::new(camera_from_world, k);
        // Every ray runs from the eye to its own limit: what any can meet lies within the
        // planar bounds of those segments (tighter than the frustum's to the longest limit,
        // where rays drop below the terrain's lowest point early).
        let (lo, hi) = rays
            .iter()
            .filter(|(_, limit)| *limit > 0.0)
            .map(|(d, limit)| (eye_m + *d * *limit).truncate())
            .fold((eye_m.truncate(), eye_m.truncate()), |(lo, hi), p| {
                (lo.min(p), hi.max(p))
            });
        // A centimetre over, for rounding.
        let (lo, hi) = (lo - Vec2::splat(0.01), hi + Vec2::splat(0.01));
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
                    // Out of reach of every ray: nothing of it is within the limit.
                    if eye_m.clamp(p.min_m, p.max_m).distance(eye_m) > reach_m {
                        continue;
                    }
                    // Wholly outside the image's frustum: no pixel ray meets it.
                    if frustum.excludes(p.min_m, p.max_m) {
                        continue;
                    }
                    let Some((u0, u1, v0, v1)) = pixel_rect(camera_from_world, k, p) else {
                        continue;
                    };
                    let eye_local = p.local_origin(eye_m);
                    for v in v0..=v1.min(h - 1) {
                        for u in u0..=u1.min(w - 1) {
                            let r = v * w + u;
                            let (Some((dir, limit)), Some(inv_r), Some(b)) =
                                (rays.get(r), inv.get(r), best.get_mut(r))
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

/// Whether the ray meets the box within `[0, max_t]` (`inv` is the direction's reciprocal).
/// Plain comparisons, not `min`/`max`: a NaN bound (a zero direction component on a face)
/// never narrows the interval, so the test passes and the exact test decides.
#[inline]
fn slab(origin: Vec3, inv: Vec3, lo: Vec3, hi: Vec3, max_t: f32) -> bool {
    let (mut near, mut far) = (0.0f32, max_t);
    for k in 0..3 {
        let a = (lo[k] - origin[k]) * inv[k];
        let b = (hi[k] - origin[k]) * inv[k];
        let (a, b) = if a < b { (a, b) } else { (b, a) };
        if a > near {
            near = a;
        }
        if b < far {
            far = b;
        }
    }
    near <= far
}

impl Primitive {
    /// The exact hit of the unit ray with this primitive, if any: its distance and the
    /// outward normal in the primitive's own frame.
    #[inline]
    fn intersect(&self, origin_m: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        self.intersect_local(self.local_origin(origin_m), dir)
    }

    /// `origin_m` in the primitive's frame (for [`Primitive::intersect_local`]: many rays
    /// from one eye share it).
    #[inline]
    fn local_origin(&self, origin_m: Vec3) -> Vec3 {
        self.part_from_world * (origin_m - self.centre_m)
    }

    /// [`Primitive::intersect`] from the origin `o` in the primitive's frame.
    #[inline]
    fn intersect_local(&self, o: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        let d = self.part_from_world * dir;
        match self.kind {
            Kind::Cuboid { half_m } => cuboid(o, d, half_m),
            Kind::Sphere { radius_m } => sphere(o, d, radius_m),
            Kind::Cylinder {
                radius_m,
                half_height_m,
            } => cylinder(o, d, radius_m, half_height_m),
            Kind::Cone {
                radius_m,
                half_height_m,
            } => cone(o, d, radius_m, half_height_m),
        }
    }
}

/// A box of half extents `h` about the origin; (t, normal), t = 0 from inside.
fn cuboid(o: Vec3, d: Vec3, h: Vec3) -> Option<(f32, Vec3)> {
    let (mut near, mut far) = (f32::NEG_INFINITY, f32::INFINITY);
    let mut axis = 0;
    for k in 0..3 {
        if d[k].abs() < PARALLEL {
            if o[k].abs() > h[k] {
                return None;
            }
            continue;
        }
        let a = (-h[k] - o[k]) / d[k];
        let b = (h[k] - o[k]) / d[k];
        let (a, b) = (a.min(b), a.max(b));
        if a > near {
            near = a;
            axis = k;
        }
        far = far.min(b);
    }
    if near > far || far < 0.0 {
        return None;
    }
    if near < 0.0 {
        return Some((0.0, -d));
    }
    let mut n = Vec3::ZERO;
    n[axis] = -d[axis].signum();
    Some((near, n))
}

/// A sphere of radius `r` about the origin.
fn sphere(o: Vec3, d: Vec3, r: f32) -> Option<(f32, Vec3)> {
    let c = o.length_squared() - r * r;
    if c <= 0.0 {
        return Some((0.0, -d));
    }
    let b = o.dot(d);
    let disc = b * b - c;
    if disc < 0.0 || b > 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t >= 0.0).then(|| (t, (o + d * t) / r))
}

/// A cylinder of radius `r` along z from `-hh` to `hh`.
fn cylinder(o: Vec3, d: Vec3, r: f32, hh: f32) -> Option<(f32, Vec3)> {
    let radial = o.truncate().length_squared() - r * r;
    if radial <= 0.0 && o.z.abs() <= hh {
        return Some((0.0, -d));
    }
    let mut best: Option<(f32, Vec3)> = None;
    let mut keep = |t: f32, n: Vec3| {
        if t >= 0.0 && best.is_none_or(|(b, _)| t < b) {
            best = Some((t, n));
        }
    };
    let a = d.truncate().length_squared();
    if a > PARALLEL {
        let b = o.truncate().dot(d.truncate());
        let disc = b * b - a * radial;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            let p = o + d * t;
            if p.z.abs() <= hh {
                keep(t, (p.truncate() / r).extend(0.0));
            }
        }
    }
    if d.z.abs() > PARALLEL {
        for cap in [-hh, hh] {
            let t = (cap - o.z) / d.z;
            let p = o + d * t;
            if p.truncate().length_squared() <= r * r {
                keep(t, Vec3::Z * cap.signum());
            }
        }
    }
    best
}

/// A cone along z: base of radius `r` at `-hh`, apex at `hh`.
fn cone(o: Vec3, d: Vec3, r: f32, hh: f32) -> Option<(f32, Vec3)> {
    if hh <= 0.0 {
        return None;
    }
    let k2 = (r / (2.0 * hh)).powi(2);
    // w = hh - z: the distance below the apex, where the radius is sqrt(k2) * w.
    let w = hh - o.z;
    let dw = -d.z;
    let c = o.truncate().length_squared() - k2 * w * w;
    if c <= 0.0 && (0.0..=2.0 * hh).contains(&w) {
        return Some((0.0, -d));
    }
    let mut best: Option<(f32, Vec3)> = None;
    let mut keep = |t: f32, n: Vec3| {
        if t >= 0.0 && best.is_none_or(|(b, _)| t < b) {
            best = Some((t, n));
        }
    };
    let a = d.truncate().length_squared() - k2 * dw * dw;
    let b = o.truncate().dot(d.truncate()) - k2 * w * dw;
    let mut side = |t: f32| {
        let p = o + d * t;
        let wp = hh - p.z;
        if (0.0..=2.0 * hh).contains(&wp) {
            let n = Vec3::new(p.x, p.y, k2 * wp).normalize_or_zero();
            keep(t, n);
        }
    };
    if a.abs() > PARALLEL {
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let s = disc.sqrt();
            side((-b - s) / a);
            side((-b + s) / a);
        }
    } else if b.abs() > PARALLEL {
        side(-c / (2.0 * b));
    }
    if d.z.abs() > PARALLEL {
        let t = (-hh - o.z) / d.z;
        let p = o + d * t;
        if p.truncate().length_squared() <= r * r {
            keep(t, -Vec3::Z);
        }
    }
    best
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

    #[test]
    fn a_box_is_met_on_its_near_face() {
        let (t, n) = cuboid(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, Vec3::ONE).unwrap_or_default();
        assert!((t - 4.0).abs() < 1e-6 && n == -Vec3::X, "{t} {n}");
        assert!(cuboid(Vec3::new(-5.0, 2.0, 0.0), Vec3::X, Vec3::ONE).is_none());
        assert_eq!(
            cuboid(Vec3::ZERO, Vec3::X, Vec3::ONE).map(|h| h.0),
            Some(0.0)
        );
    }

    #[test]
    fn a_cylinder_is_met_on_its_side_and_caps() {
        let side = cylinder(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 1.0, 2.0).unwrap_or_default();
        assert!((side.0 - 4.0).abs() < 1e-6, "{side:?}");
        let cap = cylinder(Vec3::new(0.5, 0.0, 5.0), -Vec3::Z, 1.0, 2.0).unwrap_or_default();
        assert!((cap.0 - 3.0).abs() < 1e-6 && cap.1 == Vec3::Z, "{cap:?}");
        assert!(cylinder(Vec3::new(-5.0, 0.0, 2.5), Vec3::X, 1.0, 2.0).is_none());
    }

    #[test]
    fn a_cone_narrows_toward_its_apex() {
        // Radius 1 at z = -1, 0.5 at z = 0, 0 at z = 1.
        let mid = cone(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 1.0, 1.0).unwrap_or_default();
        assert!((mid.0 - 4.5).abs() < 1e-5, "{mid:?}");
        let base = cone(Vec3::new(0.9, 0.0, -5.0), Vec3::Z, 1.0, 1.0).unwrap_or_default();
        assert!(
            (base.0 - 4.0).abs() < 1e-5 && base.1 == -Vec3::Z,
            "{base:?}"
        );
        assert!(cone(Vec3::new(-5.0, 0.0, 0.9), Vec3::X + Vec3::Y * 0.5, 1.0, 1.0).is_none());
        let top = cone(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, 1.0, 1.0).unwrap_or_default();
        assert!((top.0 - 4.0).abs() < 1e-4, "{top:?}");
    }

    #[test]
    fn a_sphere_behind_the_ray_is_missed() {
        assert!(sphere(Vec3::new(5.0, 0.0, 0.0), Vec3::X, 1.0).is_none());
        let hit = sphere(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 1.0).unwrap_or_default();
        assert!((hit.0 - 4.0).abs() < 1e-6 && hit.1 == -Vec3::X);
    }
}
