//! A goal noun the height table lacks, sized by the planner's language model (paper, Sec.
//! "Scale-Derived Parameters": the scale law needs the goal's height `h`, which the paper
//! models "on the goal noun"; the table in `assets/goal_heights.toml` knows about 40).
//!
//! [`estimate_goal`] asks the configured backend once, before the mission, for the noun as
//! the brief writes it, its upright height and its smaller horizontal extent, in the same
//! one-call answer form the turns use (so the embedded model's decoding is constrained to
//! it). The answer is validated ([`parse_estimate`]) and becomes a [`GoalEntry`] in the
//! [`MissionConfig`](crate::mission::MissionConfig)'s `goal_estimates`: the mission's
//! `.events` header records it, so a replay needs no model.

use std::sync::Arc;

use heroic_llm::{ArgKind, ArgSpec, ChatMessage, ChatRequest, LanguageModel, Role, ToolSpec};
use heroic_robot::scale_law::{GoalEntry, ScaleLaw};
use serde::Deserialize;

use crate::error::{EngineError, Result};

/// The tool the model answers with.
pub const GOAL_TOOL: &str = "goal_size";

/// Heights an estimate may give, metres: a coin to a tall tower.
pub const HEIGHT_RANGE_M: (f32, f32) = (0.02, 400.0);

/// The most a depth (smaller horizontal extent) may be, metres.
pub const DEPTH_MAX_M: f32 = 400.0;

/// The longest noun an answer may give, characters.
const NOUN_MAX_CHARS: usize = 40;

/// Answer tokens allowed (the call is short).
const MAX_TOKENS: u32 = 96;

const SYSTEM: &str = "You size objects for a search robot's camera. The mission brief names \
the object to find. Call goal_size with: noun, the object's noun exactly as the brief writes \
it (one to three words); height_m, its typical upright height in metres; depth_m, its smaller \
horizontal extent in metres for a building, vehicle or structure, else 0.";

/// The chat request asking the size of `brief`'s goal.
pub fn goal_request(brief: &str) -> ChatRequest {
    let number = |name: &str, description: &str| ArgSpec {
        name: name.into(),
        kind: ArgKind::Number,
        description: description.into(),
    };
    let tool = ToolSpec {
        name: GOAL_TOOL.into(),
        description: "The goal object's noun as written in the brief, and its size".into(),
        args: vec![
            ArgSpec {
                name: "noun".into(),
                kind: ArgKind::Text {
                    max_chars: NOUN_MAX_CHARS,
                },
                description: "the goal's noun as the brief writes it".into(),
            },
            number("height_m", "typical upright height, metres"),
            number(
                "depth_m",
                "smaller horizontal extent of a structure, metres; 0 if small",
            ),
        ],
    };
    ChatRequest {
        messages: vec![
            ChatMessage::text(Role::System, SYSTEM),
            ChatMessage::text(Role::User, format!("Mission brief: {brief}")),
        ],
        tools: vec![tool],
        max_tokens: MAX_TOKENS,
    }
}

/// The answer's form.
#[derive(Deserialize)]
struct Answer {
    tool: String,
    args: Args,
}

/// The answer's arguments.
#[derive(Deserialize)]
struct Args {
    noun: String,
    height_m: f32,
    #[serde(default)]
    depth_m: f32,
}

/// The [`GoalEntry`] an answer `text` gives for `brief`, validated: the one tool, a noun the
/// brief contains (the scale law then finds it there), a height in [`HEIGHT_RANGE_M`], a
/// depth from 0 to [`DEPTH_MAX_M`] (0: a small object, no depth).
pub fn parse_estimate(brief: &str, text: &str) -> std::result::Result<GoalEntry, String> {
    let text = text.trim();
    let body = text
        .strip_prefix("```json")
        .and_then(|t| t.strip_suffix("```"))
        .unwrap_or(text);
    let answer: Answer =
        serde_json::from_str(body.trim()).map_err(|e| format!("not a {GOAL_TOOL} call: {e}"))?;
    if answer.tool != GOAL_TOOL {
        return Err(format!("called {:?}, not {GOAL_TOOL}", answer.tool));
    }
    let Args {
        noun,
        height_m,
        depth_m,
    } = answer.args;
    // As the brief's parse reads words: lower case, `wind_turbine` as `wind turbine`.
    let noun = noun
        .to_lowercase()
        .replace(['_', '-'], " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    if !noun.chars().any(char::is_alphanumeric) {
        return Err(format!("named no noun ({:?})", noun));
    }
    let (lo, hi) = HEIGHT_RANGE_M;
    if !(height_m.is_finite() && (lo..=hi).contains(&height_m)) {
        return Err(format!("height {height_m} m is outside {lo}-{hi} m"));
    }
    if !(depth_m.is_finite() && (0.0..=DEPTH_MAX_M).contains(&depth_m)) {
        return Err(format!("depth {depth_m} m is outside 0-{DEPTH_MAX_M} m"));
    }
    let entry = GoalEntry {
        noun: noun.clone(),
        height_m,
        depth_m: (depth_m > 0.0).then_some(depth_m),
        synonyms: Vec::new(),
    };
    // The noun must be the brief's goal once the table knows it.
    match ScaleLaw::from_text_with(brief, std::slice::from_ref(&entry)) {
        Ok((parsed, _)) if parsed.goal.noun == noun => Ok(entry),
        Ok((parsed, _)) => Err(format!(
            "named {noun:?}, but the brief's goal is then {:?}",
            parsed.goal.noun
        )),
        Err(_) => Err(format!("named {noun:?}, which the brief does not contain")),
    }
}

