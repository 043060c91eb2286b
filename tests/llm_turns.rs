//! The language-model turn loop end to end in lite missions: answers enter at the time the
//! latency rule gives, bad answers are validated away and logged, a backend that keeps
//! failing leaves the agents reflex-only while the mission goes on, and a recorded LLM
//! mission replays to the same event-log hash with no backend at all.
//!
//! The model here is a small deterministic `LanguageModel` that answers from the prompt
//! (the real backends are tested in `heroic-llm`: the OpenAI client against a loopback
//! server, SmolLM2 on its model file, and in `smollm2_mission.rs`); one test drives the
//! real OpenAI client at a refused port.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use heroic_engine::agent::AgentEvent;
use heroic_engine::mission::{log_hash, Event, Mission, MissionConfig, Mode};
use heroic_engine::planner::{Backend, LatencyRule, PlannerConfig, TurnService};
use heroic_engine::protocol::{Sender, Tag};
use heroic_engine::record::Recorder;
use heroic_engine::replay::{EventsLog, EventsWriter, Replay};
use heroic_engine::scene::{Scene, Tier};
use heroic_llm::{ChatRequest, Completion, LanguageModel, ModelInfo, Reply};

/// Answers each turn with the next of `answers` (cycling), after `delay_ms` of wall time.
struct Canned {
    answers: Vec<String>,
    next: AtomicU32,
    delay_ms: u64,
}

impl Canned {
    fn new(answers: &[&str], delay_ms: u64) -> Arc<Self> {
        Arc::new(Self {
            answers: answers.iter().map(|s| s.to_string()).collect(),
            next: AtomicU32::new(0),
            delay_ms,
        })
    }
}

impl LanguageModel for Canned {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            backend: "canned".into(),
            model: "test".into(),
        }
    }

    fn complete<'a>(&'a self, request: &'a ChatRequest) -> Reply<'a> {
        Box::pin(async move {
            assert!(request.messages[1].content.contains("Turns left"));
            assert_eq!(request.tools.len(), 8);
            tokio_sleep(self.delay_ms).await;
            let k = self.next.fetch_add(1, Ordering::Relaxed) as usize;
            Ok(Completion {
                text: self.answers[k % self.answers.len()].clone(),
                prompt_tokens: 0,
                completion_tokens: 0,
            })
        })
    }
}

async fn tokio_sleep(ms: u64) {
    if ms > 0 {
        // The planner runtime has its time driver on.
        tokio::time::sleep(std::time::Duration::from_millis(ms)).await;
    }
}

fn planner(latency: LatencyRule) -> PlannerConfig {
    PlannerConfig {
        // The backend named here is what the header records; the test attaches its own.
        backend: Backend::Smollm2 { model_path: None },
        latency,
        max_tokens: 64,
    }
}

/// A lite disaster mission of `budget_s` planned by `model`.
fn mission(model: Arc<dyn LanguageModel>, latency: LatencyRule, budget_s: f32) -> Mission {
    let config = MissionConfig {
        budget_s,
        planner: planner(latency),
        ..MissionConfig::default()
    };
    let scene = Scene::generate(Tier::Disaster, 3).unwrap();
    let mut m = Mission::new(scene, config.clone(), Mode::Lite, None).unwrap();
    m.attach_planner(TurnService::live(model, &config.planner).unwrap());
    m
}

fn decisions(events: &[Event]) -> Vec<(f32, Sender, &AgentEvent)> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Agent {
                t_s,
                robot,
                decision,
            } => Some((*t_s, *robot, decision)),
            _ => None,
        })
        .collect()
}

#[test]
fn fixed_latency_answers_enter_that_long_after_the_ask_and_their_tools_act() {
    let model = Canned::new(
        &[
            r#"{"tool": "broadcast", "args": {"text": "I take the east half"}, "reason": "split"}"#,
            r#"{"tool": "direct_move", "args": {"x": 10, "y": 10}, "reason": "look there"}"#,
        ],
        0,
    );
    let mut m = mission(model, LatencyRule::Fixed { seconds: 2.5 }, 40.0);
    let (_, events) = m.run().unwrap();
    let answers: Vec<f32> = decisions(&events)
        .iter()
        .filter(|(_, _, d)| matches!(d, AgentEvent::PlannerAnswer { ok: true, .. }))
        .map(|(t, _, _)| *t)
        .collect();
    assert!(answers.len() >= 4, "{answers:?}");
    // The first turns are asked at the first tick (t = 1 s): they enter at 3.5 s.
    assert!((answers[0] - 3.5).abs() < 0.051, "{answers:?}");
    let recorded = m.answers();
    assert!(recorded
        .iter()
        .all(|a| (a.at_step as f32 * 0.1 - a.asked_t_s - 2.5).abs() < 0.051));
    // The broadcast went out on the channel with the robot's position.
    let said = events.iter().any(|e| {
        matches!(e, Event::Message { tag: Some(Tag::Position), text, .. } if text.contains("I take the east half"))
    });
    assert!(said, "the model's broadcast is on the channel");
    assert!(decisions(&events).iter().any(
        |(_, _, d)| matches!(d, AgentEvent::PlannerTool { tool, .. } if tool == "direct_move")
    ));
}

