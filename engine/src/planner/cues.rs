//! The cue prior written by the planner's language model (paper, Sec. "Role Assignment":
//! aerial triage ranks containers by "a cue prior the LLM writes from the brief"). Without
//! a model the documented table stands (`assets/cue_prior.toml`, keyed by goal class).
//!
//! [`write_cue_prior`] asks the configured backend once, before the mission, which of the
//! detector's context labels are signs of the brief's goal or places it may be, with a
//! weight each, in the one-call answer form the turns use. [`parse_cues`] keeps the labels
//! the detector reports with weights in [`WEIGHT_RANGE`]; the result becomes the
//! [`MissionConfig`](crate::mission::MissionConfig)'s `cue_prior`, recorded in the
//! mission's `.events` header, so a replay needs no model.

use std::sync::Arc;

use heroic_llm::{ArgKind, ArgSpec, ChatMessage, ChatRequest, LanguageModel, Role, ToolSpec};
use heroic_robot::agent::cue_prior::Cue;

use crate::error::{EngineError, Result};

/// The tool the model answers with.
pub const CUE_TOOL: &str = "cue_prior";

/// Weights a cue may have: 1.0 is neutral; at 1.0 or more a sighted container is one the
/// blind UAV surveys.
pub const WEIGHT_RANGE: (f32, f32) = (0.2, 2.5);

/// The most cues kept.
pub const MAX_CUES: usize = 16;

/// The weight of a label the answer names with no weight: a sign, above neutral and below
/// the documented table's strong signs (1.4-1.6).
pub const NAMED_WEIGHT: f32 = 1.2;

/// The longest list an answer may write, characters.
const CUES_MAX_CHARS: usize = 400;

/// Answer tokens allowed (the list, and a short reason, which the JSON-schema style
/// requires).
const MAX_TOKENS: u32 = 320;

/// The chat request asking the cue prior of `brief`, whose goal is `goal`, over the
/// detector's context `labels`.
pub fn cue_request(brief: &str, goal: &str, labels: &[String]) -> ChatRequest {
    let system = format!(
        "You write a search team's cue prior. The robots' detector reports these context \
labels: {}. For the mission's goal, pick the labels that are signs the goal is near, or \
places it may shelter or be trapped in, and weigh each: 1.0 is neutral, 1.5 a strong sign, \
below 1.0 a weak one. Call cue_prior with cues: a comma-separated list of pairs, each a \
label from that list and its weight.",
        labels.join(", ")
    );
    let tool = ToolSpec {
        name: CUE_TOOL.into(),
        description: "The context labels that are signs of the goal, with their weights".into(),
        args: vec![ArgSpec {
            name: "cues".into(),
            kind: ArgKind::Text {
                max_chars: CUES_MAX_CHARS,
            },
            description: "label weight, label weight, ...".into(),
        }],
    };
    ChatRequest {
        messages: vec![
            ChatMessage::text(Role::System, system),
            ChatMessage::text(Role::User, format!("Mission brief: {brief}\nGoal: {goal}")),
        ],
        tools: vec![tool],
        max_tokens: MAX_TOKENS,
    }
}

/// The cues an answer `text` writes, over the detector's context `labels`: each item of
/// its comma- or semicolon-separated list is a label the detector reports (written in any
/// case, `_` for a space) and a weight in [`WEIGHT_RANGE`], or a label alone
/// ([`NAMED_WEIGHT`]); other items are dropped and counted. The first [`MAX_CUES`] distinct labels are kept; none kept is an error.
pub fn parse_cues(text: &str, labels: &[String]) -> std::result::Result<(Vec<Cue>, usize), String> {
    let value: serde_json::Value =
        serde_json::from_str(text.trim()).map_err(|e| format!("not a {CUE_TOOL} call: {e}"))?;
    if value["tool"] != CUE_TOOL {
        return Err(format!("called {}, not {CUE_TOOL}", value["tool"]));
    }
    let Some(list) = value["args"]["cues"].as_str() else {
        return Err("no cues list".into());
    };
    let (mut kept, mut dropped) = (Vec::<Cue>::new(), 0);
    for item in list
        .split([',', ';', '\n'])
        .filter(|i| !i.trim().is_empty())
    {
        match cue_of(item, labels) {
            Some(cue) if kept.len() < MAX_CUES && !kept.iter().any(|k| k.label == cue.label) => {
                kept.push(cue);
            }
            _ => dropped += 1,
        }
    }
    if kept.is_empty() {
        return Err(format!(
            "no cue named a detector label with a weight in {list:?}"
        ));
    }
    Ok((kept, dropped))
}

