//! A sweep's tables as Markdown (the shapes of the paper's Lite and full-stack tables, the
//! statistics, the team's claim, failure causes, and the paper's numbers beside ours) and
//! as long-format CSV (one row per tier and condition).

use std::fmt::Write;

use crate::mission::FailureCause;

use super::paper::PaperResults;
use super::record::Condition;
use super::summary::{CellSummary, Summary};

/// A p value as the tables print it.
fn p(v: Option<f64>) -> String {
    match v {
        Some(v) if v < 1e-4 => format!("{v:.1e}"),
        Some(v) => format!("{v:.4}"),
        None => "--".into(),
    }
}

/// Seconds as the tables print them.
fn s(v: Option<f64>) -> String {
    v.map_or("--".into(), |v| format!("{v:.0}"))
}

/// A signed number of seconds.
fn signed(v: Option<f64>) -> String {
    v.map_or("--".into(), |v| format!("{v:+.0}"))
}

/// The methods' rows (no ablation) and the ablation rows of a summary.
fn rows(summary: &Summary) -> (Vec<Condition>, Vec<Condition>) {
    summary
        .conditions
        .iter()
        .partition(|c| c.ablation.is_none())
}

/// The paper's Lite table shape: success %, median and delta t per tier for each method,
/// then the ablation block (delta success in pp, lost:gained, McNemar p).
pub fn lite_table(summary: &Summary) -> String {
    let (methods, ablations) = rows(summary);
    let mut out = String::new();
    let _ = write!(out, "| method |");
    for t in &summary.tiers {
        let _ = write!(out, " {t} succ. | med. | Δt |");
    }
    let _ = write!(out, "\n|---|");
    for _ in &summary.tiers {
        let _ = write!(out, "---:|---:|---:|");
    }
    out.push('\n');
    for c in &methods {
        let _ = write!(out, "| {} |", c.label());
        for t in &summary.tiers {
            match summary.cell(*t, c) {
                Some(cell) => {
                    let _ = write!(
                        out,
                        " {:.1} | {} | {} |",
                        100.0 * cell.success_rate,
                        s(cell.median_s),
                        signed(cell.delta_t_s)
                    );
                }
                None => out.push_str(" -- | -- | -- |"),
            }
        }
        out.push('\n');
    }
    if ablations.is_empty() {
        return out;
    }
    let _ = write!(
        out,
        "\n*Ablations*: Δ success (pp) vs HEROIC on the same seeds, episodes lost:gained, exact McNemar p\n\n| ablation |"
    );
    for t in &summary.tiers {
        let _ = write!(out, " {t} Δ | lost:gained | p |");
    }
    let _ = write!(out, "\n|---|");
    for _ in &summary.tiers {
        let _ = write!(out, "---:|---:|---:|");
    }
    out.push('\n');
    for c in &ablations {
        let _ = write!(out, "| {} |", c.label());
        for t in &summary.tiers {
            let Some(cell) = summary.cell(*t, c) else {
                out.push_str(" -- | -- | -- |");
                continue;
            };
            let (Some(delta), Some(lost), Some(gained)) =
                (cell.paired_delta_pp, cell.lost, cell.gained)
            else {
                out.push_str(" -- | -- | -- |");
                continue;
            };
            let _ = write!(
                out,
                " {delta:+.1} | {lost}:{gained} | {} |",
                p(cell.p_mcnemar)
            );
        }
        out.push('\n');
    }
    out
}

/// The paper's full-stack table shape: success rate per tier and the unweighted mean.
pub fn full_table(summary: &Summary) -> String {
    let (methods, _) = rows(summary);
    let mut out = String::from("| method |");
    for t in &summary.tiers {
        let _ = write!(out, " {t} |");
    }
    out.push_str(" avg. |\n|---|");
    for _ in 0..=summary.tiers.len() {
        out.push_str("---:|");
    }
    out.push('\n');
    for c in &methods {
        let _ = write!(out, "| {} |", c.label());
        let mut rates = Vec::new();
        for t in &summary.tiers {
            match summary.cell(*t, c) {
                Some(cell) => {
                    rates.push(cell.success_rate);
                    let _ = write!(out, " {:.2} |", cell.success_rate);
                }
                None => out.push_str(" -- |"),
            }
        }
        let mean = rates.iter().sum::<f64>() / rates.len().max(1) as f64;
        let _ = writeln!(out, " {mean:.2} |");
    }
    out
}

