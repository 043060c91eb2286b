//! `heroic render`: a robot's camera frame at mission start, as color.png, depth.png
//! (colour-mapped, with its metre scale) and ids.png, plus frame.json.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use heroic_engine::camera::Intrinsics;
use heroic_engine::render::{CameraPose, Gpu, RenderConfig, Renderer};

use super::SceneSource;

/// Which robot's camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Agent {
    /// The UAV's gimballed camera.
    Uav,
    /// The UGV's body camera.
    Ugv,
    /// Both, into `DIR/uav` and `DIR/ugv`.
    Both,
}

/// Arguments of `heroic render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene.
    #[command(flatten)]
    pub source: SceneSource,
    /// Whose camera.
    #[arg(long, value_enum, default_value = "uav")]
    pub agent: Agent,
    /// Mission time, seconds. Only the start (0) exists until the mission runner lands.
    #[arg(long, default_value = "0")]
    pub t: f32,
    /// Output folder.
    #[arg(long, default_value = "out/render")]
    pub out: PathBuf,
    /// Image width, pixels (the field of view is kept).
    #[arg(long, default_value = "640")]
    pub width: u32,
    /// Image height, pixels.
    #[arg(long, default_value = "480")]
    pub height: u32,
}

/// The team's cameras at mission start (also the benches' start poses).
use heroic_engine::mission::start_poses;

/// Runs `heroic render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    if !(args.t.is_finite() && args.t == 0.0) {
        bail!(
            "--t {}: only the mission start (--t 0) can be rendered until the mission runner exists",
            args.t
        );
    }
    if !(16..=4096).contains(&args.width) || !(16..=4096).contains(&args.height) {
        bail!("--width and --height must be between 16 and 4096 pixels");
    }
    let scene = args.source.scene()?;
    let (uav, ugv) = start_poses(&scene)?;
    let gpu = Gpu::headless()?;
    let config = RenderConfig {
        intrinsics: Intrinsics::PAPER.at_resolution(args.width, args.height),
        ..RenderConfig::default()
    };
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &scene, config)?;
    let jobs: Vec<(&str, CameraPose)> = match args.agent {
        Agent::Uav => vec![("", uav)],
        Agent::Ugv => vec![("", ugv)],
        Agent::Both => vec![("uav", uav), ("ugv", ugv)],
    };
    let poses: Vec<CameraPose> = jobs.iter().map(|(_, p)| *p).collect();
    let frames = renderer.render(&poses)?;
    for ((name, _), frame) in jobs.iter().zip(&frames) {
        let dir = if name.is_empty() {
            args.out.clone()
        } else {
            args.out.join(name)
        };
        frame.save_pictures(&dir)?;
        let meta = serde_json::json!({
            "tier": scene.tier,
            "seed": scene.seed,
            "agent": if name.is_empty() { format!("{:?}", args.agent).to_lowercase() } else { name.to_string() },
            "t_s": args.t,
            "adapter": gpu.describe(),
            "intrinsics": frame.intrinsics,
            "camera_position_m": frame.pose.position_m(),
            "camera_forward": frame.pose.forward(),
            "world_from_camera": frame.pose.world_from_camera,
        });
        let path = dir.join("frame.json");
        std::fs::write(&path, serde_json::to_string_pretty(&meta)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!(
            "wrote {}/{{color,depth,ids}}.png and frame.json",
            dir.display()
        );
    }
    let stats = renderer.stats();
    println!(
        "{} on {}: {} instance draws and {} triangles over {} camera(s); the scene has {} instances",
        scene.tier,
        gpu.describe(),
        stats.instances_drawn,
        stats.triangles_drawn,
        frames.len(),
        stats.instances
    );
    Ok(())
}
