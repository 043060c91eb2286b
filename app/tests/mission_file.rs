//! A mission file (TOML) as a user drives it: `run` reads it and names it, flags override
//! it, `soak` takes its tier and method, and a bad file fails with one line naming the file
//! and the problem, exit code 2.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Output;

mod common;
use common::{heroic, stderr, stdout};

fn write(name: &str, body: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mission-file");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path
}

const FILE: &str = r#"
tier = "forest"
seed = 2
method = "lawnmower"
mode = "lite"
budget_s = 60.0

[faults]
drop = 0.2
"#;

fn hash_of(o: &Output) -> String {
    let out = stdout(o);
    out.split("event log ")
        .nth(1)
        .map(|s| s[..16].to_string())
        .unwrap_or_else(|| panic!("{out}"))
}

#[test]
fn run_reads_the_file_names_it_and_flags_override_it() {
    let path = write("forest.toml", FILE);
    let p = path.to_str().unwrap();
    let from_file = heroic(&["run", "--mission", p, "--quiet"]);
    assert!(from_file.status.success(), "{}", stderr(&from_file));
    assert!(stdout(&from_file).contains(&format!("mission file: {p}")));
    // The same mission spelt out in flags gives the same event log.
    let unbudgeted = write("forest-900.toml", &FILE.replace("budget_s = 60.0\n", ""));
    let same = heroic(&["run", "--mission", unbudgeted.to_str().unwrap(), "--quiet"]);
    let flags = heroic(&[
        "run",
        "--tier",
        "forest",
        "--seed",
        "2",
        "--method",
        "lawnmower",
        "--lite",
        "--drop",
        "0.2",
        "--quiet",
    ]);
    assert_eq!(hash_of(&flags), hash_of(&same));
    assert_ne!(
        hash_of(&flags),
        hash_of(&from_file),
        "the budget differs: 60 s in the file"
    );
    let json = heroic(&["run", "--mission", p, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["mission_file"], p);
    assert_eq!(
        (v["tier"].as_str(), v["seed"].as_u64()),
        (Some("forest"), Some(2))
    );
    assert_eq!(v["method"], "lawnmower");
    assert_eq!(
        v["outcome"]["ended_s"].as_f64().map(|t| t <= 60.0),
        Some(true)
    );
    // A flag overrides the file.
    let seed3 = heroic(&["run", "--mission", p, "--seed", "3", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&seed3.stdout).unwrap();
    assert_eq!(
        (v["seed"].as_u64(), v["method"].as_str()),
        (Some(3), Some("lawnmower"))
    );
    let heroic_method = heroic(&["run", "--mission", p, "--method", "heroic", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&heroic_method.stdout).unwrap();
    assert_eq!(v["method"], "heroic");
}

#[test]
fn soak_takes_the_files_tier_and_method() {
    let path = write("soak.toml", FILE);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mission-file-soak");
    let _ = std::fs::remove_dir_all(&dir);
    let o = heroic(&[
        "soak",
        "--mission",
        path.to_str().unwrap(),
        "--episodes",
        "10",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("1 tiers") && err.contains("lawnmower"),
        "{err}"
    );
    assert!(err.contains("[faults] are replaced"), "{err}");
    let md = std::fs::read_to_string(dir.join("soak.md")).unwrap();
    assert!(md.contains("Mission file:"), "{md}");
}

#[test]
fn a_bad_file_fails_with_one_line_naming_it() {
    for (name, body, word) in [
        (
            "typo.toml",
            "tier = \"forest\"\nmethd = \"heroic\"\n",
            "methd",
        ),
        (
            "drop.toml",
            "tier = \"forest\"\n[faults]\ndrop = 3.0\n",
            "drop",
        ),
        (
            "planner.toml",
            "tier = \"forest\"\n[planner]\nbackend = \"vllm\"\n",
            "scripted",
        ),
    ] {
        let path = write(name, body);
        let o = heroic(&[
            "run",
            "--mission",
            path.to_str().unwrap(),
            "--lite",
            "--quiet",
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name) && err.contains(word), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
    }
    let o = heroic(&["run", "--mission", "/nonexistent/m.toml", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/m.toml"));
}
