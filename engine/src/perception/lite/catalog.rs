//! The lite detector's catalog: every object the renderer would draw, indexed by position,
//! in two parts as the rendered detector treats them. The objects the vocabulary names
//! (goal classes, confusers, context) get the calibration's per-object response every
//! frame; the rest (structures, trees, props) can only carry a background phantom, which
//! the rendered detector places on any segment in view, so lite looks at them only on the
//! frames that draw one.

use glam::{Vec2, Vec3};

use crate::perception::calibration::Vocabulary;
use crate::scene::{Entity, Scene};

/// Spatial index cell, metres.
const CELL_M: f32 = 10.0;

/// One catalogued object: what visibility and projection need of it.
#[derive(Clone, Debug)]
pub(super) struct Entry {
    /// Its instance id.
    pub(super) id: u32,
    /// Its class label.
    pub(super) label: String,
    /// Base centre, world frame, metres.
    pub(super) base_m: Vec3,
    /// Height, metres.
    pub(super) height_m: f32,
    /// Half the larger horizontal extent, metres.
    pub(super) half_width_m: f32,
}

/// Objects indexed by position on a square grid.
#[derive(Clone, Debug)]
pub(super) struct Index {
    /// The objects, in the scene's (instance id) order.
    pub(super) entries: Vec<Entry>,
    origin: Vec2,
    cols: usize,
    cells: Vec<Vec<u32>>,
}

impl Index {
    /// The entities of `scene` that `keep` selects.
    fn new(scene: &Scene, keep: impl Fn(&Entity) -> bool) -> Self {
        let entries: Vec<Entry> = scene
            .entities
            .iter()
            .filter(|e| keep(e))
            .map(|e| Entry {
                id: e.id,
                label: e.label.clone(),
                base_m: e.position_m,
                height_m: e.height_m(),
                half_width_m: 0.5 * e.size_m.x.max(e.size_m.y),
            })
            .collect();
        let half = scene.terrain.half_extent_m;
        let cols = ((2.0 * half / CELL_M).ceil() as usize).max(1);
        let mut cells = vec![Vec::new(); cols * cols];
        let origin = Vec2::splat(-half);
        for (k, e) in entries.iter().enumerate() {
            let c = ((e.base_m.truncate() - origin) / CELL_M).floor();
            let (i, j) = (
                c.x.clamp(0.0, (cols - 1) as f32) as usize,
                c.y.clamp(0.0, (cols - 1) as f32) as usize,
            );
            if let Some(cell) = cells.get_mut(j * cols + i) {
                cell.push(k as u32);
            }
        }
        Self {
            entries,
            origin,
            cols,
            cells,
        }
    }

    /// The indices of the entries in the cells within `radius` of `p`, ascending, into `out`.
    pub(super) fn near(&self, p: Vec2, radius: f32, out: &mut Vec<u32>) {
        out.clear();
        let lo = ((p - Vec2::splat(radius) - self.origin) / CELL_M).floor();
        let hi = ((p + Vec2::splat(radius) - self.origin) / CELL_M).floor();
        let clamp = |x: f32| x.clamp(0.0, (self.cols - 1) as f32) as usize;
        for j in clamp(lo.y)..=clamp(hi.y) {
            for i in clamp(lo.x)..=clamp(hi.x) {
                if let Some(cell) = self.cells.get(j * self.cols + i) {
                    out.extend_from_slice(cell);
                }
            }
        }
        out.sort_unstable();
    }
}

/// The objects of a scene, indexed by position: those the vocabulary names and the rest.
#[derive(Clone, Debug)]
pub struct LiteCatalog {
    /// Goal classes, confusers and context objects.
    pub(super) named: Index,
    /// Everything else the renderer draws.
    pub(super) unnamed: Index,
}

impl LiteCatalog {
    /// Every object of `scene`, split by whether `vocabulary` can report it.
    pub fn new(scene: &Scene, vocabulary: &Vocabulary) -> Self {
        let named = |e: &Entity| {
            vocabulary.is_context(&e.label)
                || vocabulary
                    .confusion
                    .iter()
                    .any(|c| c.goal == e.label || c.confusers.contains(&e.label))
        };
        Self {
            named: Index::new(scene, named),
            unnamed: Index::new(scene, |e| !named(e)),
        }
    }
}
