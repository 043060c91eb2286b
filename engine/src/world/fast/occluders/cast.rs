//! One ray's cast over the grid ([`Occluders::cast`]): clipped to the grid and below
//! its highest primitive, then walked cell by cell (Amanatides-Woo), meeting each cell's
//! primitives whose bounds the ray crosses, until a cell holds the nearest hit.

use glam::{Vec2, Vec3};

use super::primitive::slab;
use super::{Cell, Occluders, PrimitiveHit, PARALLEL};

impl Occluders {
    /// The nearest primitive along the unit ray `origin_m + t * dir` with `t <= max_m`.
    pub(crate) fn cast(&self, origin_m: Vec3, dir: Vec3, max_m: f32) -> Option<PrimitiveHit> {
        if self.primitives.is_empty() {
            return None;
        }
        let (t0, t1) = self.clip(origin_m, dir, max_m)?;
        // Walk the cells from t0.
        let mut walk = GridWalk::new(self, origin_m, dir, t0);
        let inv = dir.recip();
        // The nearest hit so far: distance, primitive, normal in the primitive's frame
        // (turned into the world frame once, for the winner).
        let mut best: Option<(f32, usize, Vec3)> = None;
        let mut best_t = t1;
        let mut enter = t0;
        loop {
            let exit = walk.tx.min(walk.ty).min(t1);
            let cell = self.cells[walk.j as usize * self.cols + walk.i as usize];
            let low_z = origin_m.z + dir.z * if dir.z < 0.0 { exit } else { enter };
            if cell.len > 0
                && low_z <= cell.top_m
                && !self.meet_cell(cell, origin_m, dir, inv, &mut best_t, &mut best)
            {
                break;
            }
            if best_t <= exit || exit >= t1 {
                break;
            }
            enter = exit;
            if !walk.step(self.cols, self.rows) {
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

    /// The stretch `[t0, t1]` of the unit ray `origin_m + t * dir`, `t <= max_m`, over
    /// the grid's planar bounds and below the highest primitive; `None` where there is
    /// none.
    #[inline]
    fn clip(&self, origin_m: Vec3, dir: Vec3, max_m: f32) -> Option<(f32, f32)> {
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
        Some((t0, t1))
    }

    /// Meets the unit ray with every primitive of `cell` whose bounds it crosses before
    /// `best_t`, keeping the nearest hit in `best` and its distance in `best_t`; `false`
    /// where the cell's run of primitives is out of range (the walk stops).
    #[inline]
    fn meet_cell(
        &self,
        cell: Cell,
        origin_m: Vec3,
        dir: Vec3,
        inv: Vec3,
        best_t: &mut f32,
        best: &mut Option<(f32, usize, Vec3)>,
    ) -> bool {
        let run = cell.start as usize..(cell.start + cell.len) as usize;
        let (Some(items), Some(bounds)) = (self.items.get(run.clone()), self.item_bounds.get(run))
        else {
            return false;
        };
        for (&k, [lo, hi]) in items.iter().zip(bounds) {
            if !slab(origin_m, inv, *lo, *hi, *best_t) {
                continue;
            }
            let Some(p) = self.primitives.get(k as usize) else {
                continue;
            };
            if let Some((t, n)) = p.intersect(origin_m, dir) {
                if t <= *best_t {
                    *best_t = t;
                    *best = Some((t, k as usize, n));
                }
            }
        }
        true
    }
}

/// A ray's walk over the grid's cells (Amanatides-Woo): the cell it is in, the way it
/// steps along each axis, the ray parameter at which it crosses the next cell edge on
/// each axis, and how far it goes between edges on each axis.
struct GridWalk {
    i: isize,
    j: isize,
    si: isize,
    sj: isize,
    tx: f32,
    ty: f32,
    dtx: f32,
    dty: f32,
}

impl GridWalk {
    /// The walk of the unit ray `origin_m + t * dir` over `grid`'s cells from `t0`.
    #[inline]
    fn new(grid: &Occluders, origin_m: Vec3, dir: Vec3, t0: f32) -> Self {
        let start = origin_m + dir * t0;
        let cell_m = grid.cell_m;
        let local = (start.truncate() - grid.origin_m) / cell_m;
        let i = (local.x.floor().max(0.0) as usize).min(grid.cols - 1) as isize;
        let j = (local.y.floor().max(0.0) as usize).min(grid.rows - 1) as isize;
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
        let tx = next(i, si, origin_m.x, dir.x, grid.origin_m.x);
        let ty = next(j, sj, origin_m.y, dir.y, grid.origin_m.y);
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
        Self {
            i,
            j,
            si,
            sj,
            tx,
            ty,
            dtx,
            dty,
        }
    }

    /// Steps into the next cell across the nearer edge; `false` when that leaves the
    /// grid of `cols x rows` cells.
    #[inline]
    fn step(&mut self, cols: usize, rows: usize) -> bool {
        if self.tx < self.ty {
            self.i += self.si;
            self.tx += self.dtx;
        } else {
            self.j += self.sj;
            self.ty += self.dty;
        }
        !(self.i < 0 || self.j < 0 || self.i as usize >= cols || self.j as usize >= rows)
    }
}