/// One list item, `label weight` (or `label: weight`, or the label alone), if the label is
/// one of `labels` and the weight is in range.
fn cue_of(item: &str, labels: &[String]) -> Option<Cue> {
    let words: Vec<String> = item
        .to_lowercase()
        .replace(['_', ':', '=', '(', ')'], " ")
        .split_whitespace()
        .map(str::to_string)
        .collect();
    let (last, before) = words.split_last()?;
    let (weight, label) = match last.parse::<f32>() {
        Ok(w) => (w, before.join(" ")),
        Err(_) => (NAMED_WEIGHT, words.join(" ")),
    };
    let (lo, hi) = WEIGHT_RANGE;
    (weight.is_finite() && (lo..=hi).contains(&weight) && labels.contains(&label))
        .then_some(Cue { label, weight })
}

/// Asks `model` the cue prior of `brief` (goal `goal`) over the detector's context
/// `labels`, once, on a runtime of its own. Returns the cues and how many items of the
/// answer were dropped; an unreachable backend or an answer with no usable cue is an error
/// naming it (the caller keeps the documented table).
pub fn write_cue_prior(
    model: Arc<dyn LanguageModel>,
    brief: &str,
    goal: &str,
    labels: &[String],
) -> Result<(Vec<Cue>, usize)> {
    super::goal::ask_once(&model, &cue_request(brief, goal, labels), |text| {
        parse_cues(text, labels)
    })
    .map_err(|why| EngineError::Planner(format!("writing the cue prior: {why}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels() -> Vec<String> {
        ["rubble", "collapsed house", "smoke", "car", "open door"]
            .map(String::from)
            .to_vec()
    }

    fn call(cues: &str) -> String {
        format!(r#"{{"tool": "cue_prior", "args": {{"cues": "{cues}"}}, "reason": "signs"}}"#)
    }

    #[test]
    fn detector_labels_with_weights_in_range_are_kept_the_rest_counted() {
        let (cues, dropped) = parse_cues(
            &call("Smoke 1.6, collapsed_house: 1.5; rubble 9, unicorn 1.2, car 0.9, smoke 1.1"),
            &labels(),
        )
        .unwrap();
        let kept: Vec<(&str, f32)> = cues.iter().map(|c| (c.label.as_str(), c.weight)).collect();
        assert_eq!(
            kept,
            vec![("smoke", 1.6), ("collapsed house", 1.5), ("car", 0.9)]
        );
        // rubble out of range, unicorn not a label, the second smoke a repeat.
        assert_eq!(dropped, 3);
        // A label alone is a sign of the named weight.
        let (cues, _) = parse_cues(&call("collapsed_house, smoke"), &labels()).unwrap();
        assert_eq!(cues[0].label, "collapsed house");
        assert!(cues.iter().all(|c| c.weight == NAMED_WEIGHT));
    }

    #[test]
    fn an_answer_with_no_usable_cue_is_refused_with_why() {
        let refused = |text: &str| parse_cues(text, &labels()).unwrap_err();
        assert!(refused("smoke 1.6").contains("not a cue_prior call"));
        assert!(refused(&call("unicorn 1.2, dragon 2")).contains("no cue"));
        assert!(refused(&call("1.5, 2")).contains("no cue"));
        let other = r#"{"tool": "goal_size", "args": {"cues": "smoke 1.6"}}"#;
        assert!(refused(other).contains("not cue_prior"));
    }

    #[test]
    fn the_request_lists_the_labels_and_the_goal() {
        let r = cue_request("Find the person.", "person", &labels());
        assert_eq!(r.tools[0].name, CUE_TOOL);
        assert!(r.messages[0].content.contains("collapsed house"));
        assert!(r.messages[1].content.contains("Goal: person"));
    }
}
