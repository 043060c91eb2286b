//! `heroic soak`: episodes across the tiers under a grid of channel fault levels
//! ([`heroic_engine::eval::soak`]), on every core; prints the table and the lines
//! `panics: N`, `hung: N` and `incomplete: N`, and writes `DIR/soak.jsonl` (one line per
//! episode, as it ends), `DIR/soak.md` and the degradation curves `DIR/soak-drop.png` and
//! `DIR/soak-delay.png`. Exits non-zero when any count is not zero.

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use heroic_engine::agent::Method;
use heroic_engine::eval::campaign::Provenance;
use heroic_engine::eval::soak::{run_soak, write_curves, FaultLevel, SoakPlan, SoakReport};
use heroic_engine::mission::file::ModeName;
use heroic_engine::mission::Mode;
use heroic_engine::render::Gpu;
use heroic_engine::scene::Tier;

use super::progress::Progress;

/// Arguments of `heroic soak`.
#[derive(Debug, Args)]
pub struct SoakArgs {
    /// At least this many episodes (rounded up to whole seeds: tiers x fault levels each).
    #[arg(long, default_value = "1000")]
    pub episodes: u64,
    /// A mission file (TOML, docs/MISSION.md): its tier, method and mode (the soak sets
    /// the faults); flags given as well override it.
    #[arg(long, value_name = "FILE")]
    pub mission: Option<PathBuf>,
    /// Tiers, comma separated, or "all" (the default, unless a mission file names one).
    #[arg(long)]
    pub tiers: Option<String>,
    /// The method (default heroic).
    #[arg(long, value_parser = |s: &str| s.parse::<Method>())]
    pub method: Option<Method>,
    /// The first seed (seeds at and above 5000 were never looked at while tuning).
    #[arg(long, default_value = "5000")]
    pub first_seed: u64,
    /// Full mode: rendered frames (one episode at a time; give a smaller --episodes).
    #[arg(long, conflicts_with = "lite")]
    pub full: bool,
    /// Lite mode (the default; overrides a mission file's `mode = "full"`).
    #[arg(long)]
    pub lite: bool,
    /// Worker threads (default: every core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// An episode still running after this many wall seconds counts as hung.
    #[arg(long, default_value = "300")]
    pub hang_after: f64,
    /// The output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// The commit this binary was built from (app/build.rs).
const COMMIT: &str = env!("HEROIC_GIT_COMMIT");

fn tiers(text: &str) -> Result<Vec<Tier>> {
    if text.trim() == "all" {
        return Ok(Tier::ALL.to_vec());
    }
    text.split(',')
        .map(|t| {
            t.trim()
                .parse::<Tier>()
                .map_err(|e| anyhow::anyhow!("--tiers: {e}"))
        })
        .collect()
}

/// Runs `heroic soak`.
pub fn run(args: &SoakArgs) -> Result<()> {
    if !(args.hang_after.is_finite() && args.hang_after > 0.0 && args.hang_after <= 1e6) {
        bail!(
            "--hang-after {}: give seconds from 0 to 1,000,000",
            args.hang_after
        );
    }
    if args.episodes > 10_000_000 {
        bail!("--episodes {}: at most 10,000,000", args.episodes);
    }
    let file = super::mission_file(args.mission.as_deref())?;
    let file = file.as_ref();
    if let Some(f) = file.filter(|f| !f.faults.is_empty()) {
        eprintln!(
            "note: {}'s [faults] are replaced by the soak's grid",
            f.path.display()
        );
    }
    let tiers = match (&args.tiers, file.and_then(|f| f.tier)) {
        (Some(text), _) => tiers(text)?,
        (None, Some(tier)) => vec![tier],
        (None, None) => Tier::ALL.to_vec(),
    };
    let method = args
        .method
        .or(file.and_then(|f| f.method))
        .unwrap_or(Method::Heroic);
    let full = args.full || !args.lite && file.and_then(|f| f.mode) == Some(ModeName::Full);
    let levels = FaultLevel::grid();
    let per_tier = SoakPlan::seeds_for(args.episodes, tiers.len(), levels.len());
    let Some(last_seed) = args.first_seed.checked_add(per_tier) else {
        bail!(
            "--first-seed {}: the seeds would run past the largest seed",
            args.first_seed
        );
    };
    let plan = SoakPlan {
        seeds: args.first_seed..last_seed,
        tiers,
        levels,
        method,
        mode: if full { Mode::Full } else { Mode::Lite },
        hang_after_s: args.hang_after,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let jsonl_path = args.out.join("soak.jsonl");
    let mut jsonl = std::fs::File::create(&jsonl_path)
        .with_context(|| format!("cannot write {}", jsonl_path.display()))?;
    let gpu = if full {
        Some(Gpu::headless().context("full mode needs a GPU (or Mesa lavapipe)")?)
    } else {
        None
    };
    let workers = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let total = plan.jobs().len();
    eprintln!(
        "{total} episodes: {} tiers x seeds {}..{} x {} fault levels, {}, {} mode, {workers} threads",
        plan.tiers.len(),
        plan.seeds.start,
        plan.seeds.end,
        plan.levels.len(),
        plan.method,
        if full { "full" } else { "lite" },
    );
    let progress = Progress::new(total);
    let clock = Instant::now();
    let mut write_error = None;
    let records = run_soak(&plan, workers, gpu, &mut |r| {
        progress.tick();
        let line = serde_json::to_string(r).unwrap_or_default();
        if let Err(e) = writeln!(jsonl, "{line}").and_then(|()| jsonl.flush()) {
            write_error.get_or_insert(e);
        }
    });
    progress.finish();
    if let Some(e) = write_error {
        bail!("cannot write {}: {e}", jsonl_path.display());
    }
    let wall_s = clock.elapsed().as_secs_f64();
    let report = SoakReport::new(&plan, &records);
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let provenance = Provenance::here(COMMIT, command, format!("{total} episodes"));
    let curves = write_curves(&plan, &records, &args.out)?;
    let from_file = file.map_or(String::new(), |f| {
        format!(" Mission file: {}.", f.path.display())
    });
    let md = format!(
        "# Soak: {} episodes, {} mode\n\n`{}` at commit {}, {}; seeds {}..{} of {} ({} s wall).{from_file}\n\n{}\n```\n{}\n```\n",
        report.episodes,
        if full { "full" } else { "lite" },
        provenance.command,
        provenance.commit,
        provenance.machine,
        plan.seeds.start,
        plan.seeds.end,
        plan.tiers.iter().map(|t| t.name()).collect::<Vec<_>>().join(", "),
        wall_s.round(),
        report.markdown(),
        report.counts()
    );
    std::fs::write(args.out.join("soak.md"), &md)
        .with_context(|| format!("cannot write {}", args.out.join("soak.md").display()))?;
    if let Some(f) = file {
        println!("mission file: {}", f.path.display());
    }
    println!("{}", report.markdown());
    for path in &curves {
        println!("wrote {}", path.display());
    }
    println!(
        "{} episodes in {wall_s:.0} s ({:.1}/s)",
        report.episodes,
        report.episodes as f64 / wall_s.max(1e-9)
    );
    println!("{}", report.counts());
    if !report.clean() {
        bail!(
            "the soak found {} panics, {} hung and {} incomplete episodes (see {})",
            report.panics,
            report.hung,
            report.incomplete,
            jsonl_path.display()
        );
    }
    Ok(())
}
