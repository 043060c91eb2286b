//! `heroic bench eval`: the wall time of the paper's two Lite workloads as `heroic eval`
//! runs them (every site built once, every condition on it, every record summarised): the
//! methods' table (standard, forest, disaster x the Lite table's five methods x seeds) and
//! the ablation block (the same tiers x HEROIC's four ablations x seeds). The goal
//! is 60 s each for 300 seeds on a 2-core machine; nothing asserts it.

use std::collections::BTreeSet;
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use anyhow::{bail, Result};
use clap::Args;
use heroic_engine::agent::{Ablation, Method};
use heroic_engine::eval::campaign::{run_plan, Condition, EpisodeRecord, Plan, Shard, Summary};
use heroic_engine::eval::PAPER_TIERS;
use heroic_engine::mission::Mode;

/// Arguments of `heroic bench eval`.
#[derive(Debug, Args)]
pub struct EvalBench {
    /// Seeds per tier (from seed 0).
    #[arg(long, default_value = "300")]
    pub seeds: u64,
    /// Worker threads (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Times one workload: runs it, summarises it; the wall seconds and the episode count.
fn time(conditions: Vec<Condition>, seeds: u64, threads: usize) -> Result<(f64, usize, String)> {
    let plan = Plan {
        tiers: PAPER_TIERS.to_vec(),
        seeds: 0..seeds,
        conditions,
        mode: Mode::Lite,
        shard: Shard::ALL,
        channel: Default::default(),
    };
    let pending: BTreeSet<_> = plan.episodes().into_iter().collect();
    let records = Mutex::new(Vec::<EpisodeRecord>::new());
    let clock = Instant::now();
    run_plan(&plan, &pending, threads, None, &|r| {
        records
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(r);
        Ok(())
    })?;
    let records = records.into_inner().unwrap_or_else(PoisonError::into_inner);
    let summary = Summary::new(&records, &plan.tiers, &plan.conditions);
    Ok((clock.elapsed().as_secs_f64(), records.len(), summary.digest))
}

/// Runs `heroic bench eval`.
pub fn run(args: &EvalBench) -> Result<()> {
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 || args.seeds == 0 {
        bail!("--threads and --seeds must be at least 1");
    }
    let methods: Vec<Condition> = Method::PAPER_LITE
        .into_iter()
        .map(Condition::method)
        .collect();
    let ablations: Vec<Condition> = Ablation::ALL.into_iter().map(Condition::ablated).collect();
    println!("the paper's Lite workloads, {} seeds a tier, on {threads} thread(s) (goal: 60 s each at 300 seeds on 2 cores)", args.seeds);
    println!(
        "{:<44} | {:>8} | {:>8} | {:>8} | digest",
        "workload", "episodes", "wall s", "eps/s"
    );
    for (name, conditions) in [
        ("methods: 3 tiers x 5 methods", methods),
        ("ablation block: 3 tiers x 4 ablations", ablations),
    ] {
        let (wall_s, n, digest) = time(conditions, args.seeds, threads)?;
        println!(
            "{name:<44} | {n:>8} | {wall_s:>8.1} | {:>8.1} | {digest}",
            n as f64 / wall_s.max(1e-9)
        );
    }
    Ok(())
}
