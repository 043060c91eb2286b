//! The `heroic` binary, driven as a new user would: the paper's law examples, scene files
//! that round-trip, and bad input that fails with one line and exit code 2.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

mod common;
use common::{heroic, stderr, stdout};

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The R_max line of `heroic law`.
fn r_max(brief: &str) -> String {
    let o = heroic(&["law", brief]);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
        .lines()
        .find(|l| l.starts_with("R_max"))
        .unwrap()
        .to_string()
}

fn blind_bit(brief: &str) -> char {
    let o = heroic(&["law", brief]);
    let out = stdout(&o);
    let line = out.lines().find(|l| l.starts_with("blind bit")).unwrap();
    line.chars().nth(13).unwrap()
}

#[test]
fn law_prints_the_papers_numbers() {
    assert!(r_max("find the church").contains("122.2 m"));
    assert!(r_max("find the person standing in the field").contains("13.8 m"));
    assert!(r_max("find the person, 55% visible in the rubble").contains("7.6 m"));
    assert!(r_max("find the person, 30% visible").contains("4.2 m"));
}

#[test]
fn blind_bit_follows_each_tiers_brief() {
    use heroic_engine::scene::{Scene, Tier};
    for tier in Tier::ALL {
        for seed in 0..4 {
            let scene = Scene::generate(tier, seed).unwrap();
            let expected = match tier {
                Tier::Standard | Tier::Forest => '0',
                _ => '1',
            };
            assert_eq!(
                blind_bit(&scene.mission),
                expected,
                "{tier} {seed}: {}",
                scene.mission
            );
        }
    }
}

