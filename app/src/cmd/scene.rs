//! `heroic scene`: generate a tier's scene (or read a scene file back), save it and draw
//! its top-down map.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use heroic_engine::scene::{map, EntityKind, Preset, Scene, Tier};

use super::{parse_seed, parse_tier};

/// Arguments of `heroic scene`.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// Tier to generate: standard, forest, disaster, warehouse, hiker, farm.
    #[arg(long, value_parser = parse_tier, conflicts_with = "input")]
    pub tier: Option<Tier>,
    /// Generator seed (a non-negative integer).
    #[arg(long, value_parser = parse_seed, allow_hyphen_values = true, default_value = "0")]
    pub seed: u64,
    /// A preset file to use instead of the tier's built-in `scenes/<tier>.toml`.
    #[arg(long, conflicts_with = "input")]
    pub preset: Option<PathBuf>,
    /// Read a scene file (.json or .toml) instead of generating one.
    #[arg(long = "in", value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Write the scene here (.json or .toml).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write a top-down map picture here.
    #[arg(long)]
    pub png: Option<PathBuf>,
}

/// Runs `heroic scene`.
pub fn run(args: &SceneArgs) -> Result<()> {
    let scene = if let Some(path) = &args.input {
        Scene::load(path)?
    } else if let Some(path) = &args.preset {
        let preset = Preset::from_file(path)?;
        if let Some(tier) = args.tier {
            if tier != preset.tier {
                bail!(
                    "{}: the preset is for tier '{}', not '{tier}'",
                    path.display(),
                    preset.tier
                );
            }
        }
        Scene::generate_with(&preset, args.seed)?
    } else {
        let Some(tier) = args.tier else {
            bail!("give --tier (standard, forest, disaster, warehouse, hiker, farm) or --in FILE");
        };
        Scene::generate(tier, args.seed)?
    };
    print!("{}", summary(&scene));
    if let Some(out) = &args.out {
        scene.save(out)?;
        println!("scene written to {}", out.display());
    }
    if let Some(png) = &args.png {
        map::save_png(&scene, png)?;
        println!("map written to {}", png.display());
    }
    Ok(())
}

/// A few lines about a scene.
pub fn summary(scene: &Scene) -> String {
    let count = |k: EntityKind| scene.entities.iter().filter(|e| e.kind == k).count();
    let mut s = format!(
        "{} seed {}: \"{}\"\n  search disk R_s {:.0} m; {} entities ({} structures, {} trees, {} clutter, {} cues)\n",
        scene.tier,
        scene.seed,
        scene.mission,
        scene.search_disk.radius_m,
        scene.entities.len(),
        count(EntityKind::Structure),
        count(EntityKind::Vegetation),
        count(EntityKind::Clutter),
        count(EntityKind::Cue),
    );
    s.push_str(&format!("  truth: {}\n", scene.truth.description));
    for t in scene.targets() {
        let p = t.position_m;
        let nu = t
            .visible_fraction
            .map_or(String::new(), |v| format!(", {:.0}% visible", v * 100.0));
        let primary = if t.id == scene.truth.primary_id {
            " (primary)"
        } else {
            ""
        };
        s.push_str(&format!(
            "  target #{} {} at ({:.1}, {:.1}){nu}{primary}\n",
            t.id, t.label, p.x, p.y
        ));
    }
    s.push_str(&format!(
        "  spawn at ({:.1}, {:.1})\n",
        scene.spawn.ugv_m.x, scene.spawn.ugv_m.y
    ));
    s
}
