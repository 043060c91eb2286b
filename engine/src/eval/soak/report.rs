//! The soak's report: a row per fault level (success and its interval, the paired change
//! against the fault-free level with McNemar's exact p, the team's claim, time-to-find,
//! what the channel lost, the link rule's activity), the `panics`, `hung` and `incomplete`
//! counts, and the degradation curves (success against drop share and against delay, a
//! line per tier and one for all).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::record::{SoakRecord, Status};
use super::{Axis, SoakPlan};
use crate::error::Result;
use crate::eval::plots::{
    degradation_curves, survival_curves, DegradationCurves, RateCell, SurvivalCurves,
};
use crate::eval::stats::{censored_median, mcnemar_exact, wilson_95};
use crate::paper;

/// One fault level's row.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelRow {
    /// The level's name.
    pub level: String,
    /// Episodes.
    pub n: u64,
    /// Co-arrival successes.
    pub successes: u64,
    /// 95% Wilson interval of the success rate.
    pub wilson: Option<(f64, f64)>,
    /// Against the fault-free level on the same sites: (lost, gained) successes.
    pub discordant: (u64, u64),
    /// McNemar's exact two-sided p for the discordant pairs.
    pub p_value: f64,
    /// Successes the team declared.
    pub declared: u64,
    /// False [MISSION COMPLETE] messages, and all of them.
    pub false_mc: (u64, u64),
    /// Median time-to-find, failures censored at the budget, seconds.
    pub median_find_s: Option<f64>,
    /// Share of the deliveries the faults lost.
    pub lost_share: f64,
    /// Silences noticed per episode.
    pub links_lost_per_episode: f64,
    /// Episodes that panicked, hung or left an incomplete log.
    pub failed: (u64, u64, u64),
}

/// The report of one soak.
#[derive(Clone, Debug)]
pub struct SoakReport {
    /// A row per fault level, in the plan's order.
    pub rows: Vec<LevelRow>,
    /// Episodes that panicked.
    pub panics: u64,
    /// Episodes still running at the hang limit.
    pub hung: u64,
    /// Episodes that ended with an incomplete log (or an error).
    pub incomplete: u64,
    /// Episodes in all.
    pub episodes: u64,
}

fn row(level: &str, records: &[&SoakRecord], baseline: &[&SoakRecord]) -> LevelRow {
    let n = records.len() as u64;
    let successes = records.iter().filter(|r| r.success).count() as u64;
    // Paired by site: the fault-free episode on the same (tier, seed).
    let base: std::collections::BTreeMap<(crate::scene::Tier, u64), bool> = baseline
        .iter()
        .map(|b| ((b.tier, b.seed), b.success))
        .collect();
    let mut discordant = (0, 0);
    for r in records {
        match (base.get(&(r.tier, r.seed)), r.success) {
            (Some(true), false) => discordant.0 += 1,
            (Some(false), true) => discordant.1 += 1,
            _ => {}
        }
    }
    let delivered: u64 = records.iter().map(|r| u64::from(r.delivered)).sum();
    let lost: u64 = records.iter().map(|r| r.lost).sum();
    let count = |f: fn(&Status) -> bool| records.iter().filter(|r| f(&r.status)).count() as u64;
    let times: Vec<Option<f64>> = records.iter().map(|r| r.found_s()).collect();
    LevelRow {
        level: level.to_string(),
        n,
        successes,
        wilson: wilson_95(successes, n),
        discordant,
        p_value: mcnemar_exact(discordant.0, discordant.1),
        declared: records.iter().filter(|r| r.declared).count() as u64,
        false_mc: (
            records
                .iter()
                .map(|r| u64::from(r.false_declarations))
                .sum(),
            records
                .iter()
                .map(|r| u64::from(r.mission_complete_messages))
                .sum(),
        ),
        median_find_s: censored_median(&times, f64::from(paper::MISSION_BUDGET_S)),
        lost_share: lost as f64 / (delivered + lost).max(1) as f64,
        links_lost_per_episode: records.iter().map(|r| f64::from(r.links_lost)).sum::<f64>()
            / n.max(1) as f64,
        failed: (
            count(|s| matches!(s, Status::Panicked(_))),
            count(|s| *s == Status::Hung),
            count(|s| matches!(s, Status::Incomplete(_))),
        ),
    }
}

