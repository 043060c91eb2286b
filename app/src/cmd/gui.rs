//! `heroic gui`: the operator console on a live mission (and `heroic` with no arguments,
//! where there is a display).

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use heroic_console::{run_window, FrameSummary, MissionSpec, SimOptions, WindowOptions};
use heroic_engine::agent::Method;
use heroic_engine::scene::Tier;

use heroic_engine::protocol::ChannelConfig;

use super::{mission_file, parse_seed, parse_tier};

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

fn parse_sample_seconds(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(x) if x.is_finite() && (0.1..=3600.0).contains(&x) => Ok(x),
        _ => Err(format!("expected seconds from 0.1 to 3600, got '{s}'")),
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
    /// A mission file (TOML, docs/MISSION.md): its tier, seed, method and faults; flags
    /// given as well override it.
    #[arg(long, value_name = "FILE")]
    pub mission: Option<PathBuf>,
    /// Tier: standard, forest, disaster, warehouse, hiker, farm (default disaster).
    #[arg(long, value_parser = parse_tier)]
    pub tier: Option<Tier>,
    /// Generator seed (default 7).
    #[arg(long, value_parser = parse_seed, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Method: heroic, vlfm, frontier, lawnmower, random, semgraph (default heroic).
    #[arg(long, value_parser = parse_method)]
    pub method: Option<Method>,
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
    /// When a mission ends, start the next seed (long runs); each ended mission's log is
    /// audited and the result printed to stderr.
    #[arg(long)]
    pub cycle: bool,
    /// Print the process's resident memory as a JSON line every S wall seconds (stdout).
    #[arg(long, value_name = "S", value_parser = parse_sample_seconds)]
    pub memory_log: Option<f32>,
    /// Channel faults.
    #[command(flatten)]
    pub faults: super::faults::FaultArgs,
    /// Record each mission to PATH (.rrd, .mcap or .events; an .rrd or .mcap gets its
    /// .events beside it; the second mission's files get "-2", and so on). May repeat.
    /// The top bar's Record button starts one without this.
    #[arg(long = "record", value_name = "PATH")]
    pub record: Vec<PathBuf>,
    /// The planner.
    #[command(flatten)]
    pub planner: super::planner::PlannerArgs,
}

impl Default for GuiArgs {
    fn default() -> Self {
        Self {
            mission: None,
            tier: None,
            seed: None,
            method: None,
            speed: 10.0,
            paused: false,
            exit_after: None,
            screenshot: None,
            frame_log: false,
            empty: false,
            summary_json: false,
            cycle: false,
            memory_log: None,
            faults: Default::default(),
            record: Vec::new(),
            planner: Default::default(),
        }
    }
}

/// Runs `heroic gui`.
pub fn run(args: &GuiArgs) -> Result<()> {
    let file = mission_file(args.mission.as_deref())?;
    let file = file.as_ref();
    if let Some(f) = file {
        eprintln!("console: mission file {}", f.path.display());
        if f.scene.is_some() || !f.ablations.is_empty() || !f.say.is_empty() {
            eprintln!(
                "note: the console runs generated tiers without ablations; {}'s scene, ablations and [[say]] are not used here (heroic run uses them)",
                f.path.display()
            );
        }
    }
    let mut channel = ChannelConfig::default();
    if let Some(f) = file {
        f.faults.apply(&mut channel);
    }
    args.faults.apply(&mut channel)?;
    for path in &args.record {
        heroic_engine::record::check_path(path).map_err(|e| anyhow::anyhow!("--record: {e}"))?;
    }
    if let Some(every_s) = args.memory_log {
        spawn_memory_log(every_s);
    }
    let planner = args.planner.config()?;
    if !args.planner.verifier()?.is_calibrated() {
        bail!("--verifier openai: the console does not attach a vision verifier to its live missions (use heroic run; a recording made so replays in the console)");
    }
    let planner_model = super::planner::open_shared(&planner)?;
    if let Some(m) = &planner_model {
        let info = m.0.info();
        eprintln!("console: planner {}/{}", info.backend, info.model);
    }
    let summary = run_window(WindowOptions {
        spec: MissionSpec {
            tier: args
                .tier
                .or(file.and_then(|f| f.tier))
                .unwrap_or(Tier::Disaster),
            seed: args.seed.or(file.and_then(|f| f.seed)).unwrap_or(7),
            method: args
                .method
                .or(file.and_then(|f| f.method))
                .unwrap_or(Method::Heroic),
        },
        sim: SimOptions {
            playing: !args.paused,
            speed: args.speed,
            channel,
            cycle: args.cycle,
            record: args.record.clone(),
            planner,
            planner_model,
            model_cue_prior: args.planner.cue_prior == super::planner::CuePriorSource::Model,
            ..SimOptions::default()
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

/// This process's resident memory, KiB (Linux: /proc/self/statm; `None` elsewhere).
pub fn resident_kib() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4)
}

/// A thread printing `{"wall_s": .., "rss_kib": ..}` every `every_s` seconds.
fn spawn_memory_log(every_s: f32) {
    let started = std::time::Instant::now();
    let _ = std::thread::Builder::new()
        .name("heroic-memory-log".into())
        .spawn(move || loop {
            std::thread::sleep(std::time::Duration::from_secs_f32(every_s));
            if let Some(kib) = resident_kib() {
                use std::io::Write as _;
                let line = serde_json::json!({
                    "wall_s": started.elapsed().as_secs_f64(),
                    "rss_kib": kib,
                });
                let mut out = std::io::stdout().lock();
                let _ = writeln!(out, "{line}").and_then(|()| out.flush());
            }
        });
}

/// `heroic replay --gui`: the console on a recorded mission, fed its recorded inputs, with
/// a timeline to scrub and, with `--fork`, the what-if branch beside it.
pub fn open_replay(
    log: heroic_engine::replay::EventsLog,
    fork: Option<heroic_engine::replay::ForkPlan>,
    record: Vec<PathBuf>,
) -> Result<()> {
    for path in &record {
        heroic_engine::record::check_path(path).map_err(|e| anyhow::anyhow!("--record: {e}"))?;
    }
    let mut commands = Vec::new();
    if let Some(plan) = fork {
        commands.push(heroic_console::SimCommand::Fork {
            at_s: plan.after_step as f32 * log.header.config.dt_s,
            text: plan.text,
        });
    }
    run_window(WindowOptions {
        sim: SimOptions {
            replay: Some(std::sync::Arc::new(log)),
            record,
            ..SimOptions::default()
        },
        commands,
        ..WindowOptions::default()
    })?;
    Ok(())
}

/// Whether this process can open a window.
pub fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}
