//! A language model's answer, validated into [`Tool`] calls (paper, Sec. "Control Loop
//! Architecture": "acts through a narrow tool set"). The answer form is one JSON object
//! `{"tool": NAME, "args": {..}, "reason": TEXT}` (or an array of up to
//! [`MAX_CALLS`] of them; JSON inside a ```json fence is accepted). Everything else is
//! refused with a reason the log keeps: text that is not JSON, an unknown tool, a missing
//! or non-finite argument, a coordinate off the search disk, over-long text, and a
//! broadcast that would send a tag the reflex and the gate own ([CONVERGE], [NOT FOUND],
//! [MISSION COMPLETE]).

use glam::Vec2;
use serde_json::Value;

use super::tools::{ArgDoc, TOOLS};
use crate::agent::Tool;
use crate::protocol::Tag;

/// The most calls one answer may make.
pub const MAX_CALLS: usize = 3;

/// How far beyond the search disk's rim a coordinate may lie, metres.
pub const DISK_MARGIN_M: f32 = 5.0;

/// An answer, validated.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Parsed {
    /// The calls that passed, in order.
    pub tools: Vec<Tool>,
    /// The model's stated reason for each call that passed, in the order of `tools`.
    pub reasons: Vec<Option<String>>,
    /// Why each refused call (or the whole answer) was refused.
    pub rejections: Vec<String>,
}

/// Validates `answer` against the tool set and the search `disk` (centre, radius).
pub fn parse(answer: &str, disk: (Vec2, f32)) -> Parsed {
    let mut out = Parsed::default();
    let value = match json_of(answer) {
        Some(v) => v,
        None => {
            out.rejections.push(format!(
                "answer is not a JSON tool call: {}",
                clip(answer, 80)
            ));
            return out;
        }
    };
    let calls = match value {
        Value::Array(calls) => calls,
        call => vec![call],
    };
    if calls.is_empty() {
        out.rejections.push("answer calls no tool".into());
    }
    for (i, call) in calls.into_iter().enumerate() {
        if i >= MAX_CALLS {
            out.rejections
                .push(format!("more than {MAX_CALLS} calls: the rest ignored"));
            break;
        }
        match one_call(&call, disk) {
            Ok((tool, reason)) => {
                out.tools.push(tool);
                out.reasons.push(reason);
            }
            Err(why) => out.rejections.push(why),
        }
    }
    out
}

/// The JSON value in `answer`: the whole text, a fenced block, or the span from its first
/// `{` or `[` to its last `}` or `]`.
fn json_of(answer: &str) -> Option<Value> {
    let text = answer.trim();
    if let Ok(v) = serde_json::from_str(text) {
        return Some(v);
    }
    let start = text.find(['{', '['])?;
    let end = text.rfind(['}', ']'])?;
    (end > start)
        .then(|| serde_json::from_str(&text[start..=end]).ok())
        .flatten()
}

/// One call: its tool and its reason, or why it is refused.
fn one_call(call: &Value, disk: (Vec2, f32)) -> Result<(Tool, Option<String>), String> {
    let name = call
        .get("tool")
        .or_else(|| call.get("name"))
        .and_then(Value::as_str)
        .ok_or_else(|| {
            format!(
                "a call without a tool name: {}",
                clip(&call.to_string(), 80)
            )
        })?;
    let doc = TOOLS
        .iter()
        .find(|d| d.name == name)
        .ok_or_else(|| format!("unknown tool `{}`", clip(name, 40)))?;
    let args = call.get("args").or_else(|| call.get("arguments"));
    let empty = serde_json::Map::new();
    let args = match args {
        None | Some(Value::Null) => &empty,
        Some(Value::Object(m)) => m,
        Some(_) => return Err(format!("{name}: `args` is not an object")),
    };
    let number = |key: &str| -> Result<f32, String> {
        let x = args
            .get(key)
            .and_then(Value::as_f64)
            .ok_or_else(|| format!("{name}: argument `{key}` missing or not a number"))?;
        let x = x as f32;
        x.is_finite()
            .then_some(x)
            .ok_or_else(|| format!("{name}: argument `{key}` is not finite"))
    };
    let text = |arg: &ArgDoc| -> Result<String, String> {
        let s = args
            .get(arg.name)
            .and_then(Value::as_str)
            .ok_or_else(|| format!("{name}: argument `{}` missing or not text", arg.name))?;
        let clean: String = s
            .chars()
            .filter(|c| !c.is_control())
            .map(|c| if matches!(c, '[' | ']') { ' ' } else { c })
            .collect();
        let clean = clean.trim().to_string();
        let max = arg.max_chars.unwrap_or(usize::MAX);
        if clean.is_empty() {
            Err(format!("{name}: argument `{}` is empty", arg.name))
        } else if clean.chars().count() > max {
            Err(format!(
                "{name}: argument `{}` over {max} characters",
                arg.name
            ))
        } else {
            Ok(clean)
        }
    };
    let point = || -> Result<Vec2, String> {
        let p = Vec2::new(number("x")?, number("y")?);
        if p.distance(disk.0) > disk.1 + DISK_MARGIN_M {
            return Err(format!(
                "{name}: ({:.1}, {:.1}) is off the search disk",
                p.x, p.y
            ));
        }
        Ok(p)
    };
    let arg = |key: &str| doc.args.iter().find(|a| a.name == key);
    let text_of = |key: &str| arg(key).map_or_else(|| Err(format!("{name}: no `{key}`")), text);
    let tool = match name {
        "direct_move" => Tool::DirectMove(point()?),
        "next_frontier" => Tool::NextFrontier,
        "coverage_waypoint" => Tool::CoverageWaypoint,
        "gimbal_sweep" => Tool::GimbalSweep,
        "scan_area" => Tool::ScanArea,
        "report_finding" => Tool::ReportFinding(point()?, text_of("label")?),
        "broadcast" => {
            let said = text_of("text")?;
            if let Some(tag) = reserved_tag(&said) {
                return Err(format!(
                    "broadcast refused: [{}] is the reflex's and the gate's to send",
                    tag.text()
                ));
            }
            Tool::Broadcast(said)
        }
        "strategize" => Tool::Strategize(text_of("text")?),
        other => return Err(format!("unknown tool `{}`", clip(other, 40))),
    };
    let reason = call
        .get("reason")
        .and_then(Value::as_str)
        .map(|r| clip(r.trim(), 200))
        .filter(|r| !r.is_empty());
    Ok((tool, reason))
}