/// Per cell: n, success with its 95% interval, the paired tests, the team's claim.
pub fn statistics_table(summary: &Summary) -> String {
    let mut out = String::from(
        "| tier | condition | n | success | 95% CI | median s | Δt | lost:gained | McNemar p | least-favourable p | sign-flip p | declared | false MC / MC | identified |\n|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for c in &summary.cells {
        let ci = c.success_ci95.map_or("--".into(), |(lo, hi)| {
            format!("{:.1}-{:.1}", 100.0 * lo, 100.0 * hi)
        });
        let lg = c
            .lost
            .zip(c.gained)
            .map_or("--".into(), |(l, g)| format!("{l}:{g}"));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {}/{} | {} |",
            c.tier,
            c.condition.label(),
            c.n,
            100.0 * c.success_rate,
            ci,
            s(c.median_s),
            signed(c.delta_t_s),
            lg,
            p(c.p_mcnemar),
            p(c.p_mcnemar_least_favourable),
            p(c.p_sign_flip),
            c.declared,
            c.successes,
            c.false_declarations,
            c.mission_complete_messages,
            c.identified
        );
    }
    out
}

/// Failures by cause, per cell.
pub fn failure_table(summary: &Summary) -> String {
    let mut out = String::from("| tier | condition | failures |");
    for cause in FailureCause::ALL {
        let _ = write!(out, " {} |", cause.name());
    }
    out.push_str("\n|---|---|---:|");
    for _ in FailureCause::ALL {
        out.push_str("---:|");
    }
    out.push('\n');
    for c in &summary.cells {
        let failures = c.n - c.successes;
        let _ = write!(out, "| {} | {} | {failures} |", c.tier, c.condition.label());
        for cause in FailureCause::ALL {
            let _ = write!(
                out,
                " {} |",
                c.failure_causes.get(&cause).copied().unwrap_or(0)
            );
        }
        out.push('\n');
    }
    out
}

/// Ours beside the paper's: Lite success and median per method, the ablations' delta and
/// lost:gained, or (`full`) the full-stack success rates.
pub fn paper_table(summary: &Summary, paper: &PaperResults, full: bool) -> String {
    let mut out = String::new();
    if full {
        out.push_str("| tier | method | ours | paper |\n|---|---|---:|---:|\n");
    } else {
        out.push_str("| tier | condition | ours succ. % | paper succ. % | ours med. s | paper med. s | ours lost:gained | paper lost:gained |\n|---|---|---:|---:|---:|---:|---:|---:|\n");
    }
    for c in &summary.cells {
        let row = paper_row(c, paper, full);
        out.push_str(&row);
    }
    out
}

fn paper_row(c: &CellSummary, paper: &PaperResults, full: bool) -> String {
    let (tier, label) = (c.tier, c.condition.label());
    if full {
        let theirs = paper
            .full(tier, c.condition.method)
            .filter(|_| c.condition.ablation.is_none());
        return format!(
            "| {tier} | {label} | {:.2} | {} |\n",
            c.success_rate,
            theirs.map_or("--".into(), |v| format!("{v:.2}"))
        );
    }
    let lg = c
        .lost
        .zip(c.gained)
        .map_or("--".into(), |(l, g)| format!("{l}:{g}"));
    match c.condition.ablation {
        None => {
            let theirs = paper.lite(tier, c.condition.method);
            format!(
                "| {tier} | {label} | {:.1} | {} | {} | {} | {lg} | -- |\n",
                100.0 * c.success_rate,
                theirs.map_or("--".into(), |t| format!("{:.1}", t.0)),
                s(c.median_s),
                theirs.map_or("--".into(), |t| format!("{:.0}", t.1)),
            )
        }
        Some(a) => {
            let theirs = paper.ablation(tier, a);
            format!(
                "| {tier} | {label} | {:.1} | -- | {} | -- | {lg} | {} |\n",
                100.0 * c.success_rate,
                s(c.median_s),
                theirs.map_or("--".into(), |t| format!("{}:{}", t.1, t.2)),
            )
        }
    }
}

/// Long-format CSV: one row per tier and condition.
pub fn csv(summary: &Summary) -> String {
    let mut out = String::from("tier,method,ablation,n,not_scored,successes,success_rate,ci95_low,ci95_high,median_s,delta_t_s,lost,gained,p_mcnemar,p_mcnemar_least_favourable,p_sign_flip,declared,false_declarations,mission_complete_messages,identified");
    for cause in FailureCause::ALL {
        let _ = write!(out, ",{}", cause.name());
    }
    out.push('\n');
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    let int = |v: Option<u64>| v.map_or(String::new(), |v| v.to_string());
    for c in &summary.cells {
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            c.tier,
            c.condition.method,
            c.condition.ablation.map_or("", |a| a.name()),
            c.n,
            c.not_scored,
            c.successes,
            c.success_rate,
            opt(c.success_ci95.map(|x| x.0)),
            opt(c.success_ci95.map(|x| x.1)),
            opt(c.median_s),
            opt(c.delta_t_s),
            int(c.lost),
            int(c.gained),
            opt(c.p_mcnemar),
            opt(c.p_mcnemar_least_favourable),
            opt(c.p_sign_flip),
            c.declared,
            c.false_declarations,
            c.mission_complete_messages,
            c.identified
        );
        for cause in FailureCause::ALL {
            let _ = write!(
                out,
                ",{}",
                c.failure_causes.get(&cause).copied().unwrap_or(0)
            );
        }
        out.push('\n');
    }
    out
}
