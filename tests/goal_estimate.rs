//! A goal noun the height table lacks is sized by the planner's language model
//! (`planner::goal`): the estimate enters the mission's config, the scale law derives from
//! it, the `.events` header records it and a replay needs no model. A model that answers
//! nonsense is refused with why. With the SmolLM2 file present, the embedded model's
//! constrained decoding answers in the estimate's form.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;

use heroic_engine::mission::{log_hash, Mission, MissionConfig, Mode};
use heroic_engine::planner::estimate_goal;
use heroic_engine::planner::goal::{goal_request, parse_estimate, GOAL_TOOL};
use heroic_engine::scene::{Scene, Tier};
use heroic_engine::RobotError;
use heroic_llm::{ChatRequest, LanguageModel};
use heroic_tests::model_support::{record_and_replay, smollm2_if_fetched, Canned};

const BRIEF: &str = "Find the wind turbine on the ridge.";

/// The request is the estimate's, about the brief.
fn asks_the_size(request: &ChatRequest) {
    assert_eq!(request.tools.len(), 1);
    assert_eq!(request.tools[0].name, GOAL_TOOL);
    assert!(request.messages[1].content.contains(BRIEF));
}

/// A canned model answering `text` to the estimate's request.
fn answering(text: &str) -> Arc<dyn LanguageModel> {
    Arc::new(Canned::answering("test", text, asks_the_size))
}

/// A standard scene whose brief names a wind turbine, which the table does not know.
fn turbine_scene() -> Scene {
    let mut scene = Scene::generate(Tier::Standard, 3).unwrap();
    scene.mission = BRIEF.into();
    scene
}

#[test]
fn an_estimated_goal_sizes_the_law_and_replays_without_the_model() {
    let short = MissionConfig {
        budget_s: 20.0,
        ..MissionConfig::default()
    };
    // The table alone does not know the goal.
    let unknown = Mission::new(turbine_scene(), short.clone(), Mode::Lite, None);
    assert!(
        matches!(&unknown, Err(e) if e.to_string().contains("names no goal")),
        "{:?}",
        unknown.err()
    );
    let answer = r#"{"tool": "goal_size", "args": {"noun": "wind turbine", "height_m": 80, "depth_m": 4}, "reason": "a utility turbine"}"#;
    let entry = estimate_goal(answering(answer), BRIEF).unwrap();
    assert_eq!(
        (entry.noun.as_str(), entry.height_m),
        ("wind turbine", 80.0)
    );
    let config = MissionConfig {
        goal_estimates: vec![entry],
        ..short
    };
    let mut m = Mission::new(turbine_scene(), config, Mode::Lite, None).unwrap();
    assert_eq!(m.agents()[0].law().inputs.height_m, 80.0);
    let (events, log, replayed) = record_and_replay(&mut m, "goal-estimate");
    assert_eq!(log.header.config.goal_estimates, m.config().goal_estimates);
    assert_eq!(log_hash(&replayed), log_hash(&events));
}

#[test]
fn an_answer_that_does_not_size_the_goal_is_refused_with_why() {
    for (answer, why) in [
        ("about eighty metres", "not a goal_size call"),
        (
            r#"{"tool": "goal_size", "args": {"noun": "lighthouse", "height_m": 30, "depth_m": 0}}"#,
            "does not contain",
        ),
        (
            r#"{"tool": "goal_size", "args": {"noun": "wind turbine", "height_m": 1e9, "depth_m": 0}}"#,
            "outside",
        ),
    ] {
        let e = estimate_goal(answering(answer), BRIEF)
            .unwrap_err()
            .to_string();
        assert!(e.contains("canned/test") && e.contains(why), "{e}");
    }
}

/// The height table's own error is what a brief without a known goal gets from the law.
#[test]
fn the_table_alone_still_names_the_unknown_goal() {
    let e = heroic_engine::scale_law::ScaleLaw::from_text(BRIEF).unwrap_err();
    assert!(matches!(e, RobotError::UnknownGoal { .. }), "{e}");
}

#[test]
fn smollm2_answers_in_the_estimates_form() {
    let Some(model) = smollm2_if_fetched() else {
        return;
    };
    let answer = model.complete_blocking(&goal_request(BRIEF)).unwrap();
    // Decoding is constrained to the call: it parses, whatever the model thinks (whether
    // its noun and size pass validation is the model's business: printed, not asserted).
    let call: serde_json::Value = serde_json::from_str(&answer.text).unwrap();
    assert_eq!(call["tool"], GOAL_TOOL, "{}", answer.text);
    assert!(call["args"]["height_m"].is_number(), "{}", answer.text);
    assert!(call["args"]["noun"].is_string(), "{}", answer.text);
    println!(
        "SmolLM2 answered {}: {:?}",
        answer.text,
        parse_estimate(BRIEF, &answer.text)
    );
}
