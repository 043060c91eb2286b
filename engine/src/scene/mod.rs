//! Procedural scenes: the six tiers of the paper's tier table (Sec. "Scene Tiers").
//!
//! A [`Scene`] is plain data: terrain, the search disk, the spawn, and labelled entities
//! made of primitive [`Part`]s (boxes, cylinders, cones, spheres) that the physics world
//! turns into colliders and the renderer into meshes. Each tier has its own generator file;
//! every generator is a pure function of (preset, seed).
//!
//! The scene is ground truth. Only the world (physics), the renderer, the detector's
//! frame measurement and the mission scorer may read it; the agent layer never sees it.

mod build;
pub mod map;
mod objects;
pub mod preset;
pub mod terrain;
mod tiers;

use std::path::Path;
use std::str::FromStr;

use glam::{Quat, Vec2, Vec3};
use serde::{Deserialize, Serialize};

pub use preset::Preset;
pub use terrain::{Terrain, TerrainWave};

use crate::error::{read_text, EngineError, Result};

/// The scene file format version written into every scene.
pub const FORMAT_VERSION: u32 = 1;

/// The six scene tiers of the paper's tier table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tier {
    /// Church, truck, person or bench on open ground with groves and depots.
    Standard,
    /// A hut under a sparse or dense 24-30 m conifer canopy.
    Forest,
    /// A person inside a small 20x20 m collapsed house, 30-55% visible.
    Disaster,
    /// 3-5 victims in and around a 40x24 m collapsed warehouse.
    Warehouse,
    /// A person 4 m off a trail end under a dense canopy, with breadcrumbs.
    Hiker,
    /// A person in the farmhouse, the open barn or behind the shed; one cue names it.
    Farm,
}

impl Tier {
    /// All tiers in the paper's order.
    pub const ALL: [Tier; 6] = [
        Tier::Standard,
        Tier::Forest,
        Tier::Disaster,
        Tier::Warehouse,
        Tier::Hiker,
        Tier::Farm,
    ];

    /// The tier's name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Tier::Standard => "standard",
            Tier::Forest => "forest",
            Tier::Disaster => "disaster",
            Tier::Warehouse => "warehouse",
            Tier::Hiker => "hiker",
            Tier::Farm => "farm",
        }
    }
}

impl std::fmt::Display for Tier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Tier {
    type Err = EngineError;

    fn from_str(s: &str) -> Result<Self> {
        let lower = s.trim().to_lowercase();
        let alias = if lower == "usar" {
            "disaster"
        } else {
            lower.as_str()
        };
        Tier::ALL
            .into_iter()
            .find(|t| t.name() == alias)
            .ok_or_else(|| EngineError::UnknownTier {
                name: s.to_string(),
                expected: Tier::ALL.map(Tier::name).join(", "),
            })
    }
}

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

/// Surface material: the renderer's colour per class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Material {
    /// Grass and soil.
    Ground,
    /// A dirt trail.
    Dirt,
    /// Concrete walls and slabs.
    Concrete,
    /// Brick or plaster walls.
    Brick,
    /// Timber: barns, sheds, huts, doors.
    Wood,
    /// Sheet metal: roofs, containers.
    Metal,
    /// Roof tiles.
    Roof,
    /// Broken masonry.
    Rubble,
    /// Tree bark.
    Bark,
    /// Leaves and needles.
    Foliage,
    /// A person's clothing and skin.
    Person,
    /// Fabric (backpacks, tents).
    Fabric,
    /// Vehicle paint.
    Paint,
    /// Paper.
    Paper,
    /// Stone (rocks, statues).
    Stone,
    /// Straw (hay bales, scarecrows).
    Straw,
    /// Smoke (not solid).
    Smoke,
}