impl SoakReport {
    /// The report of `records` (in `plan`'s job order, as [`super::run_soak`] gives them).
    pub fn new(plan: &SoakPlan, records: &[SoakRecord]) -> Self {
        let of_level = |name: &str| -> Vec<&SoakRecord> {
            records.iter().filter(|r| r.level == name).collect()
        };
        let baseline = plan
            .levels
            .first()
            .map(|l| of_level(&l.name))
            .unwrap_or_default();
        let rows: Vec<LevelRow> = plan
            .levels
            .iter()
            .map(|l| row(&l.name, &of_level(&l.name), &baseline))
            .collect();
        let sum = |k: fn(&LevelRow) -> u64| rows.iter().map(k).sum();
        Self {
            panics: sum(|r| r.failed.0),
            hung: sum(|r| r.failed.1),
            incomplete: sum(|r| r.failed.2),
            episodes: records.len() as u64,
            rows,
        }
    }

    /// The table as Markdown.
    pub fn markdown(&self) -> String {
        let mut out = String::from(
            "| fault level | n | success | 95% CI | vs none (lost:gained) | McNemar p | declared | false MC | median find (s) | lost | silences/ep | panics/hung/incomplete |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for r in &self.rows {
            let pct = |k: u64, n: u64| 100.0 * k as f64 / n.max(1) as f64;
            let ci = r.wilson.map_or("-".into(), |(lo, hi)| {
                format!("{:.1}-{:.1}%", 100.0 * lo, 100.0 * hi)
            });
            let _ = writeln!(
                out,
                "| {} | {} | {:.1}% | {ci} | {:+.1} pp ({}:{}) | {:.3} | {} ({:.0}%) | {}/{} | {} | {:.1}% | {:.2} | {}/{}/{} |",
                r.level,
                r.n,
                pct(r.successes, r.n),
                pct(r.successes, r.n) - pct(r.successes + r.discordant.0 - r.discordant.1, r.n),
                r.discordant.0,
                r.discordant.1,
                r.p_value,
                r.declared,
                pct(r.declared, r.successes),
                r.false_mc.0,
                r.false_mc.1,
                r.median_find_s.map_or("-".into(), |t| format!("{t:.0}")),
                100.0 * r.lost_share,
                r.links_lost_per_episode,
                r.failed.0,
                r.failed.1,
                r.failed.2,
            );
        }
        out
    }

    /// The closing lines: `panics: N`, `hung: N`, `incomplete: N`.
    pub fn counts(&self) -> String {
        format!(
            "panics: {}\nhung: {}\nincomplete: {}",
            self.panics, self.hung, self.incomplete
        )
    }

    /// Whether every episode ran to a complete log.
    pub fn clean(&self) -> bool {
        self.panics == 0 && self.hung == 0 && self.incomplete == 0
    }
}

