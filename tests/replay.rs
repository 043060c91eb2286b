//! Deterministic replay and what-if forks: a mission recorded to its `.events` file
//! replays to the same events, outcome and event-log hash; a file cut short (a killed run)
//! still reads and replays its prefix; a fork's branches share every event before the fork
//! point and part after it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use heroic_engine::mission::{log_hash, Event, Mission, MissionConfig, Mode};
use heroic_engine::record::Recorder;
use heroic_engine::replay::{
    first_divergence, fork_inputs, EventsLog, EventsWriter, ForkPlan, Replay,
};
use heroic_engine::scene::{Scene, Tier};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("heroic-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A lite mission with two operator messages, recorded to `path`: its events.
fn record(path: &std::path::Path, budget_s: f32) -> Vec<Event> {
    let config = MissionConfig {
        budget_s,
        ..MissionConfig::default()
    };
    let scene = Scene::generate(Tier::Disaster, 3).unwrap();
    let mut mission = Mission::new(scene, config, Mode::Lite, None).unwrap();
    let mut writer = EventsWriter::create(path, &mission).unwrap();
    let mut events = Vec::new();
    let said = [
        (40.0, "search the north-east corner first"),
        (95.0, "go back to the centre"),
    ];
    while !mission.done() {
        for (t, text) in said {
            if (mission.t_s() - t).abs() < 0.05 {
                mission.send_operator(text, &mut events);
            }
        }
        mission.step(&mut events).unwrap();
        writer.record(&mission, &events).unwrap();
    }
    writer.finish(&mission, &events).unwrap();
    events
}

#[test]
fn a_recorded_mission_replays_to_the_same_log_and_hash() {
    let path = temp("whole.events");
    let events = record(&path, 200.0);
    let log = EventsLog::read(&path).unwrap();
    assert_eq!(log.inputs.len(), 2, "both operator messages are recorded");
    assert_eq!(log.events, events, "the file holds every event");
    assert_eq!(log.hash(), log_hash(&events));
    let (outcome, replayed) = Replay::of_log(&log, None).unwrap().run().unwrap();
    assert_eq!(replayed, events, "the replay gives the same events");
    assert_eq!(log_hash(&replayed), log.hash());
    assert_eq!(Some(&outcome), log.end.as_ref().map(|e| &e.outcome));
}

#[test]
fn a_file_cut_short_still_reads_and_replays_its_prefix() {
    let path = temp("cut.events");
    let events = record(&path, 120.0);
    let text = std::fs::read_to_string(&path).unwrap();
    // Cut in the middle of a line two thirds of the way in, as a killed run leaves it.
    let cut = text.len() * 2 / 3;
    let cut_path = temp("cut-short.events");
    std::fs::write(&cut_path, &text[..cut]).unwrap();
    let log = EventsLog::read(&cut_path).unwrap();
    assert!(log.end.is_none() && log.cut_short);
    assert!(!log.events.is_empty() && log.events.len() < events.len());
    let (_, replayed) = Replay::of_log(&log, None).unwrap().run().unwrap();
    assert_eq!(&replayed[..log.events.len()], &log.events[..]);
    // Anything else unreadable is an error naming the line.
    let bad_path = temp("bad.events");
    let mut lines: Vec<&str> = text.lines().collect();
    lines[3] = "{\"event\": 7}";
    std::fs::write(&bad_path, lines.join("\n") + "\n").unwrap();
    let err = EventsLog::read(&bad_path).unwrap_err().to_string();
    assert!(err.contains("line 4"), "{err}");
}

#[test]
fn fork_branches_share_every_event_before_the_fork_and_part_after() {
    let path = temp("fork.events");
    record(&path, 300.0);
    let log = EventsLog::read(&path).unwrap();
    let h = &log.header;
    let plan = ForkPlan {
        after_step: 600,
        text: "search the south-west corner first".into(),
    };
    let at_s = plan.after_step as f32 * h.config.dt_s;
    let (_, base) = Replay::of_log(&log, None).unwrap().run().unwrap();
    let inputs = fork_inputs(&log.inputs, &plan);
    let (_, fork) = Replay::new(h.scene.clone(), h.config.clone(), h.mode, inputs, None)
        .unwrap()
        .run()
        .unwrap();
    let before = |events: &[Event]| -> Vec<Event> {
        events.iter().filter(|e| e.t_s() < at_s).cloned().collect()
    };
    assert!(!before(&base).is_empty());
    assert_eq!(before(&base), before(&fork), "the past is shared");
    let d = first_divergence(&base, &fork).expect("a redirect changes the mission");
    assert!(
        d.t_s >= at_s,
        "they part at {} s, not before the fork at {at_s} s",
        d.t_s
    );
    assert!(
        fork.iter()
            .any(|e| matches!(e, Event::Message { text, .. } if text.contains("south-west"))),
        "the fork's message is in its log"
    );
}

#[test]
fn an_edited_header_that_would_never_end_is_refused() {
    let path = temp("edited.events");
    record(&path, 30.0);
    let text = std::fs::read_to_string(&path).unwrap();
    for (from, to, named) in [
        ("\"dt_s\":0.1", "\"dt_s\":0.0", "dt_s"),
        ("\"budget_s\":30.0", "\"budget_s\":1e30", "budget_s"),
    ] {
        assert!(text.contains(from), "{from}");
        let edited = temp("edited-2.events");
        std::fs::write(&edited, text.replacen(from, to, 1)).unwrap();
        let err = EventsLog::read(&edited).unwrap_err().to_string();
        assert!(err.contains(named) && err.contains("line 1"), "{err}");
    }
}
