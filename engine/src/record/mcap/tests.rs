//! MCAP recordings read back with the mcap crate's reader: the documented topics and
//! schemas, message counts at the rates, log texts, transforms, images; a file cut at its
//! last flush.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::PathBuf;

use base64::Engine;
use serde_json::Value;

use super::*;
use crate::mission::MissionConfig;
use crate::scene::{Scene, Tier};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join("heroic-mcap-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn mission(mode: Mode, budget_s: f32) -> Mission {
    let scene = Scene::generate(Tier::Farm, 3).unwrap();
    let config = MissionConfig {
        budget_s,
        ..MissionConfig::default()
    };
    Mission::new(scene, config, mode, None).unwrap()
}

/// Runs `mission` to its end, recording to `path`; returns the event log.
fn record(mission: &mut Mission, path: &Path) -> Vec<Event> {
    let mut recorder = McapRecorder::create(path, mission, Rates::default()).unwrap();
    let mut events = Vec::new();
    while !mission.done() {
        mission.step(&mut events).unwrap();
        recorder.record(mission, &events).unwrap();
    }
    recorder.finish(mission, &events).unwrap();
    events
}

/// Every message of the file, by topic: (log time ns, JSON).
fn read(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, Value)>> {
    let mut out: BTreeMap<String, Vec<(u64, Value)>> = BTreeMap::new();
    for message in ::mcap::MessageStream::new(bytes).unwrap() {
        let message = message.unwrap();
        let json = serde_json::from_slice(&message.data).unwrap();
        out.entry(message.channel.topic.clone())
            .or_default()
            .push((message.log_time, json));
    }
    out
}

fn count(topic: &[(u64, Value)]) -> usize {
    topic.len()
}

