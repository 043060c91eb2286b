//! Ground truth the scorer needs and agents never see: the targets, the farm tier's cue
//! and the ways into the structures.

use glam::Vec2;
use serde::{Deserialize, Serialize};

/// A cue that names the target's building (farm tier).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CueTruth {
    /// The cue's label ("open door", "parked truck", "smoke").
    pub label: String,
    /// The cue entity.
    pub cue_id: u32,
    /// The building the cue names.
    pub building_id: u32,
}

/// Ground truth the scorer needs (never given to agents).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Every target entity (victims), in id order.
    pub target_ids: Vec<u32>,
    /// The primary target (one trapped victim on the warehouse tier).
    pub primary_id: u32,
    /// Where the target is, in words (for maps and logs).
    pub description: String,
    /// The farm tier's cue.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cue: Option<CueTruth>,
    /// Ways into the structures (the warehouse's crack and collapsed corner, doors,
    /// breaches), for maps and tests.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub entries: Vec<Entry>,
}

/// A way into a structure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// What it is ("crack", "collapsed corner", "door", "blocked door").
    pub label: String,
    /// Where it is, planar, world frame, metres.
    pub position_m: Vec2,
}

impl Entry {
    /// An entry called `label` at `position_m`.
    pub fn new(label: &str, position_m: Vec2) -> Self {
        Self {
            label: label.to_string(),
            position_m,
        }
    }
}