impl Material {
    /// The material's colour (sRGB, opaque), shared by maps and rendered frames.
    pub fn colour_srgb(self) -> [u8; 4] {
        let [r, g, b] = match self {
            Material::Ground => [96, 128, 72],
            Material::Dirt => [150, 120, 80],
            Material::Concrete => [170, 170, 165],
            Material::Brick => [165, 90, 70],
            Material::Wood => [140, 100, 60],
            Material::Metal => [120, 130, 145],
            Material::Roof => [110, 60, 55],
            Material::Rubble => [125, 115, 100],
            Material::Bark => [90, 65, 40],
            Material::Foliage => [40, 95, 45],
            Material::Person => [255, 60, 60],
            Material::Fabric => [220, 50, 160],
            Material::Paint => [70, 110, 200],
            Material::Paper => [245, 245, 235],
            Material::Stone => [140, 140, 150],
            Material::Straw => [220, 190, 90],
            Material::Smoke => [200, 200, 200],
        };
        [r, g, b, 255]
    }
}

/// A primitive solid. Cylinders and cones have their axis along local +z, the cone's
/// apex at +z.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Shape {
    /// A box with the given half extents along local x, y, z.
    Cuboid {
        /// Half extents, metres.
        half_extents_m: Vec3,
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius, metres.
        radius_m: f32,
        /// Half height, metres.
        half_height_m: f32,
    },
    /// A cone along local z, apex up.
    Cone {
        /// Base radius, metres.
        radius_m: f32,
        /// Half height, metres.
        half_height_m: f32,
    },
    /// A sphere.
    Sphere {
        /// Radius, metres.
        radius_m: f32,
    },
}

fn is_true(b: &bool) -> bool {
    *b
}

fn yes() -> bool {
    true
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// One primitive of an entity, placed in the world frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// The primitive.
    pub shape: Shape,
    /// Centre of the primitive in the world frame, metres.
    pub centre_m: Vec3,
    /// Orientation `world_from_part`.
    pub rotation: Quat,
    /// Surface material.
    pub material: Material,
    /// Whether it blocks motion and sight (smoke and trail decals do not).
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub solid: bool,
    /// A cylinder whose end caps are always hidden inside other geometry (a stem between
    /// the ground and its crown): renderers may leave the caps out.
    #[serde(default, skip_serializing_if = "is_false")]
    pub hidden_ends: bool,
}

impl Part {
    /// The axis-aligned bounds (min, max) of the part in the world frame.
    pub fn world_aabb(&self) -> (Vec3, Vec3) {
        let half = match self.shape {
            Shape::Cuboid { half_extents_m } => half_extents_m,
            Shape::Cylinder {
                radius_m,
                half_height_m,
            }
            | Shape::Cone {
                radius_m,
                half_height_m,
            } => Vec3::new(radius_m, radius_m, half_height_m),
            Shape::Sphere { radius_m } => Vec3::splat(radius_m),
        };
        if let Shape::Sphere { .. } = self.shape {
            return (self.centre_m - half, self.centre_m + half);
        }
        let m = glam::Mat3::from_quat(self.rotation);
        let extent = m.x_axis.abs() * half.x + m.y_axis.abs() * half.y + m.z_axis.abs() * half.z;
        (self.centre_m - extent, self.centre_m + extent)
    }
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

