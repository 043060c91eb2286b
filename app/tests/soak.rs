//! `heroic soak` and the fault flags as a user drives them: a small soak writes its table,
//! log and curves and ends with zero panics, hung and incomplete episodes; `run` takes the
//! fault flags; bad fault values fail with one line naming the problem and exit code 2.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

mod common;
use common::{heroic, stderr, stdout};

#[test]
fn a_small_soak_reports_zero_failures_and_writes_its_files() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("soak-small");
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.to_str().unwrap();
    let o = heroic(&[
        "soak",
        "--episodes",
        "10",
        "--tiers",
        "forest",
        "--out",
        out,
    ]);
    let stdout = stdout(&o);
    assert!(o.status.success(), "{}\n{}", stdout, stderr(&o));
    for line in ["panics: 0", "hung: 0", "incomplete: 0", "| drop 50% | 1 |"] {
        assert!(stdout.contains(line), "{line:?} missing from:\n{stdout}");
    }
    let lines = std::fs::read_to_string(dir.join("soak.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 10, "one line per episode");
    for file in [
        "soak.md",
        "soak-drop.png",
        "soak-delay.png",
        "soak-find.png",
    ] {
        assert!(dir.join(file).exists(), "{file}");
    }
}

#[test]
fn run_takes_the_fault_flags_and_refuses_bad_ones_by_name() {
    let o = heroic(&[
        "run",
        "--tier",
        "forest",
        "--seed",
        "1",
        "--lite",
        "--quiet",
        "--drop",
        "30%",
        "--delay",
        "2",
        "--reorder",
        "--duplicate",
        "0.1",
        "--outage",
        "uav:10-60",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("event log"));
    for (flag, value, word) in [
        ("--drop", "1.5", "probability"),
        ("--delay", "-3", "seconds"),
        ("--outage", "operator:1-2", "ROBOT"),
        ("--outage", "ugv:50-10", "forward"),
    ] {
        let o = heroic(&["run", "--tier", "forest", "--lite", "--quiet", flag, value]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(
            err.contains(word) && err.lines().count() == 1,
            "{flag} {value}: {err}"
        );
    }
}
