//! One module per subcommand.

pub mod bench;
pub mod calibrate;
pub mod eval;
pub mod faults;
#[cfg(test)]
mod fuzz;
pub mod gui;
pub mod law;
pub mod model;
pub mod planner;
pub mod preview;
pub mod progress;
pub mod record;
pub mod render;
pub mod replay;
pub mod run;
pub mod scene;
pub mod soak;

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use heroic_engine::mission::MissionFile;
use heroic_engine::scene::{Scene, Tier};

/// Where a command's scene comes from: a tier and seed, or a scene file.
#[derive(Debug, Args)]
pub struct SceneSource {
    /// Tier to generate: standard, forest, disaster, warehouse, hiker, farm.
    #[arg(long, value_parser = parse_tier, conflicts_with = "input")]
    pub tier: Option<Tier>,
    /// Generator seed (a non-negative integer; default 0).
    #[arg(long, value_parser = parse_seed, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Read a scene file (.json or .toml) instead of generating one.
    #[arg(long = "in", value_name = "FILE")]
    pub input: Option<PathBuf>,
}

impl SceneSource {
    /// A tier and seed.
    pub fn generated(tier: Tier, seed: u64) -> Self {
        Self {
            tier: Some(tier),
            seed: Some(seed),
            input: None,
        }
    }

    /// The scene of these flags where they name one (`--tier` or `--in`), else the mission
    /// file's (its scene file, or its tier with the flag's seed, else the file's, else 0).
    pub fn scene_or(&self, file: Option<&MissionFile>) -> Result<Scene> {
        let Some(file) = file.filter(|_| self.tier.is_none() && self.input.is_none()) else {
            return self.scene();
        };
        match (&file.scene, file.tier) {
            (Some(path), _) => Ok(Scene::load(path)?),
            (None, Some(tier)) => Ok(Scene::generate(tier, self.seed.or(file.seed).unwrap_or(0))?),
            (None, None) => bail!(
                "{}: names no tier or scene, and no --tier or --in was given",
                file.path.display()
            ),
        }
    }

    /// Loads or generates the scene.
    pub fn scene(&self) -> Result<Scene> {
        Ok(match (&self.input, self.tier) {
            (Some(path), _) => Scene::load(path)?,
            (None, Some(tier)) => Scene::generate(tier, self.seed.unwrap_or(0))?,
            (None, None) => {
                bail!(
                    "give --tier (standard, forest, disaster, warehouse, hiker, farm) or --in FILE"
                )
            }
        })
    }
}

/// The mission file of `--mission`, read and checked.
pub fn mission_file(path: Option<&std::path::Path>) -> Result<Option<MissionFile>> {
    Ok(match path {
        Some(p) => Some(MissionFile::load(p)?),
        None => None,
    })
}

/// Parses a tier name for clap, with the engine's message on error.
pub fn parse_tier(s: &str) -> Result<Tier, String> {
    s.parse::<Tier>().map_err(|e| e.to_string())
}

/// Parses a seed: a non-negative integer.
pub fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("the seed must be a non-negative integer, got '{s}'"))
}
