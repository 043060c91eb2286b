//! Non-goal detections (rubble, vehicles, barns, trails, breadcrumbs): a separate tracker
//! that never touches the goal posterior. Aerial triage and the cue prior read it.

use glam::Vec2;
use serde::{Deserialize, Serialize};

/// Same-label detections within this distance merge, metres.
pub const MERGE_M: f32 = 5.0;

/// A context object the robot has seen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContextObject {
    /// Its label.
    pub label: String,
    /// Mean back-projected position, planar, metres.
    pub position_m: Vec2,
    /// Detections merged into it.
    pub count: u32,
    /// Last time seen, seconds.
    pub last_seen_s: f32,
}

/// The context tracker.
#[derive(Clone, Debug, Default)]
pub struct ContextTracker {
    objects: Vec<ContextObject>,
}

impl ContextTracker {
    /// An empty tracker.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a detection of `label` at `p`.
    pub fn add(&mut self, label: &str, p: Vec2, t_s: f32) {
        if !p.is_finite() {
            return;
        }
        if let Some(o) = self
            .objects
            .iter_mut()
            .find(|o| o.label == label && o.position_m.distance(p) < MERGE_M)
        {
            let n = o.count as f32;
            o.position_m = (o.position_m * n + p) / (n + 1.0);
            o.count += 1;
            o.last_seen_s = t_s;
            return;
        }
        self.objects.push(ContextObject {
            label: label.to_string(),
            position_m: p,
            count: 1,
            last_seen_s: t_s,
        });
    }

    /// Every object, in first-seen order.
    pub fn objects(&self) -> &[ContextObject] {
        &self.objects
    }
}
