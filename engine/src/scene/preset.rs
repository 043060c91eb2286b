//! Tier presets (`scenes/*.toml`): the search-disk radius R_s, terrain, spawn rule and
//! the tier's own densities and ranges. The built-in presets are compiled in; a user can
//! pass their own file.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Deserialize;

use super::terrain::MAX_HALF_EXTENT_M;
use super::Tier;
use crate::error::{read_text, EngineError, InputError, Result};

/// The most sine waves a preset's terrain may sum.
pub const MAX_TERRAIN_WAVES: usize = 64;

/// Terrain parameters.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TerrainPreset {
    /// Total amplitude of the terrain waves, metres (0 for flat ground).
    pub amplitude_m: f32,
    /// Range of wavelengths, metres.
    pub wavelength_m: [f32; 2],
    /// Number of waves.
    pub waves: usize,
    /// Margin of terrain beyond the search disk, metres.
    pub margin_m: f32,
}

/// Where the team spawns.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpawnPreset {
    /// Spawn distance from the disk centre as a fraction of R_s, [lo, hi].
    pub radius_frac: [f32; 2],
    /// Minimum planar distance between spawn and the primary target, metres.
    pub min_target_distance_m: f32,
}

/// A tier preset.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    /// The tier this preset generates.
    pub tier: Tier,
    /// Search-disk radius R_s, metres.
    pub search_radius_m: f32,
    /// Terrain.
    pub terrain: TerrainPreset,
    /// Spawn rule.
    pub spawn: SpawnPreset,
    /// The tier generator's own parameters (see each tier's `Params`).
    pub params: toml::Table,
    /// Where the preset came from (for error messages).
    #[serde(skip)]
    pub source: PathBuf,
}

fn builtin_text(tier: Tier) -> &'static str {
    match tier {
        Tier::Standard => include_str!("../../../scenes/standard.toml"),
        Tier::Forest => include_str!("../../../scenes/forest.toml"),
        Tier::Disaster => include_str!("../../../scenes/disaster.toml"),
        Tier::Warehouse => include_str!("../../../scenes/warehouse.toml"),
        Tier::Hiker => include_str!("../../../scenes/hiker.toml"),
        Tier::Farm => include_str!("../../../scenes/farm.toml"),
    }
}

impl Preset {
    /// The built-in preset of a tier (`scenes/<tier>.toml`).
    pub fn builtin(tier: Tier) -> Result<Self> {
        let path = PathBuf::from(format!("scenes/{}.toml", tier.name()));
        Self::parse(builtin_text(tier), &path)
    }

    /// Reads a preset file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        Self::parse(&text, path)
    }

    /// Parses a preset; `path` names the source in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut preset: Self = toml::from_str(text).map_err(|e| InputError::Parse {
            path: path.to_path_buf(),
            message: e.message().to_string(),
        })?;
        preset.source = path.to_path_buf();
        preset.validate()?;
        Ok(preset)
    }

    fn context(&self) -> String {
        self.source.display().to_string()
    }

    fn validate(&self) -> Result<()> {
        let ctx = self.context();
        if !(self.search_radius_m.is_finite() && self.search_radius_m >= 10.0) {
            return Err(EngineError::invalid(
                ctx,
                "search_radius_m",
                self.search_radius_m,
                "must be at least 10 m",
            ));
        }
        // The terrain is the disk plus its margin (at least 5 m): a scene holds at most
        // MAX_HALF_EXTENT_M, so a larger one is refused before it is generated.
        let half_m = self.search_radius_m + self.terrain.margin_m.max(5.0);
        if !(half_m.is_finite() && half_m <= MAX_HALF_EXTENT_M) {
            return Err(EngineError::invalid(
                ctx,
                "search_radius_m + terrain.margin_m",
                half_m,
                format!("must be at most {MAX_HALF_EXTENT_M} m (the largest terrain)"),
            ));
        }
        if self.terrain.waves > MAX_TERRAIN_WAVES {
            return Err(EngineError::invalid(
                ctx,
                "terrain.waves",
                self.terrain.waves,
                format!("must be at most {MAX_TERRAIN_WAVES}"),
            ));
        }
        check_range(&ctx, "spawn.radius_frac", self.spawn.radius_frac, 0.0, 1.0)?;
        check_range(
            &ctx,
            "terrain.wavelength_m",
            self.terrain.wavelength_m,
            2.0,
            1e4,
        )?;
        if !(self.terrain.amplitude_m.is_finite()
            && (0.0..=5.0).contains(&self.terrain.amplitude_m))
        {
            return Err(EngineError::invalid(
                ctx,
                "terrain.amplitude_m",
                self.terrain.amplitude_m,
                "must be between 0 and 5 m",
            ));
        }
        Ok(())
    }

    /// Deserializes the tier-specific `[params]` table, naming the file on error.
    pub fn tier_params<T: DeserializeOwned>(&self) -> Result<T> {
        let params = self.params.clone().try_into();
        Ok(params.map_err(|e: toml::de::Error| InputError::Parse {
            path: self.source.clone(),
            message: format!("[params]: {}", e.message()),
        })?)
    }
}

/// Checks a `[lo, hi]` range lies in `[min, max]` with `lo <= hi`.
pub fn check_range(ctx: &str, field: &str, r: [f32; 2], min: f32, max: f32) -> Result<()> {
    if !(r[0].is_finite() && r[1].is_finite() && min <= r[0] && r[0] <= r[1] && r[1] <= max) {
        return Err(EngineError::invalid(
            ctx,
            field,
            format!("[{}, {}]", r[0], r[1]),
            format!("must be [lo, hi] with {min} <= lo <= hi <= {max}"),
        ));
    }
    Ok(())
}

/// Checks an integer `[lo, hi]` range.
pub fn check_count(ctx: &str, field: &str, r: [usize; 2], max: usize) -> Result<()> {
    if !(r[0] <= r[1] && r[1] <= max) {
        return Err(EngineError::invalid(
            ctx,
            field,
            format!("[{}, {}]", r[0], r[1]),
            format!("must be [lo, hi] with lo <= hi <= {max}"),
        ));
    }
    Ok(())
}