/// Asks `model` the size of `brief`'s goal, once, on a runtime of its own, and validates the
/// answer ([`parse_estimate`]). An unreachable backend or an invalid answer is an error
/// naming it.
pub fn estimate_goal(model: Arc<dyn LanguageModel>, brief: &str) -> Result<GoalEntry> {
    ask_once(&model, &goal_request(brief), |text| {
        parse_estimate(brief, text)
    })
    .map_err(|why| EngineError::Planner(format!("estimating the brief's goal: {why}")))
}

/// Asks `model` `request` once, on a runtime of its own (the mission's has not started),
/// and reads its answer with `read`; the error says why, naming the model when it answered.
pub(crate) fn ask_once<T>(
    model: &Arc<dyn LanguageModel>,
    request: &ChatRequest,
    read: impl FnOnce(&str) -> std::result::Result<T, String>,
) -> std::result::Result<T, String> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start a runtime: {e}"))?;
    let completion = runtime
        .block_on(model.complete(request))
        .map_err(|e| e.to_string())?;
    read(&completion.text).map_err(|why| {
        let info = model.info();
        format!("{}/{} {why}", info.backend, info.model)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const BRIEF: &str = "Find the wind turbine on the ridge.";

    fn call(noun: &str, height: f32, depth: f32) -> String {
        format!(
            r#"{{"tool": "goal_size", "args": {{"noun": "{noun}", "height_m": {height}, "depth_m": {depth}}}, "reason": "typical"}}"#
        )
    }

    #[test]
    fn a_noun_of_the_brief_with_a_plausible_size_is_an_entry() {
        let entry = parse_estimate(BRIEF, &call("Wind turbine", 80.0, 4.0)).unwrap();
        assert_eq!(entry.noun, "wind turbine");
        assert_eq!((entry.height_m, entry.depth_m), (80.0, Some(4.0)));
        let small = parse_estimate(BRIEF, &call("wind turbine", 80.0, 0.0)).unwrap();
        assert_eq!(small.depth_m, None);
        // Written as an identifier (SmolLM2-135M does), it is still the brief's noun.
        let snake = parse_estimate(BRIEF, &call("Wind_Turbine", 80.0, 0.0)).unwrap();
        assert_eq!(snake.noun, "wind turbine");
        // The scale law now derives from it.
        let (brief, law) = ScaleLaw::from_text_with(BRIEF, &[entry]).unwrap();
        assert_eq!(brief.goal.height_m, 80.0);
        assert!(law.r_max_m > 100.0, "{}", law.r_max_m);
    }

    #[test]
    fn answers_that_do_not_size_the_briefs_goal_are_refused_with_why() {
        let refused = |text: &str| parse_estimate(BRIEF, text).unwrap_err();
        assert!(refused("eighty metres").contains("not a goal_size call"));
        assert!(refused(&call("lighthouse", 30.0, 0.0)).contains("does not contain"));
        assert!(refused(&call("wind turbine", -3.0, 0.0)).contains("outside"));
        assert!(refused(&call("wind turbine", 9000.0, 0.0)).contains("outside"));
        assert!(refused(&call("wind turbine", 80.0, -1.0)).contains("depth"));
        assert!(refused(&call("_", 80.0, 0.0)).contains("named no noun"));
        assert!(refused(&call("", 80.0, 0.0)).contains("named no noun"));
        let other_tool = r#"{"tool": "broadcast", "args": {"noun": "wind turbine", "height_m": 80, "depth_m": 0}}"#;
        assert!(refused(other_tool).contains("not goal_size"));
        // A noun that is not the brief's goal once known: the hut comes first.
        let by_the_hut = "Find the hut by the wind turbine.";
        assert!(parse_estimate(by_the_hut, &call("wind turbine", 80.0, 0.0))
            .unwrap_err()
            .contains("goal is then \"hut\""));
    }

    #[test]
    fn the_request_offers_the_one_tool() {
        let r = goal_request(BRIEF);
        assert_eq!(r.tools.len(), 1);
        assert_eq!(r.tools[0].name, GOAL_TOOL);
        assert!(r.messages[1].content.contains("wind turbine"));
    }
}
