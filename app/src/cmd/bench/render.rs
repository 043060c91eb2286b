//! `heroic bench render`: frames per second with read-back, per tier's densest seed, with
//! one camera, two, and with culling and level of detail off.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use heroic_engine::camera::Intrinsics;
use heroic_engine::render::{CameraPose, Gpu, RenderConfig, Renderer};
use heroic_engine::scene::{Scene, Tier};

use super::start_poses;

/// Arguments of `heroic bench render`.
#[derive(Debug, Args)]
pub struct RenderBench {
    /// Seeds searched for each tier's densest scene.
    #[arg(long, default_value = "8")]
    pub seeds: u64,
    /// Frames timed per configuration.
    #[arg(long, default_value = "60")]
    pub frames: u32,
    /// Image width.
    #[arg(long, default_value = "640")]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value = "480")]
    pub height: u32,
}

/// Frames per second of `poses` rendered together, and the triangles per submission.
fn fps(renderer: &mut Renderer, poses: &[CameraPose], frames: u32) -> Result<(f64, usize)> {
    renderer.render(poses)?;
    let start = Instant::now();
    for _ in 0..frames {
        renderer.render(poses)?;
    }
    let per_submission = start.elapsed().as_secs_f64() / f64::from(frames.max(1));
    Ok((1.0 / per_submission, renderer.stats().triangles_drawn))
}

/// Runs `heroic bench render`.
pub fn run(args: &RenderBench) -> Result<()> {
    let gpu = Gpu::headless()?;
    let intrinsics = Intrinsics::PAPER.at_resolution(args.width, args.height);
    println!(
        "render benchmark: {}x{} colour + depth + ids with read-back, {} frames each, on {}",
        args.width,
        args.height,
        args.frames,
        gpu.describe()
    );
    println!("fps = camera frames per second (a two-camera submission counts two frames)\n");
    println!(
        "{:<10} {:>4} {:>6} {:>9} | {:>8} {:>8} {:>8} | {:>9} {:>8} | {:>8} {:>8}",
        "tier",
        "seed",
        "inst",
        "tris",
        "UAV fps",
        "UGV fps",
        "2cam fps",
        "UGV tris",
        "UAV tris",
        "raw fps",
        "raw tris"
    );
    for tier in Tier::ALL {
        let mut densest: Option<Scene> = None;
        for seed in 0..args.seeds.max(1) {
            let s = Scene::generate(tier, seed)?;
            let parts = |s: &Scene| s.entities.iter().map(|e| e.parts.len()).sum::<usize>();
            if densest.as_ref().is_none_or(|d| parts(&s) > parts(d)) {
                densest = Some(s);
            }
        }
        let Some(scene) = densest else { continue };
        let (uav, ugv) = start_poses(&scene)?;
        let config = RenderConfig {
            intrinsics,
            ..RenderConfig::default()
        };
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &scene, config)?;
        let (uav_fps, uav_tris) = fps(&mut renderer, &[uav], args.frames)?;
        let (ugv_fps, ugv_tris) = fps(&mut renderer, &[ugv], args.frames)?;
        let (two_fps, _) = fps(&mut renderer, &[uav, ugv], args.frames)?;
        // The same scene with no culling and no level of detail: raw lavapipe throughput
        // for the scene's full triangle count.
        let raw_config = RenderConfig {
            frustum_culling: false,
            level_of_detail: false,
            ..config
        };
        let mut raw = Renderer::new(&gpu.device, &gpu.queue, &scene, raw_config)?;
        let (raw_fps, raw_tris) = fps(&mut raw, &[ugv], args.frames)?;
        println!(
            "{:<10} {:>4} {:>6} {:>9} | {:>8.1} {:>8.1} {:>8.1} | {:>9} {:>8} | {:>8.1} {:>8}",
            tier.name(),
            scene.seed,
            renderer.stats().instances,
            renderer.scene_triangles(),
            uav_fps,
            ugv_fps,
            2.0 * two_fps,
            ugv_tris,
            uav_tris,
            raw_fps,
            raw_tris
        );
    }
    Ok(())
}
