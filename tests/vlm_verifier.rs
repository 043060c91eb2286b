//! The arrival gate's verifier as a vision model (`perception::vlm`): in full mode each
//! verifier call sends the robot's own rendered frame, cropped round the asked location, as
//! a PNG to the model, whose answer is the verdict; the recording replays to the same
//! events with the verdicts fed back from the log and no model; without them a vision
//! mission is unsure, never the calibrated verifier; a failing model is given up after
//! three calls; lite mode refuses it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;

use heroic_engine::mission::{log_hash, Event, Mission, MissionConfig, Mode};
use heroic_engine::perception::vlm::{
    RecordedVerdicts, VerifierBackend, VerifierStats, VlmVerifier, GIVE_UP_AFTER_FAILURES,
    VERDICT_TOOL,
};
use heroic_engine::perception::{Verdict, Verifier};
use heroic_engine::replay::Replay;
use heroic_engine::scene::{Scene, Tier};
use heroic_llm::openai::OpenAiConfig;
use heroic_llm::{ChatRequest, LanguageModel};
use heroic_tests::model_support::{record_and_replay, Canned};

/// The request carries one square PNG crop of a plausible size.
fn sends_one_crop(request: &ChatRequest) {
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
}

/// The config naming a vision verifier (the server is never called here: a canned model
/// is attached in its place).
fn vlm_config(budget_s: f32) -> MissionConfig {
    MissionConfig {
        budget_s,
        verifier: VerifierBackend::Openai(OpenAiConfig::new("http://127.0.0.1:9/v1", "vision")),
        ..MissionConfig::default()
    }
}

/// Both robots' verifiers asking `model`, counting into `stats`.
fn verifiers(model: &Arc<Canned>, stats: &Arc<VerifierStats>) -> [Box<dyn Verifier + Send>; 2] {
    let one = || -> Box<dyn Verifier + Send> {
        let model: Arc<dyn LanguageModel> = Arc::clone(model) as Arc<dyn LanguageModel>;
        Box::new(
            VlmVerifier::new(model, 10.0)
                .unwrap()
                .with_stats(Arc::clone(stats)),
        )
    };
    [one(), one()]
}

/// The verdicts among `events`.
fn verdicts(events: &[Event]) -> Vec<Verdict> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Verified { verdict, .. } => Some(*verdict),
            _ => None,
        })
        .collect()
}

#[test]
fn the_model_judges_the_robots_own_frame_and_the_recording_replays_without_it() {
    // "rejected", so that no hold ends the short mission early.
    let answer = r#"{"tool": "verdict", "args": {"answer": "rejected"}}"#;
    let model = Arc::new(Canned::answering("vision", answer, sends_one_crop));
    let stats = Arc::new(VerifierStats::default());
    let scene = Scene::generate(Tier::Standard, 3).unwrap();
    let mut m = Mission::new(scene, vlm_config(60.0), Mode::Full, None).unwrap();
    m.attach_verifiers(verifiers(&model, &stats)).unwrap();
    let (events, log, replayed) = record_and_replay(&mut m, "vlm");
    let said = verdicts(&events);
    let asked = model.calls() as usize;
    assert!(
        asked > 0,
        "the model was never asked ({} verdicts)",
        said.len()
    );
    assert_eq!(stats.calls() as usize, asked);
    // Every call the model answered is its rejection; the rest (out of frame) unsure.
    let rejected = said.iter().filter(|v| **v == Verdict::Rejected).count();
    assert_eq!(rejected, asked);
    assert!(said.iter().all(|v| *v != Verdict::Confirmed));
    // The replay fed the logged verdicts back: the same events, no model.
    assert_eq!(log.header.config.verifier, m.config().verifier);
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
    assert!(verdicts(&unattached).iter().all(|v| *v == Verdict::Unsure));
}

/// Recorded verdicts are fed back only while the calls ask about the recorded locations:
/// from the first other location on, unsure.
#[test]
fn recorded_verdicts_part_at_the_first_other_location() {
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

/// A verifier whose model keeps failing answers unsure, and stops asking after three
/// failures in a row; the mission runs to its end.
#[test]
fn a_failing_model_is_unsure_and_given_up_after_three() {
    let down = Arc::new(Canned::failing("down", "the server is down"));
    let stats = Arc::new(VerifierStats::default());
    let scene = Scene::generate(Tier::Standard, 3).unwrap();
    let mut m = Mission::new(scene, vlm_config(60.0), Mode::Full, None).unwrap();
    m.attach_verifiers(verifiers(&down, &stats)).unwrap();
    let (outcome, events) = m.run().unwrap();
    assert!(outcome.ended_s > 0.0);
    assert_eq!(down.calls(), GIVE_UP_AFTER_FAILURES);
    assert!(stats.gave_up());
    assert!(stats.last_error().unwrap().contains("the server is down"));
    let said = verdicts(&events);
    assert!(!said.is_empty());
    assert!(said.iter().all(|v| *v == Verdict::Unsure));
}

#[test]
fn lite_mode_refuses_a_vision_verifier() {
    let model = Arc::new(Canned::answering("vision", "", |_| {}));
    let stats = Arc::new(VerifierStats::default());
    let scene = Scene::generate(Tier::Standard, 3).unwrap();
    let mut m = Mission::new(scene, vlm_config(5.0), Mode::Lite, None).unwrap();
    let e = m
        .attach_verifiers(verifiers(&model, &stats))
        .unwrap_err()
        .to_string();
    assert!(e.contains("full mode"), "{e}");
}
