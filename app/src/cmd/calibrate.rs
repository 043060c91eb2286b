//! `heroic calibrate`: the detector statistics the paper states (Sec. "Observation Model"),
//! measured per tier on frames along HEROIC missions, full mode (rendered frames, the
//! rendered detector) beside lite mode (the lite detector), with the paper's value. The
//! measuring is [`heroic_engine::eval::calibrate`]'s; this file parses and prints.

use std::time::Instant;

use anyhow::{bail, Result};
use clap::Args;
use heroic_engine::agent::Method;
use heroic_engine::eval::calibrate_stats::{EtaBins, ETA_BIN_EDGES_PX};
use heroic_engine::eval::{calibrate, CalibrationRun, CalibrationStats};
use heroic_engine::mission::Mode;
use heroic_engine::render::Gpu;
use heroic_engine::scene::Tier;

use super::parse_tier;

/// Arguments of `heroic calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// One tier (default: all six).
    #[arg(long, value_parser = parse_tier)]
    pub tier: Option<Tier>,
    /// Seeds: "a..b" (a to b-1) or "N" (0 to N-1).
    #[arg(long, value_parser = parse_seeds, default_value = "2")]
    pub seeds: SeedRange,
    /// Lite mode only (no rendering).
    #[arg(long)]
    pub lite_only: bool,
    /// Each mission stops here if it has not ended, simulated seconds (both modes).
    #[arg(long, default_value = "240")]
    pub sim_cap_s: f32,
    /// Worker threads for lite missions.
    #[arg(long, default_value = "1")]
    pub threads: usize,
}

/// A half-open seed range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeedRange {
    /// First seed.
    pub start: u64,
    /// One past the last.
    pub end: u64,
}

impl SeedRange {
    /// The seeds in order.
    pub fn seeds(&self) -> Vec<u64> {
        (self.start..self.end).collect()
    }
}

impl std::fmt::Display for SeedRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.start, self.end)
    }
}

/// Parses "a..b" or "N" into a non-empty seed range.
pub fn parse_seeds(s: &str) -> Result<SeedRange, String> {
    let number = |x: &str| {
        x.trim()
            .parse::<u64>()
            .map_err(|_| format!("seeds: '{x}' is not a non-negative integer"))
    };
    let range = match s.split_once("..") {
        Some((a, b)) => SeedRange {
            start: number(a)?,
            end: number(b)?,
        },
        None => SeedRange {
            start: 0,
            end: number(s)?,
        },
    };
    if range.end <= range.start {
        return Err(format!(
            "seeds '{s}': the range is empty (give a..b with a < b, or N > 0)"
        ));
    }
    Ok(range)
}

/// Runs `heroic calibrate`.
pub fn run(args: &CalibrateArgs) -> Result<()> {
    if args.threads == 0 {
        bail!("--threads: 0 is not a thread count (give 1 or more)");
    }
    if args.sim_cap_s.is_nan() || args.sim_cap_s <= 0.0 {
        bail!("--sim-cap-s: give a positive number of simulated seconds");
    }
    let started = Instant::now();
    let gpu = if args.lite_only {
        None
    } else {
        Some(Gpu::headless()?)
    };
    let tiers: Vec<Tier> = args.tier.map_or(Tier::ALL.to_vec(), |t| vec![t]);
    let seeds = args.seeds.seeds();
    let full = gpu
        .as_ref()
        .map_or("full mode skipped (--lite-only)".into(), |g| {
            format!("full mode rendered on {}", g.describe())
        });
    println!(
        "calibration: HEROIC missions, seeds {}, each to its end or {} s simulated; {full}; \
         lite on {} thread(s)",
        args.seeds, args.sim_cap_s, args.threads
    );
    println!(
        "eta: goal-class detection rate of goal objects in view by true (visible) pixel \
         extent; phantoms: goal-class detections drawn on no target; depth error: planar \
         distance of a true detection's depth point to the target's position, from more \
         than 10 m; ray: closest approach of its bearing ray to the vertical axis through \
         the target's position (3D), its ground track to the position (planar)"
    );
    let run = CalibrationRun {
        method: Method::Heroic,
        sim_cap_s: args.sim_cap_s,
        workers: args.threads,
    };
    for tier in tiers {
        let full = match &gpu {
            Some(g) => Some(calibrate(tier, &seeds, Mode::Full, run, Some(g))?),
            None => None,
        };
        let lite = calibrate(tier, &seeds, Mode::Lite, run, None)?;
        print_tier(tier, full.as_ref(), &lite);
    }
    println!("\ntook {:.1} s wall", started.elapsed().as_secs_f64());
    Ok(())
}

