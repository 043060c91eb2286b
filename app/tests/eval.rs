//! `heroic eval` as a cluster user drives it: a sweep in three shards merged gives the
//! same tables and digest as one run; an interrupted sweep resumes; bad input fails with
//! one line and exit code 2.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{heroic, stderr};

/// A fresh directory for one test.
fn fresh(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("eval")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The sweep every test runs: two tiers, three seeds, two methods and one ablation.
const SWEEP: [&str; 8] = [
    "--tiers",
    "standard,disaster",
    "--seeds",
    "0..3",
    "--methods",
    "heroic,random",
    "--ablations",
    "no_air_role_switch",
];

fn eval(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["eval"];
    args.extend(SWEEP);
    args.extend(["--jobs", "2", "--out", out.to_str().unwrap()]);
    args.extend(extra);
    let o = heroic(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    o
}

/// The digest line of a directory's tables.
fn digest(dir: &Path) -> String {
    let md = std::fs::read_to_string(dir.join("tables.md")).unwrap();
    md.lines()
        .find_map(|l| l.split("event-log digest ").nth(1))
        .unwrap()
        .trim()
        .to_string()
}

#[test]
fn three_shards_merged_match_one_run_and_a_cut_run_resumes() {
    let whole = fresh("whole");
    eval(&whole, &[]);
    let csv = std::fs::read_to_string(whole.join("summary.csv")).unwrap();
    // 2 tiers x 3 conditions, a header.
    assert_eq!(csv.lines().count(), 7, "{csv}");
    let lines = std::fs::read_to_string(whole.join("episodes.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 18);
    for field in [
        "\"tier\"",
        "\"seed\"",
        "\"method\"",
        "\"ablation\"",
        "\"success\"",
        "\"time_to_find_s\"",
        "\"declared\"",
        "\"false_declarations\"",
        "\"failure_cause\"",
    ] {
        assert!(lines.contains(field), "{field}");
    }

    let shards: Vec<PathBuf> = (0..3).map(|k| fresh(&format!("shard{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        eval(dir, &["--shard", &format!("{k}/3")]);
    }
    let merged = fresh("merged");
    let mut args = vec!["eval", "merge"];
    args.extend(shards.iter().map(|d| d.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = heroic(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(digest(&merged), digest(&whole));
    assert_eq!(
        std::fs::read_to_string(merged.join("summary.csv")).unwrap(),
        csv
    );

    // Cut the log mid-line, as a killed run leaves it: the rerun does only what is missing.
    let cut = fresh("cut");
    let keep: String = lines.lines().take(7).map(|l| format!("{l}\n")).collect();
    std::fs::write(cut.join("episodes.jsonl"), format!("{keep}{{\"format_vers")).unwrap();
    let o = eval(&cut, &[]);
    assert!(stderr(&o).contains("7 already in"), "{}", stderr(&o));
    assert_eq!(digest(&cut), digest(&whole));
    assert_eq!(
        std::fs::read_to_string(cut.join("summary.csv")).unwrap(),
        csv
    );
}

#[test]
fn bad_sweeps_fail_with_one_line() {
    let dir = fresh("bad");
    let out = dir.to_str().unwrap();
    for (args, word) in [
        (vec!["eval", "--seeds", "5..5", "--out", out], "seeds"),
        (
            vec!["eval", "--methods", "dijkstra", "--out", out],
            "dijkstra",
        ),
        (
            vec!["eval", "--ablations", "no_wings", "--out", out],
            "no_wings",
        ),
        (vec!["eval", "--shard", "3/3", "--out", out], "shard"),
        (vec!["eval", "--tiers", "moon", "--out", out], "moon"),
        (vec!["eval", "--seeds", "0..1"], "--out"),
    ] {
        let o = heroic(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(word), "{args:?}: {err}");
    }
}

/// A resumed directory must hold one sweep: full-mode episodes are not added to lite ones,
/// and shards that disagree on an episode do not merge.
#[test]
fn a_sweep_stays_one_sweep() {
    let lite = fresh("one-sweep");
    let small = |dir: &Path, extra: &[&str]| {
        let mut args = vec![
            "eval",
            "--tiers",
            "forest",
            "--seeds",
            "0..1",
            "--methods",
            "random",
        ];
        args.extend(["--out", dir.to_str().unwrap()]);
        args.extend(extra);
        heroic(&args)
    };
    let o = small(&lite, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = small(&lite, &["--full"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("lite mode"), "{}", stderr(&o));

    // A copy of the shard whose one episode claims another event log.
    let forged = fresh("one-sweep-forged");
    let text = std::fs::read_to_string(lite.join("episodes.jsonl")).unwrap();
    let line = text.lines().next().unwrap();
    let mut record: serde_json::Value = serde_json::from_str(line).unwrap();
    record["log_hash"] = "0123456789abcdef".into();
    std::fs::write(forged.join("episodes.jsonl"), format!("{record}\n")).unwrap();
    let merged = fresh("one-sweep-merged");
    let o = heroic(&[
        "eval",
        "merge",
        lite.to_str().unwrap(),
        forged.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("differs"), "{}", stderr(&o));
}