    /// The scene as pretty JSON (byte-identical for the same tier and seed).
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| EngineError::Parse {
            path: "scene".into(),
            message: e.to_string(),
        })
    }

    /// The scene as TOML.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| EngineError::Parse {
            path: "scene".into(),
            message: e.to_string(),
        })
    }

    /// Parses a scene from JSON text; `path` names the source in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        let scene: Self = serde_json::from_str(text).map_err(|e| EngineError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        scene.validate(&path.display().to_string())?;
        Ok(scene)
    }

    /// Parses a scene from TOML text.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self> {
        let scene: Self = toml::from_str(text).map_err(|e| EngineError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().lines().next().unwrap_or_default().to_string()
                + &e.span()
                    .map(|s| format!(" (at byte {})", s.start))
                    .unwrap_or_default(),
        })?;
        scene.validate(&path.display().to_string())?;
        Ok(scene)
    }

    /// Reads a scene file (`.json` or `.toml`, by extension).
    pub fn load(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        match path.extension().and_then(|e| e.to_str()) {
            Some("toml") => Self::from_toml(&text, path),
            _ => Self::from_json(&text, path),
        }
    }

    /// Writes the scene (`.json` or `.toml`, by extension).
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = match path.extension().and_then(|e| e.to_str()) {
            Some("toml") => self.to_toml()?,
            _ => self.to_json()?,
        };
        std::fs::write(path, text).map_err(|source| EngineError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Checks the invariants a hand-edited scene must keep: finite numbers, positive sizes,
    /// unique ids, targets that exist. `context` names the source in errors.
    pub fn validate(&self, context: &str) -> Result<()> {
        let bad = |field: String, value: &dyn std::fmt::Display, reason: &str| {
            Err(EngineError::invalid(context, field, value, reason))
        };
        if self.format_version != FORMAT_VERSION {
            return bad(
                "format_version".into(),
                &self.format_version,
                &format!("this build reads version {FORMAT_VERSION}"),
            );
        }
        let r = self.search_disk.radius_m;
        if !(r.is_finite() && r > 0.0) {
            return bad(
                "search_disk.radius_m".into(),
                &r,
                "must be a positive number",
            );
        }
        if !self.search_disk.centre_m.is_finite() {
            return bad(
                "search_disk.centre_m".into(),
                &self.search_disk.centre_m,
                "must be finite",
            );
        }
        for (name, v) in [
            ("spawn.ugv_m", self.spawn.ugv_m),
            ("spawn.uav_m", self.spawn.uav_m),
        ] {
            if !v.is_finite() {
                return bad(name.into(), &v, "must be finite");
            }
        }
        self.terrain.validate(context)?;
        let mut ids: Vec<u32> = Vec::with_capacity(self.entities.len());
        for (i, e) in self.entities.iter().enumerate() {
            let at = format!("entities[{i}] ('{}')", e.label);
            if e.id == 0 {
                return bad(
                    format!("{at}.id"),
                    &e.id,
                    "ids start at 1 (0 means nothing)",
                );
            }
            if !(e.position_m.is_finite() && e.yaw_rad.is_finite() && e.size_m.is_finite()) {
                return bad(format!("{at}.position_m"), &e.position_m, "must be finite");
            }
            if let Some(nu) = e.visible_fraction {
                if !(nu > 0.0 && nu <= 1.0) {
                    return bad(format!("{at}.visible_fraction"), &nu, "must be in (0, 1]");
                }
            }
            for (k, p) in e.parts.iter().enumerate() {
                let ok = p.centre_m.is_finite()
                    && p.rotation.is_finite()
                    && (p.rotation.length() - 1.0).abs() < 1e-3
                    && match p.shape {
                        Shape::Cuboid { half_extents_m } => half_extents_m.min_element() > 0.0,
                        Shape::Cylinder {
                            radius_m,
                            half_height_m,
                        }
                        | Shape::Cone {
                            radius_m,
                            half_height_m,
                        } => radius_m > 0.0 && half_height_m > 0.0,
                        Shape::Sphere { radius_m } => radius_m > 0.0,
                    };
                if !ok {
                    return bad(
                        format!("{at}.parts[{k}]"),
                        &format!("{:?}", p.shape),
                        "needs finite centre, unit rotation and positive sizes",
                    );
                }
            }
            ids.push(e.id);
        }
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return bad("entities[].id".into(), &w[0], "ids must be unique");
        }
        if self.truth.target_ids.is_empty() {
            return bad(
                "truth.target_ids".into(),
                &"[]",
                "a scene needs at least one target",
            );
        }
        for id in self.truth.target_ids.iter().chain([&self.truth.primary_id]) {
            if self.entity(*id).is_none() {
                return bad("truth.target_ids".into(), id, "no entity has this id");
            }
        }
        Ok(())
    }
}
