//! `heroic bench perception`: detector milliseconds per frame (rendered and lite), depth
//! sensing, and belief cell updates per second, per tier.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use heroic_engine::belief::Belief;
use heroic_engine::perception::{
    ClassMap, DepthNoise, Detector, LiteCatalog, LiteDetector, Observation, RenderedDetector,
    Vocabulary,
};
use heroic_engine::render::{Gpu, RenderConfig, Renderer};
use heroic_engine::rng::Rng;
use heroic_engine::scale_law::ScaleLaw;
use heroic_engine::scene::{Scene, Tier};
use heroic_engine::world::World;

use super::start_poses;

/// Arguments of `heroic bench perception`.
#[derive(Debug, Args)]
pub struct PerceptionBench {
    /// Frames timed per tier.
    #[arg(long, default_value = "60")]
    pub frames: u32,
}

/// Runs `heroic bench perception`.
pub fn run(args: &PerceptionBench) -> Result<()> {
    let gpu = Gpu::headless()?;
    let vocabulary = Vocabulary::builtin()?;
    println!(
        "perception benchmark: {} frames per tier (seed 0), UGV camera at spawn, on {}",
        args.frames,
        gpu.describe()
    );
    println!(
        "belief: negative evidence from every 2nd pixel of each axis on one core; each sampled"
    );
    println!("pixel is a pixel-to-cell update (a cell takes at most one per frame)\n");
    println!(
        "{:<10} | {:>12} {:>12} {:>12} | {:>13} {:>14}",
        "tier", "rendered ms", "lite ms", "sensing ms", "cells/frame", "M updates/s"
    );
    for tier in Tier::ALL {
        tier_row(&gpu, &vocabulary, tier, args.frames.max(1))?;
    }
    Ok(())
}

/// Mean wall milliseconds of `n` calls of `f`.
fn mean_ms(n: u32, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..n {
        f();
    }
    t.elapsed().as_secs_f64() * 1e3 / f64::from(n)
}

/// Times `n` frames of each stage on `tier`'s seed 0 from the UGV's start pose; prints a row.
fn tier_row(gpu: &Gpu, vocabulary: &Vocabulary, tier: Tier, n: u32) -> Result<()> {
    let scene = Scene::generate(tier, 0)?;
    let world = World::from_scene(&scene)?;
    let (_, law) = ScaleLaw::from_text(&scene.mission)?;
    let goal = ScaleLaw::from_text(&scene.mission)?.0.goal.noun;
    let (_, ugv) = start_poses(&scene)?;
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default())?;
    let frame = renderer.render(&[ugv])?.remove(0);
    let mut rendered = RenderedDetector::new(
        ClassMap::from_scene(&scene),
        vocabulary.clone(),
        Rng::new(0, "bench"),
    );
    let mut lite = LiteDetector::new(
        LiteCatalog::new(&scene, vocabulary),
        vocabulary.clone(),
        Rng::new(0, "bench"),
    );
    let rendered_ms = mean_ms(n, || {
        std::hint::black_box(rendered.detect(&frame, &goal));
    });
    let lite_ms = mean_ms(n, || {
        std::hint::black_box(lite.detect(&world, &ugv, &frame.intrinsics, &goal));
    });
    let t = Instant::now();
    let mut depth = heroic_engine::perception::sense(&frame, &DepthNoise::default(), 0);
    for k in 1..n {
        depth = heroic_engine::perception::sense(&frame, &DepthNoise::default(), u64::from(k));
    }
    let sense_ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(n);
    let mut belief = Belief::new(scene.search_disk.centre_m, scene.search_disk.radius_m);
    let obs = Observation {
        pose: ugv,
        intrinsics: frame.intrinsics,
        detections: Vec::new(),
        depth,
    };
    let radius = law.ugv_sensing_radius_m.max(15.0);
    let t = Instant::now();
    let mut cells = 0usize;
    for k in 0..n {
        cells += belief
            .integrate(&obs, &goal, radius, k as f32)
            .negative_cells;
    }
    let secs = t.elapsed().as_secs_f64();
    // Every sampled pixel is a cell update attempt; count the pixels visited.
    let samples = f64::from(n) * f64::from(frame.width() / 2) * f64::from(frame.height() / 2);
    println!(
        "{:<10} | {:>12.2} {:>12.3} {:>12.2} | {:>13} {:>14.1}",
        tier.name(),
        rendered_ms,
        lite_ms,
        sense_ms,
        cells / n as usize,
        samples / secs / 1e6
    );
    Ok(())
}
