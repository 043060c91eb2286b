//! What `heroic eval` writes into its directory besides `episodes.jsonl`: `tables.md` (the
//! paper's table shapes and ours beside its numbers), `summary.json`, `summary.csv` (long
//! format), `provenance.json`, and PNG plots under `plots/`.

use std::path::Path;

use serde::Serialize;

use crate::error::{InputError, Result};
use crate::scene::Tier;

use super::paper::PaperResults;
use super::provenance::Provenance;
use super::record::{Condition, EpisodeRecord};
use super::report;
use super::summary::Summary;

/// Writes `text` to `dir/name`, naming the file in an error.
fn write(dir: &Path, name: &str, text: &str) -> Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|source| InputError::Io { path, source }.into())
}

/// `summary.json`: the statistics and every run's provenance.
#[derive(Serialize)]
struct SummaryFile<'a> {
    format_version: u32,
    provenance: &'a [Provenance],
    summary: &'a Summary,
}

/// Appends `run` to `dir/provenance.json` and returns every entry.
pub fn record_provenance(dir: &Path, run: Provenance) -> Result<Vec<Provenance>> {
    let path = dir.join("provenance.json");
    let mut all: Vec<Provenance> = match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text).map_err(|e| InputError::Parse {
            path: path.clone(),
            message: e.to_string(),
        })?,
        Err(_) => Vec::new(),
    };
    all.push(run);
    let text = serde_json::to_string_pretty(&all).map_err(|e| InputError::Parse {
        path: path.clone(),
        message: e.to_string(),
    })?;
    write(dir, "provenance.json", &text)?;
    Ok(all)
}

/// The tables of `summary` as one Markdown document.
pub fn tables_markdown(summary: &Summary, provenance: &[Provenance], full: bool) -> String {
    let mut md = String::from("# HEROIC evaluation\n\n");
    for p in provenance {
        md.push_str(&format!(
            "- run: `{}` at commit {} on {} ({})\n",
            p.command, p.commit, p.machine, p.config
        ));
    }
    md.push_str(&format!(
        "- episodes scored: {}; event-log digest {}\n\n",
        summary.episodes, summary.digest
    ));
    if full {
        md.push_str("## Success per tier (the paper's full-stack table)\n\n");
        md.push_str(&report::full_table(summary));
    } else {
        md.push_str("## Lite table (success %, median time-to-find s, Δt = HEROIC median minus the method's)\n\n");
        md.push_str(&report::lite_table(summary));
        md.push_str("\n## Success per tier and the unweighted mean\n\n");
        md.push_str(&report::full_table(summary));
    }
    md.push_str("\n## Statistics and the team's claim\n\n");
    md.push_str(&report::statistics_table(summary));
    md.push_str("\n## Failure causes\n\n");
    md.push_str(&report::failure_table(summary));
    if let Some(paper) = PaperResults::builtin() {
        md.push_str("\n## Beside the paper's numbers\n\n");
        md.push_str(&report::paper_table(summary, &paper, full));
    }
    md
}

/// Summarises `records` over `tiers` and `conditions` and writes every output into `dir`.
pub fn write_outputs(
    dir: &Path,
    records: &[EpisodeRecord],
    tiers: &[Tier],
    conditions: &[Condition],
    provenance: &[Provenance],
    full: bool,
) -> Result<Summary> {
    let summary = Summary::new(records, tiers, conditions);
    write(
        dir,
        "tables.md",
        &tables_markdown(&summary, provenance, full),
    )?;
    write(dir, "summary.csv", &report::csv(&summary))?;
    let json = serde_json::to_string_pretty(&SummaryFile {
        format_version: super::EPISODE_FORMAT_VERSION,
        provenance,
        summary: &summary,
    })
    .map_err(|e| InputError::Parse {
        path: dir.join("summary.json"),
        message: e.to_string(),
    })?;
    write(dir, "summary.json", &json)?;
    super::figures::write_plots(dir, records, &summary)?;
    Ok(summary)
}
