//! HEROIC's cue prior written by the planner's language model (`planner::cues`): the cues
//! the model names among the detector's context labels reach the agents in place of the
//! documented table, are recorded in the `.events` header, and replay without the model;
//! baselines get none; an answer with no usable cue is refused with why. With the SmolLM2
//! file present, the embedded model answers in the prior's form.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;

use heroic_engine::agent::Method;
use heroic_engine::mission::{log_hash, Mission, MissionConfig, Mode};
use heroic_engine::perception::Vocabulary;
use heroic_engine::planner::cues::{cue_request, parse_cues, CUE_TOOL};
use heroic_engine::planner::write_cue_prior;
use heroic_engine::scene::{Scene, Tier};
use heroic_llm::{ChatRequest, LanguageModel};
use heroic_tests::model_support::{record_and_replay, smollm2_if_fetched, Canned};

/// The request is the cue prior's.
fn asks_the_prior(request: &ChatRequest) {
    assert_eq!(request.tools[0].name, CUE_TOOL);
}

/// A canned model answering `text` to the prior's request.
fn answering(text: &str) -> Arc<dyn LanguageModel> {
    Arc::new(Canned::answering("test", text, asks_the_prior))
}

fn labels() -> Vec<String> {
    Vocabulary::builtin().unwrap().context
}

#[test]
fn the_models_cues_reach_the_agents_and_replay_without_it() {
    let scene = Scene::generate(Tier::Disaster, 2).unwrap();
    let answer = r#"{"tool": "cue_prior", "args": {"cues": "rubble 1.8, smoke 1.5, unicorn 2"}, "reason": "signs of a person"}"#;
    let (cues, dropped) =
        write_cue_prior(answering(answer), &scene.mission, "person", &labels()).unwrap();
    assert_eq!(dropped, 1, "the unicorn is no detector label");
    let config = MissionConfig {
        budget_s: 30.0,
        cue_prior: Some(cues),
        ..MissionConfig::default()
    };
    let mut m = Mission::new(scene.clone(), config.clone(), Mode::Lite, None).unwrap();
    let written = vec![("rubble".to_string(), 1.8), ("smoke".to_string(), 1.5)];
    for agent in m.agents() {
        assert_eq!(agent.cue_prior(), written.as_slice());
    }
    // Without it, the documented table (which lists more than two cues for a person).
    let table = Mission::new(scene.clone(), MissionConfig::default(), Mode::Lite, None).unwrap();
    assert!(table.agents()[0].cue_prior().len() > 2);
    // A baseline has no cue prior, written or not.
    let lawnmower = MissionConfig {
        method: Method::Lawnmower,
        ..config
    };
    let baseline = Mission::new(scene, lawnmower, Mode::Lite, None).unwrap();
    assert!(baseline.agents()[0].cue_prior().is_empty());
    // Recorded and replayed.
    let (events, log, replayed) = record_and_replay(&mut m, "cue-prior");
    assert_eq!(log.header.config.cue_prior, m.config().cue_prior);
    assert_eq!(log_hash(&replayed), log_hash(&events));
}

#[test]
fn an_answer_with_no_usable_cue_is_refused_with_why() {
    let model = answering(r#"{"tool": "cue_prior", "args": {"cues": "dragons everywhere"}}"#);
    let e = write_cue_prior(model, "Find the person.", "person", &labels())
        .unwrap_err()
        .to_string();
    assert!(e.contains("canned/test") && e.contains("no cue"), "{e}");
}

#[test]
fn smollm2_answers_in_the_priors_form() {
    let Some(model) = smollm2_if_fetched() else {
        return;
    };
    let brief = Scene::generate(Tier::Disaster, 2).unwrap().mission;
    let answer = model
        .complete_blocking(&cue_request(&brief, "person", &labels()))
        .unwrap();
    // Decoding is constrained to the call: it parses, whatever the model thinks (whether
    // its labels are usable is the model's business: printed, not asserted).
    let call: serde_json::Value = serde_json::from_str(&answer.text).unwrap();
    assert_eq!(call["tool"], CUE_TOOL, "{}", answer.text);
    assert!(call["args"]["cues"].is_string(), "{}", answer.text);
    println!(
        "SmolLM2 answered {}: {:?}",
        answer.text,
        parse_cues(&answer.text, &labels())
    );
}