/// Writes the degradation curves of `records` to `dir`: `soak-drop.png` (success against
/// the drop share) and `soak-delay.png` (against latency), a line for all tiers (first) and
/// one per tier, each starting at the fault-free level; and `soak-find.png`, time-to-find
/// by fault level as survival curves. Returns the paths written.
pub fn write_curves(plan: &SoakPlan, records: &[SoakRecord], dir: &Path) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for (axis, file, what, x_desc, base_x, scale) in [
        (
            Axis::Drop,
            "soak-drop.png",
            "dropped deliveries",
            "deliveries dropped (%)",
            0.0,
            100.0,
        ),
        (
            Axis::Delay,
            "soak-delay.png",
            "latency",
            "mean latency (s; jitter half of it)",
            0.3,
            1.0,
        ),
    ] {
        let mut levels: Vec<(f64, &str)> = vec![(base_x, plan.levels[0].name.as_str())];
        levels.extend(
            plan.levels
                .iter()
                .filter(|l| l.axis == axis)
                .map(|l| (f64::from(l.x) * scale, l.name.as_str())),
        );
        if levels.len() < 2 {
            continue;
        }
        let mut series: Vec<(String, Vec<RateCell>)> = Vec::new();
        let tiers: Vec<Option<crate::scene::Tier>> = [None]
            .into_iter()
            .chain(plan.tiers.iter().copied().map(Some))
            .collect();
        for tier in tiers {
            let cells: Option<Vec<RateCell>> = levels
                .iter()
                .map(|(_, name)| {
                    let of: Vec<&SoakRecord> = records
                        .iter()
                        .filter(|r| r.level == *name && tier.is_none_or(|t| r.tier == t))
                        .collect();
                    let k = of.iter().filter(|r| r.success).count() as u64;
                    RateCell::wilson(k, of.len() as u64)
                })
                .collect();
            let name = tier.map_or("all tiers".to_string(), |t| t.name().to_string());
            if let Some(cells) = cells {
                series.push((name, cells));
            }
        }
        let named: Vec<(&str, Vec<RateCell>)> = series
            .iter()
            .map(|(n, c)| (n.as_str(), c.clone()))
            .collect();
        let xs: Vec<f64> = levels.iter().map(|(x, _)| *x).collect();
        let title = format!("{} success against {what}", plan.method.paper_name());
        let path = dir.join(file);
        degradation_curves(
            &path,
            &DegradationCurves {
                title: &title,
                x_desc,
                xs: &xs,
                series: &named,
            },
        )?;
        written.push(path);
    }
    written.push(write_find_times(plan, records, dir)?);
    Ok(written)
}

/// `soak-find.png`: time-to-find against fault level, one survival curve (the share of
/// episodes not yet found against time, failures censored at the budget) per level, all
/// tiers together.
fn write_find_times(plan: &SoakPlan, records: &[SoakRecord], dir: &Path) -> Result<PathBuf> {
    let times: Vec<(String, Vec<Option<f64>>)> = plan
        .levels
        .iter()
        .map(|l| {
            let of = records
                .iter()
                .filter(|r| r.level == l.name)
                .map(SoakRecord::found_s);
            (l.name.clone(), of.collect::<Vec<_>>())
        })
        .filter(|(_, t)| !t.is_empty())
        .collect();
    let series: Vec<(&str, &[Option<f64>])> = times
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_slice()))
        .collect();
    let title = format!("{} time-to-find by fault level", plan.method.paper_name());
    let path = dir.join("soak-find.png");
    survival_curves(
        &path,
        &SurvivalCurves {
            legend: "fault level",
            title: &title,
            series: &series,
            censor_s: f64::from(paper::MISSION_BUDGET_S),
        },
    )?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::Method;
    use crate::eval::soak::FaultLevel;
    use crate::mission::Mode;
    use crate::scene::Tier;

    #[test]
    fn rows_pair_each_level_with_the_fault_free_one() {
        let plan = SoakPlan {
            tiers: vec![Tier::Standard],
            seeds: 0..4,
            levels: FaultLevel::grid().into_iter().take(2).collect(),
            method: Method::Heroic,
            mode: Mode::Lite,
            hang_after_s: 60.0,
        };
        let rec = |seed, level: &str, success, status| SoakRecord {
            success,
            ..SoakRecord::failed(Tier::Standard, seed, level, Method::Heroic, status)
        };
        let records = vec![
            rec(0, "none", true, Status::Complete),
            rec(0, "drop 10%", false, Status::Complete),
            rec(1, "none", true, Status::Complete),
            rec(1, "drop 10%", true, Status::Complete),
            rec(2, "none", false, Status::Complete),
            rec(2, "drop 10%", true, Status::Complete),
            rec(3, "none", true, Status::Complete),
            rec(3, "drop 10%", false, Status::Hung),
        ];
        let report = SoakReport::new(&plan, &records);
        let drop = &report.rows[1];
        assert_eq!((drop.n, drop.successes, drop.discordant), (4, 2, (2, 1)));
        assert_eq!((report.panics, report.hung, report.incomplete), (0, 1, 0));
        assert!(!report.clean());
        assert!(report.markdown().contains("| drop 10% | 4 | 50.0% |"));
        assert!(report.counts().ends_with("hung: 1\nincomplete: 0"));
    }
}
