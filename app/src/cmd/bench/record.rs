//! `heroic bench record`: what recording at the default rates costs, as mission wall time
//! with and without the sinks, run back to back on the same seeds (lite: several seeds of
//! one tier; full: a shorter budget, each mission rendered on the same device). Prints the
//! overhead and the files' size per sink set.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::record::{open_all, Rates};
use heroic_engine::render::Gpu;
use heroic_engine::scene::{Scene, Tier};

use crate::cmd::parse_tier;

/// Arguments of `heroic bench record`.
#[derive(Debug, Args)]
pub struct RecordBench {
    /// The tier.
    #[arg(long, value_parser = parse_tier, default_value = "disaster")]
    pub tier: Tier,
    /// Lite missions per arm (seeds 0..N, each run plain and recorded, alternating).
    #[arg(long, default_value = "6")]
    pub lite_missions: u64,
    /// Sim seconds of the full-mode missions (0: skip full mode).
    #[arg(long, default_value = "120")]
    pub full_budget_s: f32,
    /// Full-mode missions per arm.
    #[arg(long, default_value = "1")]
    pub full_missions: u64,
    /// Sinks to time: a comma list of extensions (rrd, mcap, events).
    #[arg(long, default_value = "rrd", value_delimiter = ',')]
    pub sinks: Vec<String>,
}

/// One mission's wall time, seconds, and the bytes its recording wrote.
fn one(
    tier: Tier,
    seed: u64,
    mode: Mode,
    budget_s: f32,
    gpu: Option<&Gpu>,
    sinks: Option<&[String]>,
) -> Result<(f64, u64)> {
    let scene = Scene::generate(tier, seed)?;
    let config = MissionConfig {
        budget_s,
        ..MissionConfig::default()
    };
    let dir = std::env::temp_dir().join(format!("heroic-bench-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).context("temp dir")?;
    let paths: Vec<PathBuf> = sinks
        .unwrap_or_default()
        .iter()
        .map(|ext| dir.join(format!("m.{ext}")))
        .collect();
    let started = Instant::now();
    let mut mission = Mission::new(scene, config, mode, gpu)?;
    let mut recorders = open_all(&paths, None, &mission, Rates::default())?;
    let mut events = Vec::new();
    while !mission.done() {
        mission.step(&mut events)?;
        recorders.record(&mission, &events);
    }
    recorders.finish(&mission, &events);
    let wall = started.elapsed().as_secs_f64();
    if let Some(f) = recorders.take_failures().first() {
        anyhow::bail!("recording failed: {f}");
    }
    let mut bytes = 0;
    for p in recorders.paths() {
        bytes += std::fs::metadata(&p).map_or(0, |m| m.len());
        let _ = std::fs::remove_file(&p);
    }
    Ok((wall, bytes))
}

/// Plain and recorded arms, alternating, over `missions` seeds: mean seconds each and mean
/// bytes.
fn arms(
    b: &RecordBench,
    mode: Mode,
    budget_s: f32,
    missions: u64,
    gpu: Option<&Gpu>,
) -> Result<(f64, f64, f64)> {
    let (mut plain, mut recorded, mut bytes) = (0.0, 0.0, 0.0);
    for seed in 0..missions {
        plain += one(b.tier, seed, mode, budget_s, gpu, None)?.0;
        let (wall, written) = one(b.tier, seed, mode, budget_s, gpu, Some(&b.sinks))?;
        recorded += wall;
        bytes += written as f64;
    }
    let n = missions.max(1) as f64;
    Ok((plain / n, recorded / n, bytes / n))
}

/// Runs the benchmark and prints its table.
pub fn run(b: &RecordBench) -> Result<()> {
    for ext in &b.sinks {
        heroic_engine::record::check_path(&PathBuf::from(format!("m.{ext}")))?;
    }
    println!(
        "recording cost, {} tier, sinks {} (+ .events beside), default rates",
        b.tier,
        b.sinks.join("+")
    );
    println!("| mode | budget | missions | plain s | recorded s | overhead | MiB per mission |");
    println!("|---|---|---|---|---|---|---|");
    let row = |mode: &str, budget: f32, n: u64, (p, r, bytes): (f64, f64, f64)| {
        println!(
            "| {mode} | {budget:.0} s | {n} | {p:.2} | {r:.2} | {:+.1}% | {:.1} |",
            100.0 * (r / p - 1.0),
            bytes / 1048576.0
        );
    };
    if b.lite_missions > 0 {
        let budget = MissionConfig::default().budget_s;
        row(
            "lite",
            budget,
            b.lite_missions,
            arms(b, Mode::Lite, budget, b.lite_missions, None)?,
        );
    }
    if b.full_budget_s > 0.0 && b.full_missions > 0 {
        let gpu = Gpu::headless()?;
        let measured = arms(b, Mode::Full, b.full_budget_s, b.full_missions, Some(&gpu))?;
        row("full", b.full_budget_s, b.full_missions, measured);
        println!("full mode on {}", gpu.describe());
    }
    Ok(())
}
