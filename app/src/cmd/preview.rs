//! `heroic preview` (and `heroic` with no arguments): the default mission's brief, scale
//! law and scene, with its map written to `out/`. The live console and the mission runner
//! build on this.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use heroic_engine::scale_law::ScaleLaw;
use heroic_engine::scene::{map, Scene, Tier};

use super::{parse_seed, parse_tier};

/// Arguments of `heroic preview`.
#[derive(Debug, Args)]
pub struct PreviewArgs {
    /// Tier.
    #[arg(long, value_parser = parse_tier, default_value = "disaster")]
    pub tier: Tier,
    /// Seed.
    #[arg(long, value_parser = parse_seed, allow_hyphen_values = true, default_value = "7")]
    pub seed: u64,
    /// Folder for the map.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

impl Default for PreviewArgs {
    fn default() -> Self {
        Self {
            tier: Tier::Disaster,
            seed: 7,
            out: PathBuf::from("out"),
        }
    }
}

/// Runs the preview.
pub fn run(args: &PreviewArgs) -> Result<()> {
    let scene = Scene::generate(args.tier, args.seed)?;
    println!("HEROIC mission preview\n");
    print!("{}", super::scene::summary(&scene));
    let (brief, law) = ScaleLaw::from_text(&scene.mission)?;
    println!("\nWhat the robots derive from the brief alone:\n");
    print!("{}", super::law::describe(&brief, &law));
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let png = args.out.join(format!("{}-{}.png", scene.tier, scene.seed));
    map::save_png(&scene, &png)?;
    println!("\nmap written to {}", png.display());
    Ok(())
}
