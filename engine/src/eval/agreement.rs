//! Lite-vs-full agreement (issue 15, Sec. 5): one method on the same seeds of a tier in
//! lite mode and in full mode, each episode to its end, and how often the two modes agree.
//! The paper's Lite reproduces full-stack HEROIC success within 8 pp on its shared tiers.

use std::time::Instant;

use super::pool::run_queued;
use crate::agent::Method;
use crate::error::Result;
use crate::mission::{Mission, MissionConfig, Mode};
use crate::perception::Gpu;
use crate::scene::{Scene, Tier};

/// Each seed's success in both modes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Agreement {
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// Lite-mode success per seed.
    pub lite: Vec<bool>,
    /// Full-mode success per seed.
    pub full: Vec<bool>,
    /// Wall seconds of the lite episodes, summed.
    pub lite_wall_s: f64,
    /// Wall seconds of the full episodes.
    pub full_wall_s: f64,
}

impl Agreement {
    /// Lite successes.
    pub fn lite_successes(&self) -> usize {
        self.lite.iter().filter(|s| **s).count()
    }

    /// Full successes.
    pub fn full_successes(&self) -> usize {
        self.full.iter().filter(|s| **s).count()
    }

    /// Seeds both modes succeeded on.
    pub fn both(&self) -> usize {
        self.lite
            .iter()
            .zip(&self.full)
            .filter(|(a, b)| **a && **b)
            .count()
    }

    /// Seeds either mode succeeded on.
    pub fn either(&self) -> usize {
        self.lite
            .iter()
            .zip(&self.full)
            .filter(|(a, b)| **a || **b)
            .count()
    }

    /// Lite's success rate minus full's, percentage points (0 for no seeds).
    pub fn difference_pp(&self) -> f32 {
        let n = self.seeds.len().max(1) as f32;
        100.0 * (self.lite_successes() as f32 - self.full_successes() as f32) / n
    }
}

/// Runs `method` on `tier`'s `seeds` in lite mode (on `workers` threads) and in full mode
/// (one at a time on `gpu`, or a new device), each episode to success or the budget.
pub fn agreement(
    tier: Tier,
    seeds: &[u64],
    method: Method,
    gpu: Option<&Gpu>,
    workers: usize,
) -> Result<Agreement> {
    let config = MissionConfig {
        method,
        ..MissionConfig::default()
    };
    let episode = |seed: u64, mode: Mode| -> Result<bool> {
        let mut mission = Mission::new(Scene::generate(tier, seed)?, config.clone(), mode, gpu)?;
        Ok(mission.run()?.0.success)
    };
    let started = Instant::now();
    let lite = run_queued(seeds, workers, |s| episode(*s, Mode::Lite));
    let lite_wall_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let full: Vec<Result<bool>> = seeds.iter().map(|s| episode(*s, Mode::Full)).collect();
    let full_wall_s = started.elapsed().as_secs_f64();
    Ok(Agreement {
        seeds: seeds.to_vec(),
        lite: lite.into_iter().collect::<Result<_>>()?,
        full: full.into_iter().collect::<Result<_>>()?,
        lite_wall_s,
        full_wall_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_counts_pair_the_seeds() {
        let a = Agreement {
            seeds: vec![1, 2, 3, 4],
            lite: vec![true, true, false, false],
            full: vec![true, false, true, false],
            ..Agreement::default()
        };
        assert_eq!((a.lite_successes(), a.full_successes()), (2, 2));
        assert_eq!((a.both(), a.either()), (1, 3));
        assert_eq!(a.difference_pp(), 0.0);
        let b = Agreement {
            full: vec![false, false, false, true],
            ..a
        };
        assert_eq!(b.difference_pp(), 25.0);
        assert_eq!(Agreement::default().difference_pp(), 0.0);
    }
}