/// The tags only the reflex and the arrival gate send.
const RESERVED: [Tag; 3] = [Tag::Converge, Tag::NotFound, Tag::MissionComplete];

/// The reserved tag `text` names, if any (any case, with or without brackets).
fn reserved_tag(text: &str) -> Option<Tag> {
    let lower = text.to_lowercase();
    RESERVED
        .into_iter()
        .find(|t| lower.contains(&t.text().to_lowercase()))
}

/// At most `n` characters of `s`.
fn clip(s: &str, n: usize) -> String {
    s.chars().take(n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const DISK: (Vec2, f32) = (Vec2::ZERO, 50.0);

    #[test]
    fn good_answers_become_tools() {
        let p = parse(
            r#"{"tool": "direct_move", "args": {"x": 12, "y": -30.5}, "reason": "barn"}"#,
            DISK,
        );
        assert_eq!(p.tools, vec![Tool::DirectMove(Vec2::new(12.0, -30.5))]);
        assert_eq!(p.reasons, vec![Some("barn".to_string())]);
        assert!(p.rejections.is_empty());
        let fenced = "Sure!\n```json\n{\"tool\": \"scan_area\", \"args\": {}}\n```";
        assert_eq!(parse(fenced, DISK).tools, vec![Tool::ScanArea]);
        let two = r#"[{"tool": "next_frontier"}, {"tool": "broadcast", "args": {"text": "I take the east"}}]"#;
        assert_eq!(
            parse(two, DISK).tools,
            vec![
                Tool::NextFrontier,
                Tool::Broadcast("I take the east".into())
            ]
        );
    }

    #[test]
    fn bad_answers_are_refused_with_a_reason() {
        let cases = [
            ("not json at all", "not a JSON tool call"),
            (r#"{"tool": "fly_home"}"#, "unknown tool"),
            (
                r#"{"tool": "direct_move", "args": {"x": 1}}"#,
                "`y` missing",
            ),
            (
                r#"{"tool": "direct_move", "args": {"x": 900, "y": 0}}"#,
                "off the search disk",
            ),
            (
                r#"{"tool": "broadcast", "args": {"text": "[MISSION COMPLETE] found"}}"#,
                "gate's",
            ),
            (
                r#"{"tool": "broadcast", "args": {"text": "converge on me"}}"#,
                "gate's",
            ),
            (r#"{"tool": "strategize", "args": {"text": ""}}"#, "empty"),
            (
                r#"{"tool": "direct_move", "args": [1, 2]}"#,
                "not an object",
            ),
        ];
        for (answer, why) in cases {
            let p = parse(answer, DISK);
            assert!(p.tools.is_empty(), "{answer}");
            assert!(
                p.rejections.iter().any(|r| r.contains(why)),
                "{answer}: {:?}",
                p.rejections
            );
        }
        let long = format!(
            r#"{{"tool": "broadcast", "args": {{"text": "{}"}}}}"#,
            "x".repeat(500)
        );
        assert!(parse(&long, DISK).rejections[0].contains("over 160"));
    }

    proptest::proptest! {
        /// Whatever a model says, the parser answers (no panic), and every tool it lets
        /// through has finite coordinates on the disk.
        #[test]
        fn any_text_is_parsed_or_refused(s in "\\PC{0,200}") {
            let p = parse(&s, DISK);
            for t in &p.tools {
                if let Tool::DirectMove(q) | Tool::ReportFinding(q, _) = t {
                    proptest::prop_assert!(q.is_finite() && q.length() <= 55.0);
                }
            }
        }

        /// Structured garbage: random tool names, argument values and nesting.
        #[test]
        fn any_json_call_is_parsed_or_refused(
            name in proptest::sample::select(vec!["direct_move", "report_finding", "broadcast", "x", ""]),
            x in proptest::num::f64::ANY,
            y in -1e6f64..1e6,
            text in "\\PC{0,300}",
        ) {
            let call = serde_json::json!({"tool": name, "args": {"x": x, "y": y, "text": text, "label": text}});
            let p = parse(&call.to_string(), DISK);
            proptest::prop_assert_eq!(p.tools.len() + p.rejections.len(), 1);
        }
    }
}