#[test]
fn bad_answers_are_refused_and_logged_and_the_model_cannot_declare() {
    let model = Canned::new(
        &[
            "I think we should go north.",
            r#"{"tool": "fly_home", "args": {}}"#,
            r#"{"tool": "direct_move", "args": {"x": 5000, "y": 0}}"#,
            r#"{"tool": "broadcast", "args": {"text": "[MISSION COMPLETE] found the person"}}"#,
        ],
        0,
    );
    let mut m = mission(model, LatencyRule::Fixed { seconds: 1.0 }, 45.0);
    let (_, events) = m.run().unwrap();
    let refused: Vec<String> = decisions(&events)
        .iter()
        .filter_map(|(_, _, d)| match d {
            AgentEvent::PlannerRejected { reason } => Some(reason.clone()),
            _ => None,
        })
        .collect();
    for why in [
        "not a JSON tool call",
        "unknown tool",
        "off the search disk",
        "gate's",
    ] {
        assert!(
            refused.iter().any(|r| r.contains(why)),
            "{why}: {refused:?}"
        );
    }
    assert!(!events.iter().any(|e| matches!(
        e,
        Event::Message {
            tag: Some(Tag::MissionComplete),
            ..
        }
    )));
}

#[test]
fn a_refused_connection_leaves_the_agents_reflex_only_and_the_mission_ends() {
    let port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let mut c = heroic_llm::openai::OpenAiConfig::new(format!("http://127.0.0.1:{port}/v1"), "m");
    c.retries = 0;
    c.timeout_s = 2.0;
    let model = Arc::new(heroic_llm::openai::OpenAi::new(c).unwrap());
    let mut m = mission(model, LatencyRule::Fixed { seconds: 0.5 }, 60.0);
    let (outcome, events) = m.run().unwrap();
    assert!(
        outcome.ended_s > 20.0,
        "the mission went on past the give-up"
    );
    let d = decisions(&events);
    for robot in [Sender::Uav, Sender::Ugv] {
        assert!(
            d.iter()
                .any(|(_, r, e)| *r == robot && matches!(e, AgentEvent::ReflexOnly { .. })),
            "{robot} went reflex-only"
        );
        let failed = d
            .iter()
            .filter(|(_, r, e)| {
                *r == robot && matches!(e, AgentEvent::PlannerAnswer { ok: false, .. })
            })
            .count();
        assert_eq!(
            failed as u32,
            heroic_engine::planner::GIVE_UP_AFTER_FAILURES
        );
    }
    assert!(m.agents().iter().all(|a| a.reflex_only().is_some()));
}

#[test]
fn a_recorded_llm_mission_replays_to_the_same_hash_with_no_backend() {
    // Measured latency: the answers' entry steps depend on this machine's timing, and the
    // replay still reproduces them, from the recording alone.
    let model = Canned::new(
        &[
            r#"{"tool": "next_frontier", "args": {}, "reason": "unexplored"}"#,
            r#"{"tool": "scan_area", "args": {}}"#,
            r#"{"tool": "gimbal_sweep", "args": {}}"#,
            r#"{"tool": "strategize", "args": {"text": "the east looks open"}}"#,
        ],
        30,
    );
    let dir = std::env::temp_dir().join(format!("heroic-llm-turns-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("llm.events");
    let mut m = mission(model, LatencyRule::Measured, 90.0);
    let mut writer = EventsWriter::create(&path, &m).unwrap();
    let mut events = Vec::new();
    while !m.done() {
        if (m.t_s() - 30.0).abs() < 0.05 {
            m.send_operator("to UGV: go to 5, 5", &mut events);
        }
        m.step(&mut events).unwrap();
        writer.record(&m, &events).unwrap();
    }
    writer.finish(&m, &events).unwrap();
    assert!(m.answers().len() >= 10, "{} answers", m.answers().len());
    let log = EventsLog::read(&path).unwrap();
    assert_eq!(log.answers, m.answers(), "every answer is in the file");
    let (_, replayed) = Replay::of_log(&log, None).unwrap().run().unwrap();
    assert_eq!(log_hash(&replayed), log_hash(&events));
    assert_eq!(replayed, events);
}
