//! `heroic bench agreement`: HEROIC on the same seeds in lite and in full mode, per tier:
//! successes in each, in both, in either, and lite minus full in percentage points (the
//! paper's Lite is within 8 pp of full on its shared tiers). The episodes run in
//! [`heroic_engine::eval::agreement`]; this file parses and prints.

use std::time::Instant;

use anyhow::{bail, Result};
use clap::Args;
use heroic_engine::agent::Method;
use heroic_engine::eval::{agreement, PAPER_TIERS};
use heroic_engine::render::Gpu;
use heroic_engine::scene::Tier;

use crate::cmd::calibrate::{parse_seeds, SeedRange};
use crate::cmd::parse_tier;

/// Arguments of `heroic bench agreement`.
#[derive(Debug, Args)]
pub struct AgreementBench {
    /// One tier (default: the paper's shared tiers, standard, forest and disaster).
    #[arg(long, value_parser = parse_tier)]
    pub tier: Option<Tier>,
    /// Seeds: "a..b" (a to b-1) or "N" (0 to N-1).
    #[arg(long, value_parser = parse_seeds, default_value = "1000..1010")]
    pub seeds: SeedRange,
    /// Worker threads for the lite episodes (full episodes run one at a time).
    #[arg(long, default_value = "1")]
    pub threads: usize,
}

/// Runs `heroic bench agreement`.
pub fn run(args: &AgreementBench) -> Result<()> {
    if args.threads == 0 {
        bail!("--threads: 0 is not a thread count (give 1 or more)");
    }
    let started = Instant::now();
    let gpu = Gpu::headless()?;
    let tiers: Vec<Tier> = args.tier.map_or(PAPER_TIERS.to_vec(), |t| vec![t]);
    let seeds = args.seeds.seeds();
    println!(
        "agreement: HEROIC, seeds {} ({} a tier), each episode to success or the budget; \
         full mode on {}",
        args.seeds,
        seeds.len(),
        gpu.describe()
    );
    println!(
        "{:<10} | {:>6} {:>6} {:>6} {:>6} | {:>14} | {:>8} {:>8}",
        "tier", "lite", "full", "both", "either", "lite-full (pp)", "lite s", "full s"
    );
    for tier in tiers {
        let a = agreement(tier, &seeds, Method::Heroic, Some(&gpu), args.threads)?;
        println!(
            "{:<10} | {:>6} {:>6} {:>6} {:>6} | {:>+14.1} | {:>8.1} {:>8.1}",
            tier.to_string(),
            a.lite_successes(),
            a.full_successes(),
            a.both(),
            a.either(),
            a.difference_pp(),
            a.lite_wall_s,
            a.full_wall_s
        );
        let show = |v: &[bool]| {
            v.iter()
                .map(|s| if *s { '1' } else { '0' })
                .collect::<String>()
        };
        println!(
            "{:<10}   per seed: lite {}  full {}",
            "",
            show(&a.lite),
            show(&a.full)
        );
    }
    println!("\ntook {:.1} s wall", started.elapsed().as_secs_f64());
    Ok(())
}
