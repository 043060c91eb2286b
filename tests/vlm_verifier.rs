//! The arrival gate's verifier as a vision model (`perception::vlm`): in full mode each
//! verifier call sends the robot's own rendered frame, cropped round the asked location, as
//! a PNG to the model, whose answer is the verdict; the recording replays to the same
//! events with the verdicts fed back from the log and no model; lite mode refuses it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use heroic_engine::mission::{log_hash, Event, Mission, MissionConfig, Mode};
use heroic_engine::perception::vlm::{VerifierBackend, VlmVerifier, VERDICT_TOOL};
use heroic_engine::perception::{Verdict, Verifier};
use heroic_engine::record::Recorder;
use heroic_engine::replay::{EventsLog, EventsWriter, Replay};
use heroic_engine::scene::{Scene, Tier};
use heroic_llm::openai::OpenAiConfig;
use heroic_llm::{ChatRequest, Completion, LanguageModel, ModelInfo, Reply};

/// A vision model that checks it was sent one PNG of a plausible crop and answers
/// "rejected" (so no hold ends the short mission early), counting the calls.
struct Looks {
    calls: AtomicU32,
}

impl LanguageModel for Looks {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            backend: "canned".into(),
            model: "vision".into(),
        }
    }

    fn complete<'a>(&'a self, request: &'a ChatRequest) -> Reply<'a> {
        Box::pin(async move {
            assert_eq!(request.tools[0].name, VERDICT_TOOL);
            let images = &request.messages[1].images;
            assert_eq!(images.len(), 1);
            let png = &images[0];
            assert_eq!(&png[1..4], b"PNG", "a PNG image");
            // The IHDR chunk: width and height, big-endian, from byte 16.
            let side = u32::from_be_bytes([png[16], png[17], png[18], png[19]]);
            let height = u32::from_be_bytes([png[20], png[21], png[22], png[23]]);
            assert_eq!(side, height, "a square crop");
            assert!((96..=480).contains(&side), "{side} px");
            self.calls.fetch_add(1, Ordering::Relaxed);
            Ok(Completion {
                text: r#"{"tool": "verdict", "args": {"answer": "rejected"}}"#.into(),
                prompt_tokens: 0,
                completion_tokens: 0,
            })
        })
    }
}

/// The config naming a vision verifier (the server is never called here: the canned
/// model is attached in its place).
fn vlm_config(budget_s: f32) -> MissionConfig {
    MissionConfig {
        budget_s,
        verifier: VerifierBackend::Openai(OpenAiConfig::new("http://127.0.0.1:9/v1", "vision")),
        ..MissionConfig::default()
    }
}

