//! Raw sensor export and recordings as a user drives them: `render --t` at a later sim
//! time, `run --frames` (full mode) and `run --record x.mcap`; depths checked as numbers
//! (the PNG's millimetres against the PFM's metres), not as pictures.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use heroic_engine::render::depth_export::{read_depth_mm_png, read_depth_pfm};
use heroic_engine::render::Gpu;

mod common;
use common::{heroic, stderr, stdout};

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("recording");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_dir_all(&path);
    path
}

fn gpu_or_skip() -> bool {
    match Gpu::headless() {
        Ok(_) => true,
        Err(e) => {
            println!("skipped: no GPU adapter ({e})");
            false
        }
    }
}

/// depth_mm.png equals round(1000 * depth_m) of depth_m.pfm wherever it holds a return;
/// returns the returns counted.
fn depths_agree(dir: &Path) -> usize {
    let mm = read_depth_mm_png(&dir.join("depth_mm.png")).unwrap();
    let m = read_depth_pfm(&dir.join("depth_m.pfm")).unwrap();
    assert_eq!((mm.width_px, mm.height_px), (m.width_px, m.height_px));
    let mut returns = 0;
    for (k, (mm, z)) in mm.pixels.iter().zip(&m.pixels).enumerate() {
        let expected = if *z > 0.0 && *z <= 65.535 {
            returns += 1;
            (1000.0 * z).round() as u16
        } else {
            0
        };
        assert_eq!(*mm, expected, "{}: pixel {k}, {z} m", dir.display());
    }
    returns
}

#[test]
fn render_at_a_later_time_writes_raw_depth_in_mm_and_m() {
    if !gpu_or_skip() {
        return;
    }
    let out = tmp("render-t30");
    let o = heroic(&[
        "render",
        "--tier",
        "farm",
        "--seed",
        "3",
        "--agent",
        "both",
        "--t",
        "30",
        "--width",
        "320",
        "--height",
        "240",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for robot in ["uav", "ugv"] {
        let dir = out.join(robot);
        let meta: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("frame.json")).unwrap()).unwrap();
        assert_eq!(meta["t_s"], 30.0);
        assert_eq!(meta["files"]["depth_mm"]["unit"], "mm");
        assert_eq!(meta["files"]["depth_m"]["file"], "depth_m.pfm");
        assert!(depths_agree(&dir) > 1000, "{robot}");
    }
    // The robots moved in 30 s: the UGV's camera is not where it started.
    let start = tmp("render-t0");
    let o = heroic(&[
        "render",
        "--tier",
        "farm",
        "--seed",
        "3",
        "--agent",
        "ugv",
        "--width",
        "320",
        "--height",
        "240",
        "--out",
        start.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let position = |p: &Path| {
        let meta: serde_json::Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
        meta["camera_position_m"].clone()
    };
    assert_ne!(
        position(&start.join("frame.json")),
        position(&out.join("ugv/frame.json"))
    );
}

#[test]
fn run_frames_writes_each_robots_frames_and_refuses_lite_mode() {
    let o = heroic(&[
        "run",
        "--tier",
        "farm",
        "--lite",
        "--frames",
        "/nonexistent/x",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("need full mode"), "{}", stderr(&o));
    if !gpu_or_skip() {
        return;
    }
    let dir = tmp("frames");
    std::fs::create_dir_all(&dir).unwrap();
    let mission = dir.join("short.toml");
    std::fs::write(
        &mission,
        "tier = \"farm\"\nseed = 3\nmode = \"full\"\nbudget_s = 3.0\n",
    )
    .unwrap();
    let frames = dir.join("frames");
    let o = heroic(&[
        "run",
        "--mission",
        mission.to_str().unwrap(),
        "--quiet",
        "--frames",
        frames.to_str().unwrap(),
        "--frames-every",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Reflex ticks at 1, 2, 3 s; every 2 s from the first: 1 and 2 s.
    for robot in ["uav", "ugv"] {
        let mut folders: Vec<String> = std::fs::read_dir(frames.join(robot))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        folders.sort();
        assert_eq!(folders, ["t0001.0", "t0002.0"], "{robot}");
        let at = frames.join(robot).join("t0002.0");
        for file in [
            "color.png",
            "ids.png",
            "depth_mm.png",
            "depth_m.pfm",
            "frame.json",
        ] {
            assert!(at.join(file).exists(), "{robot}/{file}");
        }
        let meta: serde_json::Value =
            serde_json::from_slice(&std::fs::read(at.join("frame.json")).unwrap()).unwrap();
        assert_eq!(meta["t_s"], 2.0);
        assert!((meta["intrinsics"]["fy_px"].as_f64().unwrap() - 244.3).abs() < 1e-3);
        assert!(depths_agree(&at) > 1000, "{robot}");
    }
}

#[test]
fn run_record_writes_an_mcap_file() {
    let dir = tmp("mcap");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mission.mcap");
    let o = heroic(&[
        "run",
        "--tier",
        "forest",
        "--seed",
        "1",
        "--lite",
        "--quiet",
        "--record",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("event log"), "{}", stdout(&o));
    let bytes = std::fs::read(&path).unwrap();
    let magic = b"\x89MCAP0\r\n";
    assert!(bytes.starts_with(magic) && bytes.ends_with(magic));
    let o = heroic(&["run", "--tier", "forest", "--lite", "--record", "x.bag"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown extension 'bag'"),
        "{}",
        stderr(&o)
    );
    let o = heroic(&[
        "run",
        "--tier",
        "forest",
        "--lite",
        "--record",
        "x.mcap",
        "--record-camera-decimation",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--record-camera-decimation 0: 1 (full resolution) to 16"),
        "{}",
        stderr(&o)
    );
}
