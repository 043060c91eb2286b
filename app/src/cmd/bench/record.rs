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
    /// Robot poses every this many sim seconds (default: the default rates').
    #[arg(long)]
    pub pose_period_s: Option<f32>,
    /// Camera frames every this many sim seconds.
    #[arg(long)]
    pub camera_period_s: Option<f32>,
    /// Belief grids every this many sim seconds.
    #[arg(long)]
    pub belief_period_s: Option<f32>,
    /// Camera frames at the renderer's resolution divided by this (1: full resolution).
    #[arg(long)]
    pub camera_decimation: Option<u32>,
}

impl RecordBench {
    /// The rates timed: the defaults, with any given here instead.
    fn rates(&self) -> Result<Rates> {
        let d = Rates::default();
        let rates = Rates {
            pose_period_s: self.pose_period_s.unwrap_or(d.pose_period_s),
            camera_period_s: self.camera_period_s.unwrap_or(d.camera_period_s),
            belief_period_s: self.belief_period_s.unwrap_or(d.belief_period_s),
            camera_decimation: self.camera_decimation.unwrap_or(d.camera_decimation),
        };
        for (flag, period) in [
            ("--pose-period-s", rates.pose_period_s),
            ("--camera-period-s", rates.camera_period_s),
            ("--belief-period-s", rates.belief_period_s),
        ] {
            if !(period.is_finite() && period > 0.0) {
                anyhow::bail!("{flag} {period}: a positive number of sim seconds");
            }
        }
        if !(1..=16).contains(&rates.camera_decimation) {
            anyhow::bail!(
                "--camera-decimation {}: 1 (full resolution) to 16",
                rates.camera_decimation
            );
        }
        Ok(rates)
    }
}

/// This process's CPU time so far (user + system, every thread), seconds, where Linux's
/// `/proc/self/stat` says (in clock ticks, taken as the usual 100 per second); `None`
/// elsewhere.
fn cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name's closing parenthesis: state is the first, utime
    // and stime the 12th and 13th.
    let mut rest = stat.rsplit_once(')')?.1.split_whitespace();
    let utime: f64 = rest.nth(11)?.parse().ok()?;
    let stime: f64 = rest.next()?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// One mission's wall time and CPU time (all threads; 0 where unknown), seconds, and the
/// bytes its recording wrote.
fn one(
    b: &RecordBench,
    seed: u64,
    mode: Mode,
    budget_s: f32,
    gpu: Option<&Gpu>,
    sinks: Option<&[String]>,
) -> Result<(f64, f64, u64)> {
    let tier = b.tier;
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
    let cpu_started = cpu_s();
    let mut mission = Mission::new(scene, config, mode, gpu)?;
    let mut recorders = open_all(&paths, None, &mission, b.rates()?)?;
    let mut events = Vec::new();
    while !mission.done() {
        mission.step(&mut events)?;
        recorders.record(&mission, &events);
    }
    recorders.finish(&mission, &events);
    let wall = started.elapsed().as_secs_f64();
    let cpu = cpu_s()
        .zip(cpu_started)
        .map_or(0.0, |(now, then)| now - then);
    if let Some(f) = recorders.take_failures().first() {
        anyhow::bail!("recording failed: {f}");
    }
    let mut bytes = 0;
    for p in recorders.paths() {
        bytes += std::fs::metadata(&p).map_or(0, |m| m.len());
        let _ = std::fs::remove_file(&p);
    }
    // Empty now (the .events beside each file are among the paths): leave no folder behind.
    let _ = std::fs::remove_dir(&dir);
    Ok((wall, cpu, bytes))
}

/// What the two arms measured: mean seconds plain and recorded, the median of the
/// per-seed overheads (recorded / plain - 1: robust to a mission that ran slow in both arms
/// or in one), and mean bytes written.
struct Arms {
    plain_s: f64,
    recorded_s: f64,
    /// CPU seconds, plain and recorded (0 where unknown).
    plain_cpu_s: f64,
    recorded_cpu_s: f64,
    median_overhead: f64,
    bytes: f64,
}

/// Plain and recorded arms, alternating, over `missions` seeds.
fn arms(
    b: &RecordBench,
    mode: Mode,
    budget_s: f32,
    missions: u64,
    gpu: Option<&Gpu>,
) -> Result<Arms> {
    let (mut plain, mut recorded, mut bytes) = (0.0, 0.0, 0.0);
    let (mut plain_cpu, mut recorded_cpu) = (0.0, 0.0);
    let mut overheads = Vec::new();
    for seed in 0..missions {
        let (p, p_cpu, _) = one(b, seed, mode, budget_s, gpu, None)?;
        let (r, r_cpu, written) = one(b, seed, mode, budget_s, gpu, Some(&b.sinks))?;
        plain += p;
        recorded += r;
        plain_cpu += p_cpu;
        recorded_cpu += r_cpu;
        bytes += written as f64;
        overheads.push(r / p - 1.0);
    }
    overheads.sort_by(f64::total_cmp);
    let k = overheads.len();
    let median_overhead = match k {
        0 => 0.0,
        _ if k % 2 == 1 => overheads[k / 2],
        _ => 0.5 * (overheads[k / 2 - 1] + overheads[k / 2]),
    };
    let n = missions.max(1) as f64;
    Ok(Arms {
        plain_s: plain / n,
        recorded_s: recorded / n,
        plain_cpu_s: plain_cpu / n,
        recorded_cpu_s: recorded_cpu / n,
        median_overhead,
        bytes: bytes / n,
    })
}

/// Runs the benchmark and prints its table.
pub fn run(b: &RecordBench) -> Result<()> {
    for ext in &b.sinks {
        heroic_engine::record::check_path(&PathBuf::from(format!("m.{ext}")))?;
    }
    let r = b.rates()?;
    println!(
        "recording cost, {} tier, sinks {} (+ .events beside); poses every {} s, camera every {} s at 1/{} resolution, beliefs every {} s",
        b.tier,
        b.sinks.join("+"),
        r.pose_period_s,
        r.camera_period_s,
        r.camera_decimation,
        r.belief_period_s
    );
    println!(
        "| mode | budget | missions | plain s | recorded s | overhead (means) | overhead (median of seeds) | CPU s plain / recorded | CPU overhead | MiB per mission |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let row = |mode: &str, budget: f32, n: u64, a: Arms| {
        println!(
            "| {mode} | {budget:.0} s | {n} | {:.2} | {:.2} | {:+.1}% | {:+.1}% | {:.2} / {:.2} | {} | {:.1} |",
            a.plain_s,
            a.recorded_s,
            100.0 * (a.recorded_s / a.plain_s - 1.0),
            100.0 * a.median_overhead,
            a.plain_cpu_s,
            a.recorded_cpu_s,
            if a.plain_cpu_s > 0.0 {
                format!("{:+.1}%", 100.0 * (a.recorded_cpu_s / a.plain_cpu_s - 1.0))
            } else {
                "-".into()
            },
            a.bytes / 1048576.0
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