#[test]
fn law_json_is_machine_readable() {
    let o = heroic(&["law", "--json", "find the hut in the forest"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["law"]["blind"], false);
    assert_eq!(v["role"], "searcher");
}

#[test]
fn scene_files_are_deterministic_and_round_trip() {
    let a = tmp("farm3a.json");
    let b = tmp("farm3b.json");
    let png = tmp("farm3.png");
    for out in [&a, &b] {
        let o = heroic(&[
            "scene",
            "--tier",
            "farm",
            "--seed",
            "3",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let o = heroic(&[
        "scene",
        "--in",
        a.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let toml = tmp("farm3.toml");
    let o = heroic(&[
        "scene",
        "--in",
        a.to_str().unwrap(),
        "--out",
        toml.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let back = tmp("farm3c.json");
    let o = heroic(&[
        "scene",
        "--in",
        toml.to_str().unwrap(),
        "--out",
        back.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&back).unwrap());
}

/// Asserts a one-line error naming `needle` and exit code 2.
fn fails_with(args: &[&str], needle: &str) {
    let o = heroic(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    fails_with(&["scene", "--tier", "moon"], "unknown tier 'moon'");
    fails_with(
        &["scene", "--tier", "farm", "--seed", "-3"],
        "non-negative integer, got '-3'",
    );
    fails_with(&["law", "find the thing over there"], "names no goal");
    fails_with(
        &["scene", "--in", "/nonexistent/scene.json"],
        "/nonexistent/scene.json",
    );

    let good = tmp("disaster1.json");
    let o = heroic(&[
        "scene",
        "--tier",
        "disaster",
        "--seed",
        "1",
        "--out",
        good.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let text = std::fs::read_to_string(&good).unwrap();

    let truncated = tmp("truncated.json");
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    fails_with(
        &["scene", "--in", truncated.to_str().unwrap()],
        "truncated.json",
    );

    let malformed = tmp("malformed.json");
    std::fs::write(
        &malformed,
        text.replacen("\"tier\": \"disaster\"", "\"tier\": 7", 1),
    )
    .unwrap();
    fails_with(
        &["scene", "--in", malformed.to_str().unwrap()],
        "malformed.json",
    );

    // A brief whose goal the table lacks: without a language model, the table's error
    // and how to have a model size the goal.
    let turbine = tmp("turbine.json");
    let brief = text.lines().find(|l| l.contains("\"mission\"")).unwrap();
    std::fs::write(
        &turbine,
        text.replacen(brief, "  \"mission\": \"Find the wind turbine.\",", 1),
    )
    .unwrap();
    fails_with(
        &["run", "--lite", "--in", turbine.to_str().unwrap()],
        "--planner openai|smollm2 to have a language model estimate its height",
    );

    let negative = tmp("negative.json");
    std::fs::write(
        &negative,
        text.replacen("\"radius_m\": 40.0", "\"radius_m\": -40.0", 1),
    )
    .unwrap();
    fails_with(
        &["scene", "--in", negative.to_str().unwrap()],
        "search_disk.radius_m",
    );
}

#[test]
fn preview_describes_the_default_mission() {
    let out = tmp("preview");
    let o = heroic(&["preview", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("disaster seed 7"), "{text}");
    assert!(text.contains("blind bit    1"), "{text}");
    assert!(out.join("disaster-7.png").exists());
}

#[test]
fn render_writes_the_three_pictures_and_the_pose() {
    let out = tmp("render-forest");
    let o = heroic(&[
        "render",
        "--tier",
        "forest",
        "--seed",
        "2",
        "--agent",
        "both",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for agent in ["uav", "ugv"] {
        for file in ["color.png", "depth.png", "ids.png"] {
            let bytes = std::fs::read(out.join(agent).join(file)).unwrap();
            assert!(bytes.starts_with(b"\x89PNG"), "{agent}/{file}");
        }
        let meta: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join(agent).join("frame.json")).unwrap())
                .unwrap();
        assert!((meta["intrinsics"]["fy_px"].as_f64().unwrap() - 244.3).abs() < 1e-3);
    }
}

#[test]
fn without_an_adapter_the_error_names_the_fix_and_the_law_still_works() {
    let o = Command::new(env!("CARGO_BIN_EXE_heroic"))
        .args([
            "render",
            "--tier",
            "disaster",
            "--out",
            tmp("noadapter").to_str().unwrap(),
        ])
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(err.contains("lite mode"), "{err}");
    let o = Command::new(env!("CARGO_BIN_EXE_heroic"))
        .args(["law", "find the person trapped in the collapsed house"])
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    assert!(o.status.success());
}

#[test]
fn render_rejects_times_it_cannot_show() {
    fails_with(&["render", "--tier", "farm", "--t", "901"], "--t 901");
    fails_with(&["render", "--tier", "farm", "--t", "-1"], "--t -1");
    fails_with(&["render", "--tier", "farm", "--t", "inf"], "--t inf");
    fails_with(&["render", "--tier", "farm", "--width", "0"], "--width");
}

#[test]
fn run_prints_a_transcript_and_json_is_reproducible() {
    let o = heroic(&["run", "--tier", "forest", "--seed", "1", "--lite"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("[POSITION]"), "{text}");
    assert!(text.contains("SUCCESS") || text.contains("FAILURE"));
    assert!(text.contains("claim: declared "), "{text}");
    assert!(
        text.contains("[MISSION COMPLETE] messages; identified "),
        "{text}"
    );
    let a = heroic(&[
        "run", "--tier", "disaster", "--seed", "4", "--lite", "--json",
    ]);
    let b = heroic(&[
        "run", "--tier", "disaster", "--seed", "4", "--lite", "--json",
    ]);
    let va: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    let vb: serde_json::Value = serde_json::from_slice(&b.stdout).unwrap();
    assert_eq!(va["event_log_hash"], vb["event_log_hash"]);
    assert!(va["outcome"]["success"].is_boolean());
    assert_eq!(va["outcome"]["format_version"], 4);
    let cause = &va["outcome"]["failure_cause"];
    assert!(
        cause.is_null() == va["outcome"]["success"].as_bool().unwrap(),
        "{cause}"
    );
    for flag in ["declared", "identified"] {
        assert!(
            va["outcome"][flag].is_boolean(),
            "{flag}: {}",
            va["outcome"]
        );
    }
    for count in ["false_declarations", "mission_complete_messages"] {
        assert!(va["outcome"][count].is_u64(), "{count}: {}", va["outcome"]);
    }
    fails_with(
        &["run", "--tier", "farm", "--method", "vlfm2"],
        "unknown method",
    );
    fails_with(
        &["run", "--tier", "farm", "--lite", "--say", "soon"],
        "--say",
    );
}

/// `--all-tiers` runs the table over the six tiers, each row with the team's claim beside
/// success.
#[test]
fn the_lite_table_scores_the_claim_on_all_six_tiers() {
    let o = heroic(&[
        "bench",
        "mission",
        "--table-only",
        "--all-tiers",
        "--lite-seeds",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("declared identified        false/MC"), "{out}");
    for tier in [
        "standard",
        "forest",
        "disaster",
        "warehouse",
        "hiker",
        "farm",
    ] {
        let rows = out.lines().filter(|l| l.starts_with(tier)).count();
        assert_eq!(rows, 3, "{tier}: {out}");
    }
}

/// The Lite table's digest of every episode's event log is the same on one thread and on
/// three (an episode is a pure function of its inputs, whoever runs it, in any order). The
/// engine's `eval::table` tests check the same on the runs themselves; this one, the CLI.
#[test]
fn the_lite_table_digest_does_not_depend_on_the_thread_count() {
    let digest = |threads: &str| {
        let o = heroic(&[
            "bench",
            "mission",
            "--table-only",
            "--lite-seeds",
            "1",
            "--digest",
            "--threads",
            threads,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = stdout(&o);
        assert!(out.contains(&format!("on {threads} threads")), "{out}");
        out.lines()
            .find_map(|l| l.strip_prefix("event logs: digest "))
            .map(|l| l.split_whitespace().next().unwrap_or_default().to_string())
            .unwrap()
    };
    let one = digest("1");
    assert_eq!(one.len(), 16, "{one}");
    assert_eq!(digest("3"), one);
    let o = heroic(&["bench", "mission", "--table-only", "--threads", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--threads"), "{}", stderr(&o));
}

/// A reader that stops early (`heroic run | head -2`) ends the run quietly: no panic on
/// the broken pipe (regression: `println!` panicked with "failed printing to stdout").
#[test]
fn a_closed_pipe_ends_the_run_without_a_panic() {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_heroic"))
        .args(["run", "--tier", "standard", "--seed", "0", "--lite"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The read end is dropped here: every later write meets a closed pipe.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
}