#[test]
fn the_model_judges_the_robots_own_frame_and_the_recording_replays_without_it() {
    let model = Arc::new(Looks {
        calls: AtomicU32::new(0),
    });
    let scene = Scene::generate(Tier::Standard, 3).unwrap();
    let mut m = Mission::new(scene, vlm_config(60.0), Mode::Full, None).unwrap();
    let verifier = |model: &Arc<Looks>| -> Box<dyn Verifier + Send> {
        let model: Arc<dyn LanguageModel> = Arc::clone(model) as Arc<dyn LanguageModel>;
        Box::new(VlmVerifier::new(model, 10.0).unwrap())
    };
    m.attach_verifiers([verifier(&model), verifier(&model)])
        .unwrap();
    let dir = std::env::temp_dir().join(format!("heroic-vlm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("vlm.events");
    let mut writer = EventsWriter::create(&path, &m).unwrap();
    let mut events = Vec::new();
    while !m.done() {
        m.step(&mut events).unwrap();
        writer.record(&m, &events).unwrap();
    }
    writer.finish(&m, &events).unwrap();
    let verdicts: Vec<Verdict> = events
        .iter()
        .filter_map(|e| match e {
            Event::Verified { verdict, .. } => Some(*verdict),
            _ => None,
        })
        .collect();
    let asked = model.calls.load(Ordering::Relaxed) as usize;
    assert!(
        asked > 0,
        "the model was never asked ({} verdicts)",
        verdicts.len()
    );
    // Every call the model answered is its rejection; the rest (out of frame) unsure.
    let rejected = verdicts.iter().filter(|v| **v == Verdict::Rejected).count();
    assert_eq!(rejected, asked);
    assert!(verdicts.iter().all(|v| *v != Verdict::Confirmed));
    // The replay feeds the logged verdicts back: the same events, no model.
    let log = EventsLog::read(&path).unwrap();
    assert_eq!(log.header.config.verifier, m.config().verifier);
    let (_, replayed) = Replay::of_log(&log, None).unwrap().run().unwrap();
    assert_eq!(log_hash(&replayed), log_hash(&events));
    // Without the recorded verdicts the mission is not the recorded one: an unattached
    // vision verifier is unsure, never the calibrated verifier (which reads the ids).
    let bare = Replay::new(
        log.header.scene.clone(),
        log.header.config.clone(),
        Mode::Full,
        Vec::new(),
        None,
    );
    let (_, unattached) = bare.unwrap().run().unwrap();
    assert_ne!(log_hash(&unattached), log_hash(&events));
    assert!(unattached
        .iter()
        .all(|e| !matches!(e, Event::Verified { verdict, .. } if *verdict != Verdict::Unsure)));
}

/// Recorded verdicts are fed back only while the calls ask about the recorded locations:
/// from the first other location on, unsure.
#[test]
fn recorded_verdicts_part_at_the_first_other_location() {
    use heroic_engine::perception::vlm::RecordedVerdicts;
    let scene = Scene::generate(Tier::Standard, 3).unwrap();
    let mut m = Mission::new(scene, vlm_config(5.0), Mode::Full, None).unwrap();
    let mut events = Vec::new();
    while m.last_frames().is_empty() && !m.done() {
        m.step(&mut events).unwrap();
    }
    let frame = &m.last_frames()[0];
    let at = |x: f32| glam::Vec3::new(x, 0.0, 0.3);
    let mut recorded = RecordedVerdicts::new([
        (at(1.0).truncate(), Verdict::Confirmed),
        (at(2.0).truncate(), Verdict::Rejected),
        (at(3.0).truncate(), Verdict::Confirmed),
    ]);
    assert_eq!(
        recorded.verify(frame, at(1.0), "church"),
        Verdict::Confirmed
    );
    assert_eq!(recorded.verify(frame, at(9.0), "church"), Verdict::Unsure);
    assert_eq!(recorded.verify(frame, at(3.0), "church"), Verdict::Unsure);
}

#[test]
fn lite_mode_refuses_a_vision_verifier() {
    let scene = Scene::generate(Tier::Standard, 3).unwrap();
    let mut m = Mission::new(scene, vlm_config(5.0), Mode::Lite, None).unwrap();
    let model: Arc<dyn LanguageModel> = Arc::new(Looks {
        calls: AtomicU32::new(0),
    });
    let v = || -> Box<dyn Verifier + Send> {
        Box::new(VlmVerifier::new(Arc::clone(&model), 1.0).unwrap())
    };
    let e = m.attach_verifiers([v(), v()]).unwrap_err().to_string();
    assert!(e.contains("full mode"), "{e}");
}

/// A vision model that always fails.
struct Down {
    calls: AtomicU32,
}

impl LanguageModel for Down {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            backend: "canned".into(),
            model: "down".into(),
        }
    }

    fn complete<'a>(&'a self, _request: &'a ChatRequest) -> Reply<'a> {
        Box::pin(async move {
            self.calls.fetch_add(1, Ordering::Relaxed);
            Err(heroic_llm::LlmError::Unsupported(
                "the server is down".into(),
            ))
        })
    }
}

/// A verifier whose model keeps failing answers unsure, and stops asking after three
/// failures in a row; the mission runs to its end.
#[test]
fn a_failing_model_is_unsure_and_given_up_after_three() {
    use heroic_engine::perception::vlm::{VerifierStats, GIVE_UP_AFTER_FAILURES};
    let down = Arc::new(Down {
        calls: AtomicU32::new(0),
    });
    let stats = Arc::new(VerifierStats::default());
    let v = || -> Box<dyn Verifier + Send> {
        let model: Arc<dyn LanguageModel> = Arc::clone(&down) as Arc<dyn LanguageModel>;
        Box::new(
            VlmVerifier::new(model, 5.0)
                .unwrap()
                .with_stats(Arc::clone(&stats)),
        )
    };
    let scene = Scene::generate(Tier::Standard, 3).unwrap();
    let mut m = Mission::new(scene, vlm_config(60.0), Mode::Full, None).unwrap();
    m.attach_verifiers([v(), v()]).unwrap();
    let (outcome, events) = m.run().unwrap();
    assert!(outcome.ended_s > 0.0);
    assert_eq!(down.calls.load(Ordering::Relaxed), GIVE_UP_AFTER_FAILURES);
    assert!(stats.gave_up());
    assert!(stats.last_error().unwrap().contains("the server is down"));
    assert!(events.iter().any(|e| matches!(e, Event::Verified { .. })));
    assert!(events
        .iter()
        .all(|e| !matches!(e, Event::Verified { verdict, .. } if *verdict != Verdict::Unsure)));
}
