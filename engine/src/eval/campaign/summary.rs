//! The statistics of a finished sweep, per (tier, condition) cell, each paired on seeds
//! against HEROIC on the same tier (paper, Sec. "Evaluation Protocol"): success with its
//! 95% Wilson interval, the median time-to-find with failures censored at the budget,
//! delta t, the discordant pairs (lost:gained) and the exact McNemar p on them, the
//! paper's least-favourable McNemar variant on the marginals, the sign-flip p on the
//! paired censored times, the team's claim, and the failure causes.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::agent::Method;
use crate::eval::stats;
use crate::eval::table_digest;
use crate::mission::FailureCause;
use crate::paper;
use crate::scene::Tier;

use super::record::{Condition, EpisodeRecord};

/// Sign-flip resamples (the paper's 20k).
pub const SIGN_FLIP_RESAMPLES: u32 = 20_000;

/// One (tier, condition) cell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellSummary {
    /// The tier.
    pub tier: Tier,
    /// The condition.
    pub condition: Condition,
    /// Scored episodes.
    pub n: u64,
    /// Episodes whose agents never acted (re-run, never scored).
    pub not_scored: u64,
    /// Co-arrival successes.
    pub successes: u64,
    /// successes / n.
    pub success_rate: f64,
    /// Its 95% Wilson interval.
    pub success_ci95: Option<(f64, f64)>,
    /// Median time-to-find, failures censored at the budget, seconds.
    pub median_s: Option<f64>,
    /// HEROIC's median minus this one's over the seeds both ran, seconds (none for HEROIC
    /// itself, or without HEROIC episodes on these seeds).
    pub delta_t_s: Option<f64>,
    /// This success rate minus HEROIC's over the seeds both ran, percentage points.
    pub paired_delta_pp: Option<f64>,
    /// Seeds HEROIC solved and this did not (none for HEROIC).
    pub lost: Option<u64>,
    /// Seeds this solved and HEROIC did not.
    pub gained: Option<u64>,
    /// Exact two-sided McNemar p on the observed discordant pairs.
    pub p_mcnemar: Option<f64>,
    /// The paper's variant: exact McNemar under the pairing least favourable to HEROIC
    /// that the marginals allow.
    pub p_mcnemar_least_favourable: Option<f64>,
    /// Two-sided sign-flip permutation p on the paired censored times.
    pub p_sign_flip: Option<f64>,
    /// Successes the team declared.
    pub declared: u64,
    /// [MISSION COMPLETE] messages naming no target, summed.
    pub false_declarations: u64,
    /// Every [MISSION COMPLETE] message, summed.
    pub mission_complete_messages: u64,
    /// Episodes with a gate passed at a true target.
    pub identified: u64,
    /// Failures by cause.
    pub failure_causes: BTreeMap<FailureCause, u64>,
}

/// A sweep's statistics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The tiers, in table order.
    pub tiers: Vec<Tier>,
    /// The conditions, in table order.
    pub conditions: Vec<Condition>,
    /// Every cell, tier-major.
    pub cells: Vec<CellSummary>,
    /// Episodes scored.
    pub episodes: u64,
    /// The digest of every record's event-log hash in (tier, seed, condition) order: the
    /// same for one run, a resumed run, and merged shards.
    pub digest: String,
}

/// A record's time for the statistics: T*, or the budget for a failure.
fn censored_s(r: &EpisodeRecord) -> f64 {
    r.found_s().unwrap_or(f64::from(paper::MISSION_BUDGET_S))
}

impl Summary {
    /// The statistics of `records` (any order; one per episode), cells in the order of
    /// `tiers` and `conditions`. Pairs are matched by seed; a seed missing from either
    /// side of a pair is left out of that pair's tests.
    pub fn new(records: &[EpisodeRecord], tiers: &[Tier], conditions: &[Condition]) -> Self {
        let mut sorted: Vec<&EpisodeRecord> = records.iter().collect();
        sorted.sort_by_key(|r| r.key());
        let digest = table_digest(
            sorted
                .iter()
                .map(|r| u64::from_str_radix(&r.log_hash, 16).unwrap_or(0)),
        );
        let scored = |tier: Tier, c: &Condition| -> BTreeMap<u64, &EpisodeRecord> {
            sorted
                .iter()
                .filter(|r| r.tier == tier && r.key().condition == *c && r.acted)
                .map(|r| (r.seed, *r))
                .collect()
        };
        let mut cells = Vec::new();
        for &tier in tiers {
            let heroic = scored(tier, &Condition::method(Method::Heroic));
            for c in conditions {
                let mine = scored(tier, c);
                let not_scored = sorted
                    .iter()
                    .filter(|r| r.tier == tier && r.key().condition == *c && !r.acted)
                    .count() as u64;
                let is_heroic = *c == Condition::method(Method::Heroic);
                cells.push(cell(
                    tier,
                    *c,
                    &mine,
                    (!is_heroic).then_some(&heroic),
                    not_scored,
                ));
            }
        }
        Self {
            tiers: tiers.to_vec(),
            conditions: conditions.to_vec(),
            episodes: sorted.iter().filter(|r| r.acted).count() as u64,
            cells,
            digest: format!("{digest:016x}"),
        }
    }

