//! The soak (issue 19): many episodes across the tiers under a grid of channel fault
//! levels, on every core, each episode under a panic catcher and a hang watchdog and its
//! event log audited for completeness ([`crate::mission::audit`]). Every fault level runs
//! on the same (tier, seed) sites, so its success is paired with the fault-free level's.
//!
//! [`FaultLevel::grid`] is the grid; [`SoakPlan`] the sweep; [`run_soak`] runs it
//! ([`runner`]); [`SoakReport`] the table, the degradation curves and the `panics`,
//! `hung` and `incomplete` counts ([`report`]).

mod record;
mod report;
mod runner;

pub use record::{SoakRecord, Status};
pub use report::{write_curves, LevelRow, SoakReport};
pub use runner::run_soak;

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::agent::Method;
use crate::mission::Mode;
use crate::protocol::{ChannelConfig, Outage, Sender};
use crate::scene::Tier;

/// Which impairment a fault level turns up (the x axis its degradation curve shares).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// The fault-free channel (every curve's first point).
    None,
    /// Deliveries lost.
    Drop,
    /// Latency.
    Delay,
    /// Deliveries duplicated.
    Duplicate,
    /// Deliveries held back.
    Reorder,
    /// One robot hears nothing for a window.
    Outage,
    /// Several at once.
    Combined,
}

/// One column of the grid: a name, the impairment it turns up and how far, the channel.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultLevel {
    /// The level's name, as the table prints it.
    pub name: String,
    /// The impairment it turns up.
    pub axis: Axis,
    /// How far, in the axis's unit (a share for drop, duplicate and reorder, seconds for
    /// delay and outage).
    pub x: f32,
    /// The channel its episodes run on.
    pub channel: ChannelConfig,
}

impl FaultLevel {
    fn new(name: &str, axis: Axis, x: f32, channel: ChannelConfig) -> Self {
        Self {
            name: name.to_string(),
            axis,
            x,
            channel,
        }
    }

    /// The soak's grid: fault-free; 10, 30 and 50% drop; 2 and 5 s delay (jitter half the
    /// delay, so messages cross); 20% duplicates; 30% reordered; the UAV deaf for two
    /// minutes (100-220 s); and "combined": 30% drop with 2 s delay, 20% duplicates and 30%
    /// reordered at once.
    /// The fault-free level's 0.3 s latency is the delay axis's first point.
    pub fn grid() -> Vec<Self> {
        let plain = ChannelConfig::default;
        let delayed = |s: f32| ChannelConfig {
            latency_s: s,
            jitter_s: 0.5 * s,
            ..plain()
        };
        vec![
            Self::new("none", Axis::None, 0.0, plain()),
            Self::new(
                "drop 10%",
                Axis::Drop,
                0.1,
                ChannelConfig {
                    drop_prob: 0.1,
                    ..plain()
                },
            ),
            Self::new(
                "drop 30%",
                Axis::Drop,
                0.3,
                ChannelConfig {
                    drop_prob: 0.3,
                    ..plain()
                },
            ),
            Self::new(
                "drop 50%",
                Axis::Drop,
                0.5,
                ChannelConfig {
                    drop_prob: 0.5,
                    ..plain()
                },
            ),
            Self::new("delay 2 s", Axis::Delay, 2.0, delayed(2.0)),
            Self::new("delay 5 s", Axis::Delay, 5.0, delayed(5.0)),
            Self::new(
                "duplicate 20%",
                Axis::Duplicate,
                0.2,
                ChannelConfig {
                    duplicate_prob: 0.2,
                    ..plain()
                },
            ),
            Self::new(
                "reorder 30%",
                Axis::Reorder,
                0.3,
                ChannelConfig {
                    reorder_prob: 0.3,
                    ..plain()
                },
            ),
            Self::new(
                "uav deaf 100-220 s",
                Axis::Outage,
                120.0,
                ChannelConfig {
                    outages: vec![Outage {
                        robot: Sender::Uav,
                        from_s: 100.0,
                        to_s: 220.0,
                    }],
                    ..plain()
                },
            ),
            Self::new(
                "combined",
                Axis::Combined,
                0.0,
                ChannelConfig {
                    drop_prob: 0.3,
                    duplicate_prob: 0.2,
                    reorder_prob: 0.3,
                    ..delayed(2.0)
                },
            ),
        ]
    }
}

/// The sweep: every tier x seed x fault level, one method.
#[derive(Clone, Debug)]
pub struct SoakPlan {
    /// The tiers.
    pub tiers: Vec<Tier>,
    /// The seeds of every tier (half-open).
    pub seeds: Range<u64>,
    /// The fault levels.
    pub levels: Vec<FaultLevel>,
    /// The method.
    pub method: Method,
    /// Lite or full perception.
    pub mode: Mode,
    /// An episode still running after this much wall time is hung, seconds.
    pub hang_after_s: f64,
}

/// One episode of the sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SoakJob {
    /// The tier.
    pub tier: Tier,
    /// The seed.
    pub seed: u64,
    /// Index into the plan's levels.
    pub level: usize,
}

impl SoakPlan {
    /// The seeds per tier that make at least `episodes` episodes over `tiers` and the
    /// grid's `levels`.
    pub fn seeds_for(episodes: u64, tiers: usize, levels: usize) -> u64 {
        let per_seed = (tiers * levels).max(1) as u64;
        episodes.div_ceil(per_seed).max(1)
    }

    /// Every episode, in order: tier, then seed, then level (the report's order).
    pub fn jobs(&self) -> Vec<SoakJob> {
        let mut jobs = Vec::new();
        for tier in &self.tiers {
            for seed in self.seeds.clone() {
                for level in 0..self.levels.len() {
                    jobs.push(SoakJob {
                        tier: *tier,
                        seed,
                        level,
                    });
                }
            }
        }
        jobs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_holds_what_the_issue_asks_and_every_level_is_valid() {
        let grid = FaultLevel::grid();
        for level in &grid {
            assert!(level.channel.validate().is_ok(), "{}", level.name);
        }
        let drops: Vec<f32> = grid
            .iter()
            .filter(|l| l.axis == Axis::Drop)
            .map(|l| l.x)
            .collect();
        assert_eq!(drops, [0.1, 0.3, 0.5]);
        let delays: Vec<f32> = grid
            .iter()
            .filter(|l| l.axis == Axis::Delay)
            .map(|l| l.x)
            .collect();
        assert_eq!(delays, [2.0, 5.0]);
        assert_eq!(grid[0].channel, ChannelConfig::default());
        assert!(grid.iter().any(|l| l.channel.duplicate_prob > 0.0));
        assert!(grid.iter().any(|l| l.channel.reorder_prob > 0.0));
    }

    #[test]
    fn seeds_cover_the_episodes_asked_for() {
        assert_eq!(SoakPlan::seeds_for(1000, 6, 10), 17);
        assert_eq!(SoakPlan::seeds_for(60, 6, 10), 1);
        assert_eq!(SoakPlan::seeds_for(0, 6, 10), 1);
    }
}
