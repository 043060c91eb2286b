//! The sweep's PNG plots under `DIR/plots/`: success per tier and condition with 95%
//! intervals, and per tier the time-to-find survival curves and the failure causes.

use std::path::Path;

use crate::error::{InputError, Result};
use crate::eval::plots::{self, FailureCauses, RateCell, SuccessBars, SurvivalCurves};
use crate::mission::FailureCause;
use crate::paper;

use super::record::EpisodeRecord;
use super::summary::Summary;

/// Writes every plot of `summary` (and its `records`' times) into `dir/plots/`.
pub fn write_plots(dir: &Path, records: &[EpisodeRecord], summary: &Summary) -> Result<()> {
    let out = dir.join("plots");
    std::fs::create_dir_all(&out).map_err(|source| InputError::Io {
        path: out.clone(),
        source,
    })?;
    let tiers: Vec<&str> = summary.tiers.iter().map(|t| t.name()).collect();
    let labels: Vec<String> = summary.conditions.iter().map(|c| c.label()).collect();
    let label_refs: Vec<&str> = labels.iter().map(String::as_str).collect();
    let cells: Vec<Vec<RateCell>> = summary
        .tiers
        .iter()
        .map(|t| {
            summary
                .conditions
                .iter()
                .map(|c| {
                    summary
                        .cell(*t, c)
                        .and_then(|cell| RateCell::wilson(cell.successes, cell.n))
                        .unwrap_or(RateCell {
                            rate: 0.0,
                            low: 0.0,
                            high: 0.0,
                        })
                })
                .collect()
        })
        .collect();
    plots::success_bars(
        &out.join("success.png"),
        &SuccessBars {
            title: "Co-arrival success with 95% Wilson intervals",
            tiers: &tiers,
            methods: &label_refs,
            cells: &cells,
        },
    )?;
    let cause_names: Vec<&str> = FailureCause::ALL.iter().map(|c| c.name()).collect();
    for tier in &summary.tiers {
        let times: Vec<Vec<Option<f64>>> = summary
            .conditions
            .iter()
            .map(|c| {
                records
                    .iter()
                    .filter(|r| r.tier == *tier && r.key().condition == *c && r.acted)
                    .map(EpisodeRecord::found_s)
                    .collect()
            })
            .collect();
        let series: Vec<(&str, &[Option<f64>])> = label_refs
            .iter()
            .zip(&times)
            .map(|(l, t)| (*l, t.as_slice()))
            .collect();
        let title = format!("{tier}: share of episodes not yet found");
        plots::survival_curves(
            &out.join(format!("survival_{tier}.png")),
            &SurvivalCurves {
                legend: "method",
                title: &title,
                series: &series,
                censor_s: f64::from(paper::MISSION_BUDGET_S),
            },
        )?;
        let counts: Vec<Vec<u64>> = summary
            .conditions
            .iter()
            .map(|c| {
                let cell = summary.cell(*tier, c);
                FailureCause::ALL
                    .iter()
                    .map(|k| {
                        cell.and_then(|x| x.failure_causes.get(k).copied())
                            .unwrap_or(0)
                    })
                    .collect()
            })
            .collect();
        let title = format!("{tier}: failure causes");
        plots::failure_causes(
            &out.join(format!("failures_{tier}.png")),
            &FailureCauses {
                title: &title,
                methods: &label_refs,
                causes: &cause_names,
                counts: &counts,
            },
        )?;
    }
    Ok(())
}
