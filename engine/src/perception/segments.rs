//! The renderer's segmentation of a frame: for each instance id in view, its class label
//! and tight pixel box. Labels come from a [`ClassMap`] (instance id to class), the
//! semantic channel a simulator's renderer provides; it holds no positions and no notion of
//! which instance is the target.

use crate::render::{Frame, SKY_ID, TERRAIN_ID};
use crate::scene::Scene;

/// Instance id to class label, as the renderer's semantic segmentation knows it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClassMap {
    labels: Vec<Option<String>>,
}

impl ClassMap {
    /// The class of every instance the renderer draws for `scene`.
    pub fn from_scene(scene: &Scene) -> Self {
        let max = scene.entities.iter().map(|e| e.id).max().unwrap_or(0) as usize;
        let mut labels = vec![None; max + 1];
        for e in &scene.entities {
            if let Some(slot) = labels.get_mut(e.id as usize) {
                *slot = Some(e.label.clone());
            }
        }
        Self { labels }
    }

    /// The class of instance `id`, if the renderer drew one.
    pub fn label(&self, id: u32) -> Option<&str> {
        self.labels.get(id as usize).and_then(|l| l.as_deref())
    }

    /// How many ids the map spans.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether the map is empty.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }
}

/// One instance's footprint in a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Instance id.
    pub id: u32,
    /// Tight box: first and one-past-last column and row.
    pub u0: u32,
    /// Top row.
    pub v0: u32,
    /// One past the right column.
    pub u1: u32,
    /// One past the bottom row.
    pub v1: u32,
    /// Pixels covered.
    pub pixels: u32,
}

impl Segment {
    /// Tight box height in pixels.
    pub fn height_px(&self) -> u32 {
        self.v1 - self.v0
    }
}

/// Every instance in view (sky and terrain excluded), in id order.
pub fn segments(frame: &Frame, capacity: usize) -> Vec<Segment> {
    let w = frame.width();
    let mut acc: Vec<Segment> = Vec::with_capacity(capacity);
    let mut index: Vec<u32> = vec![u32::MAX; capacity];
    for (i, &id) in frame.ids.iter().enumerate() {
        if id == SKY_ID || id == TERRAIN_ID {
            continue;
        }
        let (u, v) = (i as u32 % w, i as u32 / w);
        let slot = id as usize;
        if slot >= index.len() {
            index.resize(slot + 1, u32::MAX);
        }
        let k = index[slot];
        if k == u32::MAX {
            index[slot] = acc.len() as u32;
            acc.push(Segment {
                id,
                u0: u,
                v0: v,
                u1: u + 1,
                v1: v + 1,
                pixels: 1,
            });
        } else if let Some(s) = acc.get_mut(k as usize) {
            s.u0 = s.u0.min(u);
            s.u1 = s.u1.max(u + 1);
            s.v1 = s.v1.max(v + 1);
            s.pixels += 1;
        }
    }
    acc.sort_by_key(|s| s.id);
    acc
}