    /// The cell of `tier` and `condition`.
    pub fn cell(&self, tier: Tier, condition: &Condition) -> Option<&CellSummary> {
        self.cells
            .iter()
            .find(|c| c.tier == tier && c.condition == *condition)
    }
}

/// One cell's statistics; `heroic` is HEROIC's episodes on the tier, by seed, for the
/// paired contrasts.
fn cell(
    tier: Tier,
    condition: Condition,
    mine: &BTreeMap<u64, &EpisodeRecord>,
    heroic: Option<&BTreeMap<u64, &EpisodeRecord>>,
    not_scored: u64,
) -> CellSummary {
    let n = mine.len() as u64;
    let successes = mine.values().filter(|r| r.success).count() as u64;
    let times: Vec<Option<f64>> = mine.values().map(|r| r.found_s()).collect();
    let budget = f64::from(paper::MISSION_BUDGET_S);
    let median_s = stats::censored_median(&times, budget);
    let mut failure_causes = BTreeMap::new();
    for cause in mine.values().filter_map(|r| r.failure_cause) {
        *failure_causes.entry(cause).or_insert(0) += 1;
    }
    let mut out = CellSummary {
        tier,
        condition,
        n,
        not_scored,
        successes,
        success_rate: if n > 0 {
            successes as f64 / n as f64
        } else {
            0.0
        },
        success_ci95: stats::wilson_95(successes, n),
        median_s,
        delta_t_s: None,
        paired_delta_pp: None,
        lost: None,
        gained: None,
        p_mcnemar: None,
        p_mcnemar_least_favourable: None,
        p_sign_flip: None,
        declared: mine.values().filter(|r| r.declared).count() as u64,
        false_declarations: mine.values().map(|r| u64::from(r.false_declarations)).sum(),
        mission_complete_messages: mine
            .values()
            .map(|r| u64::from(r.mission_complete_messages))
            .sum(),
        identified: mine.values().filter(|r| r.identified).count() as u64,
        failure_causes,
    };
    let Some(heroic) = heroic else {
        return out;
    };
    let pairs: Vec<(&EpisodeRecord, &EpisodeRecord)> = mine
        .iter()
        .filter_map(|(seed, r)| heroic.get(seed).map(|h| (*h, *r)))
        .collect();
    if pairs.is_empty() {
        // No HEROIC episode on these seeds: nothing to pair against.
        return out;
    }
    let lost = pairs
        .iter()
        .filter(|(h, r)| h.success && !r.success)
        .count() as u64;
    let gained = pairs
        .iter()
        .filter(|(h, r)| !h.success && r.success)
        .count() as u64;
    let paired_n = pairs.len() as u64;
    let a = pairs.iter().filter(|(h, _)| h.success).count() as u64;
    let b = pairs.iter().filter(|(_, r)| r.success).count() as u64;
    let heroic_times: Vec<Option<f64>> = pairs.iter().map(|(h, _)| h.found_s()).collect();
    let my_times: Vec<Option<f64>> = pairs.iter().map(|(_, r)| r.found_s()).collect();
    let diffs: Vec<f64> = pairs
        .iter()
        .map(|(h, r)| censored_s(h) - censored_s(r))
        .collect();
    out.delta_t_s = stats::delta_t_s(&heroic_times, &my_times, budget);
    out.paired_delta_pp = Some(100.0 * (b as f64 - a as f64) / paired_n as f64);
    out.lost = Some(lost);
    out.gained = Some(gained);
    out.p_mcnemar = Some(stats::mcnemar_exact(lost, gained));
    out.p_mcnemar_least_favourable = stats::mcnemar_least_favourable(a, b, paired_n).map(|d| d.p);
    let seed = sign_flip_seed(tier, &condition);
    out.p_sign_flip = stats::sign_flip_monte_carlo(&diffs, SIGN_FLIP_RESAMPLES, seed);
    out
}

/// The sign-flip test's seed for a cell: its tier and condition (the same p on every
/// machine and for merged shards).
fn sign_flip_seed(tier: Tier, condition: &Condition) -> u64 {
    let mut h = crate::mission::Fnv1a::default();
    h.write(tier.name().as_bytes());
    h.write(condition.label().as_bytes());
    h.finish()
}