#[test]
fn a_lite_mission_reads_back_with_its_topics_counts_and_texts() {
    let path = tmp("lite.mcap");
    let mut mission = mission(Mode::Lite, 60.0);
    let events = record(&mut mission, &path);
    let bytes = std::fs::read(&path).unwrap();

    // The summary lists every documented topic with its Foxglove schema.
    let summary = ::mcap::Summary::read(&bytes).unwrap().unwrap();
    let channels: BTreeMap<String, (String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().unwrap();
            (
                c.topic.clone(),
                (
                    schema.name.clone(),
                    schema.encoding.clone(),
                    c.message_encoding.clone(),
                ),
            )
        })
        .collect();
    let documented = topics(Mode::Lite);
    assert_eq!(channels.len(), documented.len());
    for (topic, schema_name) in &documented {
        let (name, encoding, message_encoding) = &channels[topic];
        assert_eq!(
            (name.as_str(), encoding.as_str()),
            (*schema_name, "jsonschema")
        );
        assert_eq!(message_encoding, "json");
    }
    for schema in summary.schemas.values() {
        let json: Value = serde_json::from_slice(&schema.data).unwrap();
        assert_eq!(json["title"], schema.name.as_str());
    }
    assert!(
        !channels.contains_key("/uav/camera/depth"),
        "lite mode has no frames"
    );

    // Counts at the default rates (poses and beliefs from 0, the camera from the first
    // tick on or after its period); one log line per event.
    let t_end = mission.t_s();
    assert!(t_end > 10.0, "{t_end}");
    let samples = |period: f32, from_zero: bool| {
        (t_end / period + 1e-3).floor() as usize + usize::from(from_zero)
    };
    let rates = Rates::default();
    let (pose, camera, belief) = (
        rates.pose_period_s,
        rates.camera_period_s,
        rates.belief_period_s,
    );
    let all = read(&bytes);
    assert_eq!(count(&all["/scene"]), 1);
    assert_eq!(count(&all["/tf"]), 4 * samples(pose, true));
    assert_eq!(count(&all["/robots"]), samples(pose, true));
    for robot in ROBOTS {
        let topic = |what: &str| all[&format!("/{robot}/{what}")].len();
        assert_eq!(topic("camera/calibration"), samples(camera, false));
        assert_eq!(topic("camera/detections"), samples(camera, false));
        assert_eq!(topic("belief/posterior"), samples(belief, true));
        assert_eq!(topic("belief/markers"), samples(belief, true));
    }
    assert_eq!(count(&all["/trajectories"]), samples(belief, true) + 1);

    // Lite mode's boxes are recorded too, in the pixels of the recorded calibration.
    let width = f64::from(640 / rates.camera_decimation);
    let calibration = &all["/ugv/camera/calibration"][0].1;
    assert_eq!(calibration["width"].as_f64(), Some(width));
    let corners: Vec<f64> = ROBOTS
        .iter()
        .flat_map(|robot| &all[&format!("/{robot}/camera/detections")])
        .flat_map(|(_, a)| a["points"].as_array().cloned().unwrap_or_default())
        .flat_map(|p| p["points"].as_array().cloned().unwrap_or_default())
        .filter_map(|c| c["x"].as_f64())
        .collect();
    assert!(!corners.is_empty(), "no lite boxes recorded");
    assert!(
        corners.iter().all(|x| (0.0..=width).contains(x)),
        "{corners:?}"
    );

    // Log lines are the events' Display text, at their sim time.
    let logs = &all["/log"];
    assert_eq!(logs.len(), events.len());
    for ((t_ns, log), event) in logs.iter().zip(&events) {
        assert_eq!(log["message"], event.to_string().as_str());
        assert_eq!(*t_ns, sim_time_ns(event.t_s()));
    }
    let k = events
        .iter()
        .position(|e| matches!(e, Event::Message { .. }))
        .expect("a message in 60 s");
    let Event::Message { from, text, .. } = &events[k] else {
        unreachable!()
    };
    assert_eq!(logs[k].1["message"], text.as_str());
    assert_eq!(logs[k].1["name"], from.name());
    assert_eq!(logs[k].1["level"], 2);

    // A transform: world -> uav at t = 0, then the next pose sample a pose period on.
    let (t0, tf) = &all["/tf"][0];
    assert_eq!(*t0, 0);
    assert_eq!(all["/tf"][4].0, sim_time_ns(pose));
    assert_eq!(tf["parent_frame_id"], "world");
    assert_eq!(tf["child_frame_id"], "uav");
    assert_eq!(tf["timestamp"]["sec"], 0);
    assert_eq!(tf["timestamp"]["nsec"], 0);
    for axis in ["x", "y", "z"] {
        assert!(tf["translation"][axis].is_number(), "{tf}");
    }
    let q: f64 = ["x", "y", "z", "w"]
        .iter()
        .map(|a| tf["rotation"][*a].as_f64().unwrap().powi(2))
        .sum();
    assert!((q - 1.0).abs() < 1e-5, "{tf}");
    assert_eq!(all["/tf"][1].1["child_frame_id"], "uav/camera");
    assert_eq!(all["/tf"][1].1["parent_frame_id"], "uav");

    // The scene is one triangle list; the grid holds side^2 f32 cells.
    let scene = &all["/scene"][0].1["entities"][0];
    assert_eq!(scene["frame_id"], "world");
    let indices = scene["triangles"][0]["indices"].as_array().unwrap().len();
    assert!(indices > 0 && indices.is_multiple_of(3));
    let grid = &all["/uav/belief/posterior"][0].1;
    let cells = grid["column_count"].as_u64().unwrap();
    let data = base64::engine::general_purpose::STANDARD
        .decode(grid["data"].as_str().unwrap())
        .unwrap();
    assert_eq!(data.len() as u64, 4 * cells * cells);
    assert_eq!(grid["fields"][0]["type"], 7);
}

