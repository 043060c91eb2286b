//! `heroic render`: a robot's camera frame at any mission time, as color.png, depth.png
//! (colour-mapped, with its metre scale), ids.png, depth_mm.png (16-bit millimetres),
//! depth_m.pfm (f32 metres) and frame.json.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use heroic_engine::camera::Intrinsics;
use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::perception::camera_poses;
use heroic_engine::record::sample::ROBOTS;
use heroic_engine::render::depth_export::{save_depth_mm_png, save_depth_pfm, sensor_files_json};
use heroic_engine::render::{CameraPose, Frame, Gpu, RenderConfig, Renderer};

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
    /// Mission time, sim seconds (0 to the budget, 900 s). The robots' poses come from the
    /// mission run headless to that time in lite mode (cheap and deterministic; a full-mode
    /// run can take another path), unless --full is given.
    #[arg(long, default_value = "0", allow_negative_numbers = true)]
    pub t: f32,
    /// Run the mission in full mode (rendered perception) to --t and write the frames of
    /// its last reflex tick (1 Hz) at or before --t, at the mission's 640x480.
    #[arg(long)]
    pub full: bool,
    /// Output folder.
    #[arg(long, default_value = "out/render")]
    pub out: PathBuf,
    /// Image width, pixels (the field of view is kept; default 640; not with --full).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height, pixels (default 480; not with --full).
    #[arg(long)]
    pub height: Option<u32>,
}

/// Runs `heroic render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    let config = MissionConfig::default();
    if !(args.t.is_finite() && (0.0..=config.budget_s).contains(&args.t)) {
        bail!(
            "--t {}: a mission time in sim seconds from 0 to the budget ({} s)",
            args.t,
            config.budget_s
        );
    }
    if args.full && (args.width.is_some() || args.height.is_some()) {
        bail!("--width and --height do not apply to --full (its frames are the mission's 640x480)");
    }
    let (width, height) = (args.width.unwrap_or(640), args.height.unwrap_or(480));
    if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
        bail!("--width and --height must be between 16 and 4096 pixels");
    }
    let scene = args.source.scene()?;
    let gpu = Gpu::headless()?;
    let mode = if args.full { Mode::Full } else { Mode::Lite };
    let mut mission = Mission::new(scene.clone(), config, mode, Some(&gpu))?;
    let mut events = Vec::new();
    while !mission.done() && mission.t_s() + 1e-4 < args.t {
        mission.step(&mut events)?;
    }
    if mission.t_s() + 1e-4 < args.t {
        println!(
            "note: the mission ended at {:.1} s; rendering its last poses",
            mission.t_s()
        );
    }
    let mut t_s = mission.t_s();
    let mut renderer = None;
    let frames: Vec<Frame> = if args.full && !mission.last_frames().is_empty() {
        // The last reflex tick's time: frames are rendered once a reflex period.
        let period_s = mission.config().reflex_period_s;
        t_s = (t_s / period_s + 1e-4).floor() * period_s;
        mission
            .last_frames()
            .iter()
            .map(|f| Frame::clone(f))
            .collect()
    } else {
        let config = RenderConfig {
            intrinsics: Intrinsics::PAPER.at_resolution(width, height),
            ..RenderConfig::default()
        };
        let r = renderer.insert(Renderer::new(&gpu.device, &gpu.queue, &scene, config)?);
        let poses: [CameraPose; 2] = camera_poses(mission.uav(), mission.ugv());
        r.render(&poses)?
    };
    let jobs: Vec<(&str, usize)> = match args.agent {
        Agent::Uav => vec![("", 0)],
        Agent::Ugv => vec![("", 1)],
        Agent::Both => vec![("uav", 0), ("ugv", 1)],
    };
    for (name, k) in &jobs {
        let Some(frame) = frames.get(*k) else {
            bail!("the renderer returned {} frames", frames.len());
        };
        let dir = if name.is_empty() {
            args.out.clone()
        } else {
            args.out.join(name)
        };
        frame.save_pictures(&dir)?;
        save_depth_mm_png(frame, &dir.join("depth_mm.png"))?;
        save_depth_pfm(frame, &dir.join("depth_m.pfm"))?;
        let mut files = sensor_files_json();
        files["depth_preview"] = serde_json::json!({
            "file": "depth.png",
            "content": "z-depth colour-mapped for a person, with its metre scale",
        });
        let meta = serde_json::json!({
            "tier": scene.tier,
            "seed": scene.seed,
            "agent": ROBOTS.get(*k),
            "t_s": t_s,
            "poses_from": if args.full { "full-mode mission (its last reflex tick)" } else { "lite-mode mission" },
            "adapter": gpu.describe(),
            "intrinsics": frame.intrinsics,
            "camera_position_m": frame.pose.position_m(),
            "camera_forward": frame.pose.forward(),
            "world_from_camera": frame.pose.world_from_camera,
            "files": files,
        });
        let path = dir.join("frame.json");
        std::fs::write(&path, serde_json::to_string_pretty(&meta)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!(
            "wrote {}/{{color,depth,ids,depth_mm}}.png, depth_m.pfm and frame.json (t = {t_s:.1} s)",
            dir.display()
        );
    }
    if let Some(r) = renderer {
        let stats = r.stats();
        println!(
            "{} on {}: {} instance draws and {} triangles over {} camera(s); the scene has {} instances",
            scene.tier,
            gpu.describe(),
            stats.instances_drawn,
            stats.triangles_drawn,
            frames.len(),
            stats.instances
        );
    }
    Ok(())
}
