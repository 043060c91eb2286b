//! `heroic bench mission`: full-mode real-time factor and HEROIC's lite episodes per second
//! per tier, and the paper's Lite table workload (or all six tiers) with its event-log
//! digest: per tier and method, co-arrival success beside the team's own claim (declared
//! successes, false [MISSION COMPLETE] messages, identified targets). The episodes run in
//! [`heroic_engine::eval`]; this file parses and prints.

use std::time::Instant;

use anyhow::Result;
use clap::Args;
use heroic_engine::agent::Method;
use heroic_engine::eval::{lite_episodes, LiteTable};
use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::render::Gpu;
use heroic_engine::scene::{Scene, Tier};

/// Arguments of `heroic bench mission`.
#[derive(Debug, Args)]
pub struct MissionBench {
    /// Lite episodes (seeds) per tier.
    #[arg(long, default_value = "20")]
    pub lite_seeds: u64,
    /// The table's first seed: seeds first..first + lite-seeds (1000 and up were never
    /// tuned on).
    #[arg(long, default_value_t = 0)]
    pub first_seed: u64,
    /// Simulated seconds of the full-mode mission per tier (0 skips full mode).
    #[arg(long, default_value = "120")]
    pub full_s: f32,
    /// Also run the Lite table's digest workload (its three tiers x HEROIC, lawnmower,
    /// random).
    #[arg(long)]
    pub table: bool,
    /// Run only the Lite table workload (no per-tier section, no GPU).
    #[arg(long)]
    pub table_only: bool,
    /// Run the Lite table workload over all six tiers, not only the paper's three (its
    /// digest is then another number).
    #[arg(long)]
    pub all_tiers: bool,
    /// Also hash every table episode's event log and print one digest of them all (a
    /// check that a change left every episode as it was; about 2% of the table's time).
    #[arg(long)]
    pub digest: bool,
    /// Worker threads for the lite episodes (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Runs `heroic bench mission`.
pub fn run(args: &MissionBench) -> Result<()> {
    let workers = match args.threads {
        Some(0) => anyhow::bail!("--threads: 0 is not a thread count (give 1 or more)"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if args.table_only {
        println!("lite episodes run on {workers} threads, one episode per thread at a time");
        return lite_table(args, workers);
    }
    // Full mode needs an adapter; lite mode (and `--full-s 0`) none.
    let gpu = if args.full_s > 0.0 {
        Some(Gpu::headless()?)
    } else {
        None
    };
    let full = match &gpu {
        Some(gpu) => format!(
            "full mode {} s simulated per tier (renderer + rendered detector on {})",
            args.full_s,
            gpu.describe()
        ),
        None => "full mode skipped (--full-s 0)".to_string(),
    };
    println!(
        "mission benchmark: {full}; lite mode {} episodes per tier (each to success or the budget)\n",
        args.lite_seeds
    );
    println!("lite episodes run on {workers} threads, one episode per thread at a time\n");
    println!(
        "{:<10} | {:>14} | {:>14} {:>12} | {:>28}",
        "tier", "full RTF (x)", "lite ep/s", "lite success", "lite ms/ep: setup phys sense agent"
    );
    let mut total_lite = 0.0;
    for tier in Tier::ALL {
        total_lite += tier_row(args, tier, gpu.as_ref(), workers)?;
    }
    println!(
        "\nlite, HEROIC: {:.1} episodes/s over the six tiers",
        (6 * args.lite_seeds) as f64 / total_lite,
    );
    if args.table {
        lite_table(args, workers)?;
    }
    Ok(())
}

/// The full-mode real-time factor of `args.full_s` simulated seconds on `tier`'s seed 0
/// ("skipped" without a GPU).
fn full_rtf(args: &MissionBench, tier: Tier, gpu: Option<&Gpu>) -> Result<String> {
    let Some(gpu) = gpu else {
        return Ok("skipped".to_string());
    };
    let config = MissionConfig {
        budget_s: args.full_s,
        ..MissionConfig::default()
    };
    let mut full = Mission::new(Scene::generate(tier, 0)?, config, Mode::Full, Some(gpu))?;
    let t = Instant::now();
    let mut events = Vec::new();
    while !full.done() {
        full.step(&mut events)?;
    }
    Ok(format!(
        "{:.1}",
        f64::from(full.t_s()) / t.elapsed().as_secs_f64()
    ))
}

/// Prints `tier`'s row: the full-mode real-time factor, then HEROIC's lite episodes;
/// returns the lite episodes' wall seconds.
fn tier_row(args: &MissionBench, tier: Tier, gpu: Option<&Gpu>, workers: usize) -> Result<f64> {
    let rtf = full_rtf(args, tier, gpu)?;
    let t = Instant::now();
    let episodes = lite_episodes(tier, Method::Heroic, args.lite_seeds, workers)?;
    let wins = episodes.successes.iter().filter(|s| **s).count();
    let secs = t.elapsed().as_secs_f64();
    let eps = args.lite_seeds as f64 / secs;
    let ms = |s: f64| 1e3 * s / args.lite_seeds.max(1) as f64;
    let times = episodes.times;
    println!(
        "{:<10} | {:>14} | {:>14.1} {:>9}/{} | {:>10.1} {:>5.1} {:>5.1} {:>5.1}",
        tier.name(),
        rtf,
        eps,
        wins,
        args.lite_seeds,
        ms(times.setup_s),
        ms(times.physics_s),
        ms(times.sensing_s),
        ms(times.agents_s),
    );
    Ok(secs)
}

/// Runs and prints the paper's Lite table workload: its three shared tiers (all six with
/// `--all-tiers`) x HEROIC, lawnmower and random ([`LiteTable::paper`]: the digest
/// workload, kept as it was when the other baselines came), `--lite-seeds` paired episodes
/// per cell, and the time 300
/// per cell (4,500 in all) would take at that rate ([`LiteTable`]). With `--digest`, also
/// one hash of every episode's event log.
fn lite_table(args: &MissionBench, workers: usize) -> Result<()> {
    let (seeds, digest) = (args.lite_seeds, args.digest);
    let mut workload = if args.all_tiers {
        LiteTable::all_tiers(seeds, digest)
    } else {
        LiteTable::paper(seeds, digest)
    };
    workload.first_seed = args.first_seed;
    println!(
        "\nthe Lite table's workload: {} x {} methods, {seeds} seeds per cell (from seed {})\n",
        workload
            .tiers
            .iter()
            .map(|t| t.name())
            .collect::<Vec<_>>()
            .join(", "),
        workload.methods.len(),
        workload.first_seed
    );
    let table = workload.run(workers)?;
    println!(
        "{:<10} {:<10} | {:>9} {:>9} | {:>13} {:>10} {:>15} | {:>28}",
        "tier",
        "method",
        "ms/ep",
        "success",
        "declared",
        "identified",
        "false/MC",
        "ms/ep: setup phys sense agent"
    );
    for (t, tier) in workload.tiers.iter().enumerate() {
        for (m, method) in workload.methods.iter().enumerate() {
            let cell = table.cell(t, m);
            let ms = |s: f64| 1e3 * s / cell.episodes.max(1) as f64;
            println!(
                "{:<10} {:<10} | {:>9.1} {:>5}/{:<3} | {:>5} {:>7} {:>10} {:>4}/{:<4} {:>5} | {:>13.1} {:>5.1} {:>5.1} {:>5.1}",
                tier.name(),
                method.name(),
                ms(cell.thread_s),
                cell.successes,
                seeds,
                cell.declared,
                percent(cell.declared_share()),
                cell.identified,
                cell.false_declarations,
                cell.mission_complete_messages,
                percent(cell.false_share()),
                ms(cell.times.setup_s),
                ms(cell.times.physics_s),
                ms(cell.times.sensing_s),
                ms(cell.times.agents_s),
            );
        }
    }
    println!(
        "\nsuccess: co-arrival (the paper's metric); declared: successes in which by T* gate (iv) held at a true target or a [MISSION COMPLETE] named one (and their share of the successes); identified: episodes with an arrival-gate pass at a true target by T* (or the end); false/MC: [MISSION COMPLETE] messages naming no true target, of all sent (and that share); naming a target: within 5 m of it, or of a building target's footprint (docs/OUTCOME.md)"
    );
    let episodes = table.runs.len();
    let wall_s = table.wall_s;
    let rate = episodes as f64 / wall_s;
    println!(
        "ms/ep: one thread's time per episode; sites (scene and world, one per tier and seed, shared by the methods): {:.1} ms each",
        1e3 * table.mean_site_s()
    );
    println!(
        "{episodes} episodes in {wall_s:.1} s, {rate:.1} episodes/s on {workers} threads: the paper's Lite table (3 tiers x 5 methods x 300 seeds = 4,500 episodes) would take {:.0} s at this rate (goal: 60 s)",
        4500.0 / rate
    );
    if let Some(digest) = table.digest {
        println!(
            "event logs: digest {digest:016x} (FNV-1a over every episode's log hash, in tier, seed, method order: the same for any thread count)"
        );
    }
    Ok(())
}

/// A share as a whole percentage in parentheses, "(-)" for none.
fn percent(share: Option<f64>) -> String {
    share.map_or("(-)".to_string(), |s| format!("({:.0}%)", 100.0 * s))
}
