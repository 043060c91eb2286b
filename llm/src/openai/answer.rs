//! From what the server answered to the normalised answer text of [`crate::tools`].
//!
//! Nothing here validates the answer (that is the agent parser's work) and nothing is
//! invented: a tool call is rewritten into the normalised form, a JSON object found in the
//! content is passed on as the model wrote it, and anything else goes on as raw text for
//! the parser to reject.

use serde_json::{Map, Value};

use super::json::Json;
use crate::tools::ToolSpec;

/// The normalised answer for a tool call `name(arguments)` with `reason`.
///
/// `arguments` is what the server sent: usually a string holding a JSON object (OpenAI),
/// sometimes the object itself. An empty string stands for `{}` (some servers send that
/// for a tool without arguments). Arguments that are no JSON object go on as they are, in
/// `args`, for the parser to reject. The keys of `args` follow the tool's argument order,
/// any others after them (sorted).
pub(crate) fn from_tool_call(
    name: &str,
    arguments: &Value,
    reason: &str,
    tools: &[ToolSpec],
) -> String {
    let args = match arguments {
        Value::Object(map) => ordered_args(map.clone(), name, tools),
        Value::String(text) if text.trim().is_empty() => Json::Object(Vec::new()),
        Value::String(text) => match serde_json::from_str::<Value>(text) {
            Ok(Value::Object(map)) => ordered_args(map, name, tools),
            _ => Json::str(text.clone()),
        },
        Value::Null => Json::Object(Vec::new()),
        other => Json::from(other.clone()),
    };
    Json::object([
        ("tool", Json::str(name)),
        ("args", args),
        ("reason", Json::str(reason)),
    ])
    .to_text()
}

/// The normalised answer for an answer given as content text.
///
/// A JSON object in the content (bare, in a Markdown code fence, or with prose around it)
/// is passed on verbatim; an object in the tool-call shape some models write into the
/// content, `{"name": NAME, "arguments": {..}}` (or `"parameters"`), is rewritten into the
/// normalised form. Anything else goes on unchanged.
pub(crate) fn from_content(content: &str, tools: &[ToolSpec]) -> String {
    let Some(object_text) = extract_json_object(content) else {
        return content.to_owned();
    };
    if let Ok(Value::Object(object)) = serde_json::from_str::<Value>(object_text) {
        if !object.contains_key("tool") {
            if let Some(Value::String(name)) = object.get("name") {
                if let Some(arguments) =
                    object.get("arguments").or_else(|| object.get("parameters"))
                {
                    return from_tool_call(name, arguments, "", tools);
                }
            }
        }
    }
    object_text.to_owned()
}

/// The JSON object in `content`, as a slice of it: the whole (trimmed) content if it is
/// one, else the inside of the first Markdown code fence that holds one (```` ```json ````
/// or bare ```` ``` ````), else the span from the first `{` to the last `}` if that is one.
/// `None` when there is none.
pub(crate) fn extract_json_object(content: &str) -> Option<&str> {
    let trimmed = content.trim();
    if is_json_object(trimmed) {
        return Some(trimmed);
    }
    if let Some(inner) = fenced_json(content) {
        return Some(inner);
    }
    let start = content.find('{')?;
    let end = content.rfind('}')?;
    let span = content.get(start..=end)?;
    is_json_object(span).then_some(span)
}

/// The inside of the first code fence whose body is a JSON object. The fence's info
/// string (`json`, `JSON`, nothing) runs to the end of its line; a fence on one line,
/// ```` ```{..}``` ````, has none.
fn fenced_json(content: &str) -> Option<&str> {
    let mut rest = content;
    while let Some(open) = rest.find("```") {
        let after_open = rest.get(open + 3..)?;
        let close = after_open.find("```")?;
        let inside = after_open.get(..close)?;
        let body = if inside.trim_start().starts_with('{') {
            inside
        } else {
            inside
                .find('\n')
                .and_then(|i| inside.get(i + 1..))
                .unwrap_or("")
        };
        let body = body.trim();
        if is_json_object(body) {
            return Some(body);
        }
        rest = after_open.get(close + 3..)?;
    }
    None
}

fn is_json_object(text: &str) -> bool {
    text.starts_with('{') && matches!(serde_json::from_str::<Value>(text), Ok(Value::Object(_)))
}

