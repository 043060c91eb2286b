//! `--record`: a mission recorded to .rrd decodes with the rerun SDK's own decoder and has
//! the documented entity paths; its .events beside it replays to the same hash; a run
//! killed with SIGKILL mid-mission leaves files that still decode and replay.
#![cfg(feature = "rerun")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use common::{heroic, stderr, stdout};
use rerun::external::re_log_encoding::rrd::DecoderApp;
use rerun::log::{Chunk, LogMsg};

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("record-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A mission file: disaster seed 3, lite, `budget_s`, an operator message at 30 s.
fn mission_file(dir: &Path, budget_s: f32) -> PathBuf {
    let path = dir.join("mission.toml");
    std::fs::write(
        &path,
        format!("tier = \"disaster\"\nseed = 3\nmode = \"lite\"\nbudget_s = {budget_s}\n\n[[say]]\nt_s = 30.0\ntext = \"search the north-east corner first\"\n"),
    )
    .unwrap();
    path
}

/// Every entity path in the recording (not the blueprint), the recording's message count,
/// and whether the decoder stopped at a cut-off tail.
fn decode(path: &Path) -> (BTreeSet<String>, usize, bool) {
    let (paths, messages, cut, _) = decode_rows(path);
    (paths, messages, cut)
}

/// [`decode`], and the timed (not static) rows per entity path: a static chunk alone (a
/// grid's format, a marker's colour) says nothing of what the mission logged over time.
fn decode_rows(path: &Path) -> (BTreeSet<String>, usize, bool, BTreeMap<String, usize>) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut paths = BTreeSet::new();
    let mut timed = BTreeMap::new();
    let (mut messages, mut cut) = (0, false);
    for msg in DecoderApp::decode_lazy(file) {
        match msg {
            Ok(LogMsg::ArrowMsg(store, arrow)) => {
                if store.kind() != rerun::StoreKind::Recording {
                    continue;
                }
                messages += 1;
                let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
                paths.insert(chunk.entity_path().to_string());
                if !chunk.is_static() {
                    *timed.entry(chunk.entity_path().to_string()).or_insert(0) += chunk.num_rows();
                }
            }
            Ok(_) => {}
            Err(_) => {
                cut = true;
                break;
            }
        }
    }
    (paths, messages, cut, timed)
}

const DOCUMENTED: [&str; 12] = [
    "/world",
    "/world/scene",
    "/world/search_disk",
    "/world/uav",
    "/world/ugv/body",
    "/world/trajectories/uav",
    "/world/beliefs/uav/posterior",
    "/world/beliefs/ugv/rays",
    "/world/beliefs/uav/leads",
    "/log/messages",
    "/log/agents",
    "/log/outcome",
];

