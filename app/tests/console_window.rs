//! The real console window, started as a user would, under Xvfb (a virtual X display):
//! it opens on a live disaster mission, runs a few seconds, writes a screenshot and closes.
//! `scripts/install-deps` installs Xvfb; CI runs this.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

fn have(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn the_console_opens_under_xvfb_runs_and_takes_a_screenshot() {
    assert!(
        have("xvfb-run"),
        "xvfb-run is missing: run scripts/install-deps (Debian packages xvfb xauth)"
    );
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("console-window");
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("console.png");
    let _ = std::fs::remove_file(&shot);
    let o = Command::new("timeout")
        .args(["300", "xvfb-run", "-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_heroic"))
        .args(["gui", "--exit-after", "8", "--frame-log", "--screenshot"])
        .arg(&shot)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "the console failed: {err}");
    assert!(
        err.contains("console: overall"),
        "no frame-time summary: {err}"
    );
    let image = image::open(&shot).unwrap().to_rgba8();
    assert_eq!((image.width(), image.height()), (1280, 800));
    let mut colours: Vec<[u8; 4]> = image.pixels().step_by(11).map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() > 200,
        "the screenshot looks blank ({} colours)",
        colours.len()
    );
}

#[test]
fn gui_arguments_are_checked() {
    let heroic = env!("CARGO_BIN_EXE_heroic");
    for (args, needle) in [
        (&["gui", "--speed", "500"][..], "--speed"),
        (&["gui", "--tier", "moon"][..], "moon"),
        (&["gui", "--screenshot", "x.png"][..], "--exit-after"),
        (&["gui", "--exit-after", "-3"][..], "-3"),
    ] {
        let o = Command::new(heroic).args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
}