/// `args` with the tool's arguments first, in its order, then any others (sorted).
fn ordered_args(mut map: Map<String, Value>, name: &str, tools: &[ToolSpec]) -> Json {
    let mut pairs = Vec::with_capacity(map.len());
    if let Some(tool) = tools.iter().find(|t| t.name == name) {
        for arg in &tool.args {
            if let Some(value) = map.remove(&arg.name) {
                pairs.push((arg.name.clone(), Json::from(value)));
            }
        }
    }
    pairs.extend(map.into_iter().map(|(k, v)| (k, Json::from(v))));
    Json::Object(pairs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::{ArgKind, ArgSpec};
    use proptest::prelude::*;

    fn tools() -> Vec<ToolSpec> {
        let arg = |name: &str, kind| ArgSpec {
            name: name.into(),
            kind,
            description: String::new(),
        };
        vec![
            ToolSpec {
                name: "report_finding".into(),
                description: String::new(),
                args: vec![
                    arg("x", ArgKind::Number),
                    arg("y", ArgKind::Number),
                    arg("label", ArgKind::Text { max_chars: 40 }),
                ],
            },
            ToolSpec {
                name: "scan_area".into(),
                description: String::new(),
                args: Vec::new(),
            },
        ]
    }

    #[test]
    fn tool_call_arguments_string_in_argument_order() {
        let arguments = Value::String(r#"{"label": "person", "y": -3, "x": 12.5}"#.into());
        assert_eq!(
            from_tool_call("report_finding", &arguments, "saw one", &tools()),
            r#"{"tool":"report_finding","args":{"x":12.5,"y":-3,"label":"person"},"reason":"saw one"}"#
        );
    }

    #[test]
    fn tool_call_arguments_object_and_extra_keys_after() {
        let arguments = serde_json::json!({"zeta": 1, "label": "car", "x": 1, "y": 2, "alpha": 0});
        assert_eq!(
            from_tool_call("report_finding", &arguments, "", &tools()),
            r#"{"tool":"report_finding","args":{"x":1,"y":2,"label":"car","alpha":0,"zeta":1},"reason":""}"#
        );
    }

    #[test]
    fn tool_call_empty_or_bad_arguments() {
        assert_eq!(
            from_tool_call("scan_area", &Value::String(String::new()), "", &tools()),
            r#"{"tool":"scan_area","args":{},"reason":""}"#
        );
        assert_eq!(
            from_tool_call("scan_area", &Value::String("x=1".into()), "", &tools()),
            r#"{"tool":"scan_area","args":"x=1","reason":""}"#
        );
    }

    #[test]
    fn content_object_passes_through_verbatim() {
        let text = r#"{"tool": "scan_area", "args": {}, "reason": "look around"}"#;
        assert_eq!(from_content(&format!("  {text}\n"), &tools()), text);
    }

    #[test]
    fn fenced_content_object() {
        let text = r#"{"tool": "scan_area", "args": {}, "reason": "x"}"#;
        assert_eq!(
            extract_json_object(&format!("```json\n{text}\n```")),
            Some(text)
        );
        assert_eq!(
            extract_json_object(&format!("Sure!\n```\n{text}\n```\nDone.")),
            Some(text)
        );
        assert_eq!(extract_json_object(&format!("```{text}```")), Some(text));
        // A first fence without JSON, then one with it.
        let two = format!("```text\nhello {{\n```\nthen\n```JSON\n{text}\n```");
        assert_eq!(extract_json_object(&two), Some(text));
    }

    #[test]
    fn object_inside_prose() {
        let text = r#"{"tool": "scan_area", "args": {}, "reason": "x"}"#;
        assert_eq!(
            extract_json_object(&format!("I will call {text} now.")),
            Some(text)
        );
    }

    #[test]
    fn no_object_passes_raw_text() {
        for content in [
            "",
            "I think we should scan.",
            "[1, 2]",
            "{not json}",
            "```json\n```",
            "}{",
        ] {
            assert_eq!(from_content(content, &tools()), content);
        }
    }

    #[test]
    fn name_arguments_shape_is_normalised() {
        let content =
            r#"{"name": "report_finding", "arguments": {"y": 2, "x": 1, "label": "dog"}}"#;
        assert_eq!(
            from_content(content, &tools()),
            r#"{"tool":"report_finding","args":{"x":1,"y":2,"label":"dog"},"reason":""}"#
        );
        let content = r#"{"name": "scan_area", "parameters": {}}"#;
        assert_eq!(
            from_content(content, &tools()),
            r#"{"tool":"scan_area","args":{},"reason":""}"#
        );
    }

    fn fragments() -> impl Strategy<Value = String> {
        let piece = prop_oneof![
            Just("```".to_owned()),
            Just("```json\n".to_owned()),
            Just("{".to_owned()),
            Just("}".to_owned()),
            Just("\"".to_owned()),
            Just("\n".to_owned()),
            Just(r#"{"tool":"scan_area","args":{},"reason":"é"}"#.to_owned()),
            Just(":".to_owned()),
            Just("ü€😀".to_owned()),
            any::<String>(),
        ];
        proptest::collection::vec(piece, 0..12).prop_map(|pieces| pieces.concat())
    }

    proptest! {
        #[test]
        fn extractor_never_panics_on_any_string(content in any::<String>()) {
            let found = extract_json_object(&content);
            if let Some(object) = found {
                prop_assert!(content.contains(object));
                prop_assert!(is_json_object(object));
            }
            let _ = from_content(&content, &tools());
        }

        #[test]
        fn extractor_never_panics_on_fence_and_brace_soup(content in fragments()) {
            if let Some(object) = extract_json_object(&content) {
                prop_assert!(content.contains(object));
                prop_assert!(is_json_object(object));
            }
            let _ = from_content(&content, &tools());
        }
    }
}
