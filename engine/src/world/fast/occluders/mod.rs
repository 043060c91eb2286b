//! Analytic ray casts against the scene's solid parts, for batch sensing (lite depth,
//! lite visibility): the same boxes, cylinders, cones and spheres the rapier colliders
//! are built from, bucketed in a uniform planar grid and intersected in closed form
//! (slabs and quadrics) instead of by GJK. The grid is walked cell by cell along the ray
//! (Amanatides-Woo), so a cast stops at the first cell that holds its nearest hit.
//!
//! Agreement with parry's ray casts on the colliders is a test (`tests/world.rs`).
//!
//! Rooms: this file holds the grid ([`Occluders`], built from a scene, with the bounds
//! the sight-line shortcut asks for); `primitive` the primitives and their closed-form
//! intersections; `cast` one ray's walk over the grid ([`Occluders::cast`]); `frame` a
//! camera's frame of rays met object by object ([`Occluders::cast_frame`]).

mod cast;
mod frame;
mod primitive;

use glam::{Vec2, Vec3};

pub(crate) use frame::CastMemory;
use primitive::{slab, Primitive};

use crate::scene::Scene;

/// Planar grid cell, metres: about a tree crown's width.
const CELL_M: f32 = 2.5;
/// Cells along a side at most (coarser cells for areas wider than 2.5 km).
const MAX_CELLS: usize = 1024;

/// Directions closer than this to a plane count as parallel to it.
const PARALLEL: f32 = 1e-9;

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
        let primitives: Vec<Primitive> = scene
            .entities
            .iter()
            .flat_map(|entity| {
                entity
                    .parts
                    .iter()
                    .filter(|p| p.solid)
                    .filter_map(|part| Primitive::of_part(part, entity.id))
            })
            .collect();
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
        let (cells, items) = bucket(&primitives, lo, cell_m, cols, rows);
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

/// The grid of `cols x rows` cells of side `cell_m` from `origin_m`: every cell's run of
/// the primitives whose planar bounds overlap it (in order) and the highest point of
/// what it holds, and the runs themselves, one after another.
fn bucket(
    primitives: &[Primitive],
    origin_m: Vec2,
    cell_m: f32,
    cols: usize,
    rows: usize,
) -> (Vec<Cell>, Vec<u32>) {
    let lo = origin_m;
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
    (cells, items)
}
