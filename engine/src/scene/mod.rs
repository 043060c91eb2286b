//! Procedural scenes: the six tiers of the paper's tier table (Sec. "Scene Tiers").
//!
//! A [`Scene`] is plain data: terrain, the search disk, the spawn, and labelled entities
//! made of primitive [`Part`]s (boxes, cylinders, cones, spheres) that the physics world
//! turns into colliders and the renderer into meshes. Each tier has its own generator file;
//! every generator is a pure function of (preset, seed).
//!
//! The scene is ground truth. Only the world (physics), the renderer, the detector's
//! frame measurement and the mission scorer may read it; the agent layer never sees it.
//!
//! Rooms: this file holds the [`Scene`] and its [`Entity`]s; `tier` the [`Tier`]s; `part`
//! the primitive [`Part`]s, their [`Shape`]s and [`Material`]s; `truth` what the scorer
//! knows ([`GroundTruth`]); `io` reading and writing scene files; `validate` the checks a
//! hand-edited scene must pass; `build`, `objects` and `tiers` the generators; `map` the
//! top-down picture.

mod build;
mod io;
pub mod map;
mod objects;
mod part;
pub mod preset;
pub mod terrain;
mod tier;
mod tiers;
mod truth;
mod validate;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

pub use part::{Material, Part, Shape};
pub use preset::Preset;
pub use terrain::{Terrain, TerrainWave};
pub use tier::Tier;
pub use truth::{CueTruth, Entry, GroundTruth};

use crate::error::Result;

/// The scene file format version written into every scene.
pub const FORMAT_VERSION: u32 = 1;

/// What an entity is, for scoring, maps and the detector's vocabulary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EntityKind {
    /// A goal-class object the mission is about (a victim, the church, ...).
    Target,
    /// An object a permissive detector will mistake for the goal.
    Clutter,
    /// A context object that points at the target (breadcrumbs, smoke, a parked truck,
    /// an open door).
    Cue,
    /// Buildings, walls, rubble: things robots route around and look into.
    Structure,
    /// Trees: stems with canopy.
    Vegetation,
    /// Other objects (rocks, crates, hay bales, vehicles) with no role in the mission.
    Prop,
}

/// A labelled object of the scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Entity {
    /// Instance id, unique in the scene, starting at 1 (0 is "nothing" in id buffers).
    pub id: u32,
    /// Open-vocabulary label ("person", "church", "rubble", "tree", ...).
    pub label: String,
    /// Role in the mission.
    pub kind: EntityKind,
    /// Base centre on the ground, world frame, metres.
    pub position_m: Vec3,
    /// Heading about +z, radians.
    pub yaw_rad: f32,
    /// Extent along the entity's local x and y, and its height, metres.
    pub size_m: Vec3,
    /// For targets: the share of the height not hidden by rubble, walls or canopy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub visible_fraction: Option<f32>,
    /// The primitives it is made of.
    pub parts: Vec<Part>,
}

impl Entity {
    /// The entity's height, metres.
    pub fn height_m(&self) -> f32 {
        self.size_m.z
    }

    /// Planar position (x, y), metres.
    pub fn position_xy(&self) -> Vec2 {
        self.position_m.truncate()
    }
}

/// The operator-supplied search disk D of radius R_s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchDisk {
    /// Centre, world frame, metres.
    pub centre_m: Vec2,
    /// Radius R_s, metres.
    pub radius_m: f32,
}

impl SearchDisk {
    /// Whether a planar point lies in the disk.
    pub fn contains(&self, p: Vec2) -> bool {
        p.distance(self.centre_m) <= self.radius_m
    }
}

/// Where the team starts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spawn {
    /// UGV start, planar, metres.
    pub ugv_m: Vec2,
    /// UAV start (it takes off from beside the UGV), planar, metres.
    pub uav_m: Vec2,
    /// Initial heading of both robots, radians.
    pub heading_rad: f32,
}

/// A generated (or hand-edited) scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// File format version ([`FORMAT_VERSION`]).
    pub format_version: u32,
    /// The tier it was generated for.
    pub tier: Tier,
    /// The generator seed.
    pub seed: u64,
    /// The natural-language mission brief G given to both robots.
    pub mission: String,
    /// The search disk D.
    pub search_disk: SearchDisk,
    /// The team's start.
    pub spawn: Spawn,
    /// The ground surface.
    pub terrain: Terrain,
    /// Everything on it.
    pub entities: Vec<Entity>,
    /// Targets and cue.
    pub truth: GroundTruth,
}

impl Scene {
    /// Generates the scene of `tier` and `seed` from the built-in preset.
    pub fn generate(tier: Tier, seed: u64) -> Result<Self> {
        Self::generate_with(&Preset::builtin(tier)?, seed)
    }

    /// Generates a scene from a preset.
    pub fn generate_with(preset: &Preset, seed: u64) -> Result<Self> {
        let scene = tiers::generate(preset, seed)?;
        scene.validate("generated scene")?;
        Ok(scene)
    }

    /// The entity with instance id `id`.
    pub fn entity(&self, id: u32) -> Option<&Entity> {
        // Ids are dense and 1-based in generated scenes; fall back to a search for
        // hand-edited ones.
        self.entities
            .get((id as usize).wrapping_sub(1))
            .filter(|e| e.id == id)
            .or_else(|| self.entities.iter().find(|e| e.id == id))
    }

    /// The target entities.
    pub fn targets(&self) -> impl Iterator<Item = &Entity> {
        self.truth
            .target_ids
            .iter()
            .filter_map(move |id| self.entity(*id))
    }

    /// The primary target.
    pub fn primary_target(&self) -> Option<&Entity> {
        self.entity(self.truth.primary_id)
    }
}