#[test]
fn a_file_cut_at_its_last_flush_reads_to_that_flush() {
    let path = tmp("killed.mcap");
    let mut mission = mission(Mode::Lite, 60.0);
    let mut recorder = McapRecorder::create(&path, &mission, Rates::default()).unwrap();
    let mut events = Vec::new();
    let mut lengths = Vec::new();
    for _ in 0..2 {
        for _ in 0..100 {
            mission.step(&mut events).unwrap();
            recorder.record(&mission, &events).unwrap();
        }
        recorder.flush().unwrap();
        lengths.push(std::fs::metadata(&path).unwrap().len() as usize);
    }
    // As a SIGKILL leaves it: no summary, no footer; and one cut inside a later chunk.
    let bytes = std::fs::read(&path).unwrap();
    let read = |bytes: &[u8]| {
        let options = ::mcap::read::Options::IgnoreEndMagic.into();
        let stream = ::mcap::MessageStream::new_with_options(bytes, options).unwrap();
        let results: Vec<_> = stream.collect();
        let ok = results.iter().take_while(|m| m.is_ok()).count();
        (ok, results.len() - ok)
    };
    let (at_first, errors_first) = read(&bytes[..lengths[0]]);
    let (at_second, errors_second) = read(&bytes[..lengths[1]]);
    assert_eq!((errors_first, errors_second), (0, 0));
    assert!(at_first > 40, "{at_first}");
    assert!(at_second > at_first, "{at_second} vs {at_first}");
    // Cut anywhere after the first flush: a prefix reads, growing with the cut.
    let mut before = at_first;
    for k in 1..8 {
        let (cut, _) = read(&bytes[..lengths[0] + k * (lengths[1] - lengths[0]) / 8]);
        assert!(cut >= before && cut <= at_second, "cut {k}/8: {cut}");
        before = cut;
    }
    drop(recorder);
}

/// Full mode (lavapipe): colour as PNG, depth as 16UC1 with 2 bytes a pixel per row.
#[test]
fn a_full_mission_records_its_camera_images() {
    if let Err(e) = crate::render::Gpu::headless() {
        println!("skipped: no GPU adapter ({e})");
        return;
    }
    let path = tmp("full.mcap");
    let mut mission = mission(Mode::Full, 4.0);
    record(&mut mission, &path);
    let all = read(&std::fs::read(&path).unwrap());
    let decode = |v: &Value| {
        base64::engine::general_purpose::STANDARD
            .decode(v.as_str().unwrap())
            .unwrap()
    };
    for robot in ROBOTS {
        let depth = &all[&format!("/{robot}/camera/depth")];
        let colour = &all[&format!("/{robot}/camera/color")];
        // Ticks at 1, 2, 3, 4 s: the camera samples 2 and 4 s.
        assert_eq!(depth.len(), 2);
        assert_eq!(colour.len(), 2);
        let (t_ns, image) = &depth[0];
        assert_eq!(*t_ns, 2_000_000_000);
        assert_eq!(image["encoding"], "16UC1");
        let (w, h) = (
            image["width"].as_u64().unwrap(),
            image["height"].as_u64().unwrap(),
        );
        assert_eq!(image["step"].as_u64().unwrap(), 2 * w);
        assert_eq!(decode(&image["data"]).len() as u64, 2 * w * h);
        assert_eq!(image["frame_id"], format!("{robot}/camera").as_str());
        assert_eq!(colour[0].1["format"], "png");
        assert!(decode(&colour[0].1["data"]).starts_with(b"\x89PNG"));
        let calibration = &all[&format!("/{robot}/camera/calibration")][0].1;
        assert_eq!(calibration["width"].as_u64().unwrap(), w);
        assert_eq!(calibration["K"].as_array().unwrap().len(), 9);
    }
}

/// Not a test: per-topic message counts and JSON bytes of the MCAP file named by
/// `HEROIC_MCAP` (a killed run's file too: it reads to the first error), for the sizes in
/// docs/RECORDING.md. `HEROIC_MCAP=x.mcap cargo test -p heroic-engine --lib -- --ignored
/// --nocapture topic_sizes`.
#[test]
#[ignore]
fn topic_sizes() {
    let Ok(path) = std::env::var("HEROIC_MCAP") else {
        println!("set HEROIC_MCAP to an .mcap file");
        return;
    };
    let bytes = std::fs::read(&path).unwrap();
    let options = ::mcap::read::Options::IgnoreEndMagic.into();
    let mut sizes: BTreeMap<String, (usize, usize, u64)> = BTreeMap::new();
    for m in ::mcap::MessageStream::new_with_options(&bytes, options).unwrap() {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                println!("stopped at: {e}");
                break;
            }
        };
        let e = sizes.entry(m.channel.topic.clone()).or_default();
        e.0 += 1;
        e.1 += m.data.len();
        e.2 = e.2.max(m.log_time);
    }
    let summary = ::mcap::Summary::read(&bytes).ok().flatten().is_some();
    println!("{path}: {} bytes, summary {summary}", bytes.len());
    for (topic, (n, json, last_ns)) in sizes {
        println!("{topic}: {n} messages, {json} bytes of JSON, last at {last_ns} ns");
    }
}
