//! What an evaluation runs: tiers x seeds x conditions (methods, and HEROIC's ablations),
//! in lite or full mode, and which share of it this machine runs (`--shard k/N`).

use std::ops::Range;

use crate::error::{InputError, Result};
use crate::mission::Mode;
use crate::protocol::ChannelConfig;
use crate::scene::Tier;

use super::record::{Condition, EpisodeKey};

/// One machine's share of a sweep: the sites whose index is `index` modulo `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// k, from 0 to N - 1 (a Slurm array task's or a Kubernetes indexed Job's index).
    pub index: u32,
    /// N.
    pub count: u32,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `k/N`.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = |why: &str| InputError::invalid("--shard", "shard", text, why.to_string());
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected k/N, e.g. 0/4"))?;
        let index: u32 = k.trim().parse().map_err(|_| bad("k is not a number"))?;
        let count: u32 = n.trim().parse().map_err(|_| bad("N is not a number"))?;
        if count == 0 || index >= count {
            return Err(bad("need 0 <= k < N").into());
        }
        Ok(Self { index, count })
    }

    /// Whether site number `site` is this shard's.
    pub fn owns(&self, site: usize) -> bool {
        site % self.count as usize == self.index as usize
    }
}

/// Parses a half-open seed range `a..b` (`0..300` is 300 seeds), or one seed `a`.
pub fn parse_seeds(text: &str) -> Result<Range<u64>> {
    let bad = |why: &str| InputError::invalid("--seeds", "seeds", text, why.to_string());
    let number = |s: &str| s.trim().parse::<u64>().map_err(|_| bad("not a number"));
    let range = match text.split_once("..") {
        Some((a, b)) => number(a)?..number(b)?,
        None => {
            let a = number(text)?;
            a..a + 1
        }
    };
    if range.is_empty() {
        return Err(bad("an empty range (a..b is half-open: b must exceed a)").into());
    }
    Ok(range)
}

/// An evaluation sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The tiers, in table order.
    pub tiers: Vec<Tier>,
    /// The seeds of every tier (half-open).
    pub seeds: Range<u64>,
    /// The conditions, in table order; each runs on every site.
    pub conditions: Vec<Condition>,
    /// Lite or full perception.
    pub mode: Mode,
    /// This machine's share.
    pub shard: Shard,
    /// The channel every episode runs on (faults, if any, the same for every condition).
    pub channel: ChannelConfig,
}

impl Plan {
    /// Every (tier, seed) site of the sweep in order, this shard's only.
    pub fn sites(&self) -> Vec<(Tier, u64)> {
        let all = self
            .tiers
            .iter()
            .flat_map(|tier| self.seeds.clone().map(move |seed| (*tier, seed)));
        all.enumerate()
            .filter(|(i, _)| self.shard.owns(*i))
            .map(|(_, site)| site)
            .collect()
    }

    /// Every episode of this shard, in (tier, seed, condition) order.
    pub fn episodes(&self) -> Vec<EpisodeKey> {
        self.sites()
            .into_iter()
            .flat_map(|(tier, seed)| {
                self.conditions.iter().map(move |c| EpisodeKey {
                    tier,
                    seed,
                    condition: *c,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::Method;

    #[test]
    fn seed_ranges_are_half_open_and_bad_ones_say_why() {
        assert_eq!(parse_seeds("0..300").ok(), Some(0..300));
        assert_eq!(parse_seeds("7").ok(), Some(7..8));
        for bad in ["5..5", "9..3", "a..4", "", "1...4"] {
            let Err(e) = parse_seeds(bad) else {
                panic!("'{bad}' parsed");
            };
            assert!(e.to_string().contains("seeds"), "{e}");
        }
    }

    /// The shards of a sweep split its sites between them, each site to exactly one.
    #[test]
    fn shards_partition_the_sites() {
        let plan = |shard| Plan {
            tiers: vec![Tier::Standard, Tier::Forest],
            seeds: 0..5,
            conditions: vec![Condition::method(Method::Heroic)],
            mode: Mode::Lite,
            shard,
            channel: ChannelConfig::default(),
        };
        let whole = plan(Shard::ALL).sites();
        assert_eq!(whole.len(), 10);
        let mut parts: Vec<(Tier, u64)> = (0..3)
            .flat_map(|k| plan(Shard { index: k, count: 3 }).sites())
            .collect();
        parts.sort();
        let mut sorted = whole.clone();
        sorted.sort();
        assert_eq!(parts, sorted);
        assert!(Shard::parse("3/3").is_err() && Shard::parse("x").is_err());
        assert_eq!(Shard::parse("1/4").ok(), Some(Shard { index: 1, count: 4 }));
    }
}