/// The paper's value for eta in bin `b` (Sec. "The Scale Law": chance below px_min,
/// reliable above about 30 px).
fn paper_eta(b: usize) -> &'static str {
    match ETA_BIN_EDGES_PX.get(b) {
        Some(lo) if *lo < 20.0 => "chance",
        Some(lo) if *lo < 30.0 => "rising",
        _ => "reliable",
    }
}

fn print_tier(tier: Tier, full: Option<&CalibrationStats>, lite: &CalibrationStats) {
    let col = |f: &dyn Fn(&CalibrationStats) -> String| -> (String, String) {
        (full.map_or("-".into(), f), f(lite))
    };
    println!("\n{tier}");
    let head = col(&|s| {
        format!(
            "{} missions, {} frames, {:.0} s sim, {:.0} s wall",
            s.missions, s.frames, s.sim_s, s.wall_s
        )
    });
    println!("  full: {}\n  lite: {}", head.0, head.1);
    println!(
        "  {:<34} {:>18} {:>18}   paper",
        "statistic", "full", "lite"
    );
    let row = |name: &str, (f, l): (String, String), paper: &str| {
        println!("  {name:<34} {f:>18} {l:>18}   {paper}");
    };
    for b in 0..ETA_BIN_EDGES_PX.len() {
        let name = format!("eta {} px", EtaBins::label(b));
        let cell = |s: &CalibrationStats| match s.eta.rate(b) {
            Some(r) => format!("{r:.2} (n {})", s.eta.in_view[b]),
            None => "- (n 0)".into(),
        };
        row(&name, col(&cell), paper_eta(b));
    }
    row(
        "goal-class phantoms / mission",
        col(&|s| format!("{:.1}", s.phantoms_per_mission())),
        "tens",
    );
    row(
        "goal-class phantoms / sim minute",
        col(&|s| format!("{:.2}", s.phantoms_per_minute())),
        "",
    );
    row(
        "goal detections (true + phantom)",
        col(&|s| format!("{}", s.goal_detections)),
        "",
    );
    let metres =
        |m: Option<f32>, n: usize| m.map_or(format!("- (n {n})"), |m| format!("{m:.1} m (n {n})"));
    row(
        "depth planar error >10 m, median",
        col(&|s| metres(s.median_far_depth_error_m(), s.far_depth_error_m.len())),
        "10-18 m",
    );
    row(
        "  far true detections with no depth",
        col(&|s| format!("{}", s.far_without_depth)),
        "",
    );
    row(
        "ray closest approach 3D, median",
        col(&|s| metres(s.median_ray_axis_m(), s.ray_axis_m.len())),
        "1-2 m",
    );
    row(
        "  to the target's body, median",
        col(&|s| metres(s.median_ray_body_m(), s.ray_body_m.len())),
        "",
    );
    row(
        "ray closest approach planar, median",
        col(&|s| metres(s.median_ray_planar_m(), s.ray_planar_m.len())),
        "1-2 m",
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_ranges_parse_both_forms_and_refuse_empty_ones() {
        assert_eq!(parse_seeds("3"), Ok(SeedRange { start: 0, end: 3 }));
        assert_eq!(
            parse_seeds("1000..1010"),
            Ok(SeedRange {
                start: 1000,
                end: 1010
            })
        );
        assert!(parse_seeds("5..5").is_err());
        assert!(parse_seeds("0").is_err());
        assert!(parse_seeds("a..3").is_err());
        assert!(parse_seeds("-2").is_err());
    }
}