#[test]
fn a_recorded_mission_decodes_with_the_documented_paths_and_replays() {
    let d = dir("whole");
    let rrd = d.join("m.rrd");
    let file = mission_file(&d, 120.0);
    let out = heroic(&[
        "run",
        "--mission",
        file.to_str().unwrap(),
        "--quiet",
        "--record",
        rrd.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (paths, messages, cut, timed) = decode_rows(&rrd);
    assert!(!cut, "a finished recording decodes to its end");
    assert!(messages > 20, "{messages} messages");
    for p in DOCUMENTED {
        assert!(paths.contains(p), "{p} missing from {paths:?}");
    }
    // The timed streams, at the default rates over the 120 s budget (or to T*): a pose a
    // second, a belief sample every 10 s and at the end.
    let rows = |p: &str| timed.get(p).copied().unwrap_or(0);
    let seconds = 120;
    assert!(rows("/world/uav") >= 10, "{timed:?}");
    for p in [
        "/world/trajectories/uav",
        "/world/beliefs/uav/posterior",
        "/world/beliefs/ugv/rays",
        "/world/beliefs/uav/leads",
        "/log/messages",
    ] {
        assert!(rows(p) >= 2, "{p}: {} timed rows of {timed:?}", rows(p));
    }
    assert!(rows("/world/uav") <= seconds + 2, "{timed:?}");
    let events = d.join("m.events");
    assert!(stdout(&out).contains("recorded"), "{}", stdout(&out));
    let replay = heroic(&["replay", events.to_str().unwrap()]);
    assert!(
        replay.status.success(),
        "{}{}",
        stdout(&replay),
        stderr(&replay)
    );
    assert!(
        stdout(&replay).contains("replay: reproduced"),
        "{}",
        stdout(&replay)
    );
}

/// Starts a recording run of a mission that will not end soon (random search on the
/// warehouse tier, a day's budget): the first of `seeds` still running after a few flushes
/// is killed with SIGKILL (`Child::kill` on Unix). Returns the killed run's folder.
fn kill_mid_mission(name: &str, seeds: std::ops::Range<u64>) -> PathBuf {
    for seed in seeds {
        let d = dir(&format!("{name}-{seed}"));
        let file = d.join("mission.toml");
        std::fs::write(
            &file,
            format!("tier = \"warehouse\"\nseed = {seed}\nmode = \"lite\"\nmethod = \"random\"\nbudget_s = 86000.0\n"),
        )
        .unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_heroic"))
            .args([
                "run",
                "--mission",
                file.to_str().unwrap(),
                "--quiet",
                "--record",
            ])
            .arg(d.join("m.rrd"))
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Past two flushes (every 2 s of wall time), then SIGKILL.
        let started = Instant::now();
        while started.elapsed() < Duration::from_millis(5500) && child.try_wait().unwrap().is_none()
        {
            std::thread::sleep(Duration::from_millis(100));
        }
        if child.try_wait().unwrap().is_some() {
            continue; // this one ended (a success): try the next seed
        }
        child.kill().unwrap();
        child.wait().unwrap();
        return d;
    }
    panic!("every mission ended before it could be killed");
}

/// The Rerun CLI of the SDK's version (`pip install rerun-sdk==0.36.3`; CI installs it)
/// loads the recording as the viewer does (`rerun rrd verify`). Skipped, with a line saying
/// so, where no `rerun` of that version is on the PATH.
#[test]
fn the_rerun_viewer_of_the_matching_version_loads_the_recording() {
    let version = Command::new("rerun").arg("--version").output();
    let Some(version) = version.ok().filter(|o| o.status.success()) else {
        eprintln!("skipped: no `rerun` on the PATH (pip install rerun-sdk==0.36.3)");
        return;
    };
    let version = String::from_utf8_lossy(&version.stdout).into_owned();
    if !version.contains(" 0.36.3 ") {
        eprintln!("skipped: `rerun` is not 0.36.3: {version}");
        return;
    }
    let d = dir("verify");
    let rrd = d.join("m.rrd");
    let file = mission_file(&d, 60.0);
    let out = heroic(&[
        "run",
        "--mission",
        file.to_str().unwrap(),
        "--quiet",
        "--record",
        rrd.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let verify = Command::new("rerun")
        .args(["rrd", "verify"])
        .arg(&rrd)
        .output()
        .unwrap();
    let said = format!("{}{}", stdout(&verify), stderr(&verify));
    assert!(
        verify.status.success() && said.contains("verified without error"),
        "{said}"
    );
}

#[test]
fn a_killed_recording_still_decodes_and_replays() {
    let d = kill_mid_mission("killed", 0..8);
    let (paths, messages, _) = decode(&d.join("m.rrd"));
    assert!(messages > 5, "{messages} messages decode");
    assert!(
        paths.contains("/world/scene") && paths.contains("/log/messages"),
        "{paths:?}"
    );
    let replay = heroic(&["replay", d.join("m.events").to_str().unwrap()]);
    let text = stdout(&replay);
    assert!(replay.status.success(), "{text}{}", stderr(&replay));
    assert!(
        text.contains("cut off") && text.contains("reproduced"),
        "{text}"
    );
}

#[test]
fn a_full_mode_recording_has_the_cameras_and_replays() {
    let d = dir("full");
    let rrd = d.join("m.rrd");
    let file = d.join("mission.toml");
    std::fs::write(
        &file,
        "tier = \"forest\"\nseed = 2\nmode = \"full\"\nbudget_s = 6.0\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_heroic"))
        .args([
            "run",
            "--mission",
            file.to_str().unwrap(),
            "--quiet",
            "--record",
        ])
        .arg(&rrd)
        .output()
        .unwrap();
    if !out.status.success() && stderr(&out).contains("GPU") {
        eprintln!(
            "skipped: no GPU adapter (lavapipe missing): {}",
            stderr(&out)
        );
        return;
    }
    assert!(out.status.success(), "{}", stderr(&out));
    let (paths, _, _) = decode(&rrd);
    for p in [
        "/world/cameras/uav",
        "/world/cameras/uav/colour",
        "/world/cameras/ugv/depth",
        "/world/cameras/ugv/detections",
    ] {
        assert!(paths.contains(p), "{p} missing from {paths:?}");
    }
    // A full-mode mission replays too: rendering on the same device is deterministic.
    let replay = heroic(&["replay", d.join("m.events").to_str().unwrap()]);
    assert!(
        replay.status.success(),
        "{}{}",
        stdout(&replay),
        stderr(&replay)
    );
    assert!(
        stdout(&replay).contains("replay: reproduced"),
        "{}",
        stdout(&replay)
    );
}
