//! Real SmolLM2-135M turns in a lite mission: with the model file present (`heroic model
//! fetch` or `scripts/fetch-model`; CI fetches it), both robots' planner turns are answered
//! by the embedded model, every answer is a valid tool call that acts, and the recorded
//! mission replays to the same event-log hash without loading the model. Without the file
//! the test says how to fetch it and passes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;

use heroic_engine::agent::AgentEvent;
use heroic_engine::mission::{log_hash, Event, Mission, MissionConfig, Mode};
use heroic_engine::planner::{Backend, LatencyRule, PlannerConfig, TurnService};
use heroic_engine::protocol::Sender;
use heroic_engine::record::Recorder;
use heroic_engine::replay::{EventsLog, EventsWriter, Replay};
use heroic_engine::scene::{Scene, Tier};
use heroic_llm::smollm2::{self, SmolLm2};

#[test]
fn smollm2_plans_a_lite_mission_and_the_recording_replays_without_it() {
    let path = smollm2::model_path();
    if !path.is_file() {
        println!(
            "skipped: SmolLM2 model file not found at {}; run scripts/fetch-model (or heroic model fetch)",
            path.display()
        );
        return;
    }
    let model = Arc::new(SmolLm2::load(&path).unwrap());
    let planner = PlannerConfig {
        backend: Backend::Smollm2 { model_path: None },
        latency: LatencyRule::Fixed { seconds: 4.0 },
        max_tokens: 48,
    };
    let config = MissionConfig {
        budget_s: 16.0,
        planner: planner.clone(),
        ..MissionConfig::default()
    };
    let scene = Scene::generate(Tier::Disaster, 2).unwrap();
    let mut mission = Mission::new(scene, config, Mode::Lite, None).unwrap();
    mission.attach_planner(TurnService::live(model, &planner).unwrap());
    let dir = std::env::temp_dir().join(format!("heroic-smollm2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("smollm2.events");
    let mut writer = EventsWriter::create(&file, &mission).unwrap();
    let mut events = Vec::new();
    mission.send_operator("to UGV: go to 10, 10", &mut events);
    while !mission.done() {
        mission.step(&mut events).unwrap();
        writer.record(&mission, &events).unwrap();
    }
    writer.finish(&mission, &events).unwrap();

    let answers = mission.answers();
    for robot in [Sender::Uav, Sender::Ugv] {
        let mine: Vec<_> = answers.iter().filter(|a| a.robot == robot).collect();
        assert!(mine.len() >= 2, "{robot}: {} answers", mine.len());
        for a in &mine {
            assert_eq!(a.backend, "smollm2");
            let text = a
                .answer
                .as_deref()
                .expect("the embedded model always answers");
            let v: serde_json::Value = serde_json::from_str(text).unwrap();
            println!("{robot} turn {}: {text}", a.turn);
            assert!(v["tool"].is_string(), "{text}");
        }
    }
    // Every model answer is a valid call: it acted, none was refused.
    let refused: Vec<&AgentEvent> = events
        .iter()
        .filter_map(|e| match e {
            Event::Agent {
                decision: d @ AgentEvent::PlannerRejected { reason },
                ..
            } if !reason.contains("locked out") => Some(d),
            _ => None,
        })
        .collect();
    assert!(refused.is_empty(), "{refused:?}");
    let acted = events
        .iter()
        .filter(|e| {
            matches!(
                e,
                Event::Agent {
                    decision: AgentEvent::PlannerTool { .. },
                    ..
                }
            )
        })
        .count();
    assert!(acted >= 1, "the model's tools acted");

    let log = EventsLog::read(&file).unwrap();
    let (_, replayed) = Replay::of_log(&log, None).unwrap().run().unwrap();
    assert_eq!(
        log_hash(&replayed),
        log_hash(&events),
        "the replay needs no model"
    );
}
