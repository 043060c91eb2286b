//! `heroic gui`: the operator console on a live mission (and `heroic` with no arguments,
//! where there is a display).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use heroic_console::{run_window, FrameSummary, MissionSpec, SimOptions, WindowOptions};
use heroic_engine::agent::Method;
use heroic_engine::scene::Tier;

use super::{parse_seed, parse_tier};

fn parse_method(s: &str) -> Result<Method, String> {
    s.parse()
}

pub(super) fn parse_speed(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(x) if (1.0..=50.0).contains(&x) => Ok(x),
        _ => Err(format!(
            "the speed must be a number from 1 to 50, got '{s}'"
        )),
    }
}

pub(super) fn parse_seconds(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("expected a positive number of seconds, got '{s}'")),
    }
}

/// Arguments of `heroic gui`.
#[derive(Debug, Args)]
pub struct GuiArgs {
    /// Tier: standard, forest, disaster, warehouse, hiker, farm.
    #[arg(long, value_parser = parse_tier, default_value = "disaster")]
    pub tier: Tier,
    /// Generator seed.
    #[arg(long, value_parser = parse_seed, allow_hyphen_values = true, default_value = "7")]
    pub seed: u64,
    /// Method: heroic, vlfm, frontier, lawnmower, random, semgraph.
    #[arg(long, value_parser = parse_method, default_value = "heroic")]
    pub method: Method,
    /// Sim seconds per wall second, 1 to 50.
    #[arg(long, value_parser = parse_speed, default_value = "10")]
    pub speed: f32,
    /// Start paused.
    #[arg(long)]
    pub paused: bool,
    /// Close the window after this many seconds (smoke tests, benchmarks).
    #[arg(long, value_parser = parse_seconds, value_name = "S", allow_hyphen_values = true)]
    pub exit_after: Option<f32>,
    /// Write a PNG screenshot of the window just before it closes (needs --exit-after).
    #[arg(long, value_name = "FILE", requires = "exit_after")]
    pub screenshot: Option<PathBuf>,
    /// Print a frame-time line every five seconds and a summary at the end.
    #[arg(long)]
    pub frame_log: bool,
    /// Open an empty window instead (the baseline for `heroic bench console`).
    #[arg(long, hide = true)]
    pub empty: bool,
    /// Print the final frame-time summary as one JSON line.
    #[arg(long, hide = true)]
    pub summary_json: bool,
}

impl Default for GuiArgs {
    fn default() -> Self {
        Self {
            tier: Tier::Disaster,
            seed: 7,
            method: Method::Heroic,
            speed: 10.0,
            paused: false,
            exit_after: None,
            screenshot: None,
            frame_log: false,
            empty: false,
            summary_json: false,
        }
    }
}

/// Runs `heroic gui`.
pub fn run(args: &GuiArgs) -> Result<()> {
    let summary = run_window(WindowOptions {
        spec: MissionSpec {
            tier: args.tier,
            seed: args.seed,
            method: args.method,
        },
        sim: SimOptions {
            playing: !args.paused,
            speed: args.speed,
        },
        exit_after_s: args.exit_after,
        screenshot: args.screenshot.clone(),
        frame_log: args.frame_log,
        empty: args.empty,
        ..WindowOptions::default()
    })?;
    if args.frame_log {
        eprintln!("console: overall {summary}");
    }
    if args.summary_json {
        println!("{}", summary_json(&summary));
    }
    if let Some(path) = &args.screenshot {
        eprintln!("console: screenshot written to {}", path.display());
    }
    Ok(())
}

fn summary_json(s: &FrameSummary) -> serde_json::Value {
    serde_json::json!({
        "frames": s.frames,
        "fps": s.fps,
        "mean_interval_ms": s.mean_interval_ms,
        "p95_interval_ms": s.p95_interval_ms,
        "mean_work_ms": s.mean_work_ms,
        "p95_work_ms": s.p95_work_ms,
    })
}

/// Whether this process can open a window.
pub fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}
