//! JSON schemas built from the [`ToolSpec`]s: a tool's parameters (for `tools` in the
//! tool-call style) and the normalised answer (for `response_format` in the JSON-schema
//! style).

use super::json::Json;
use crate::tools::{ArgKind, ArgSpec, ToolSpec};

/// The schema of one argument. A text argument carries its limit both as `maxLength`
/// (enforced by grammar-constrained servers) and in its description (for a model that only
/// reads it).
pub(crate) fn arg_schema(arg: &ArgSpec) -> Json {
    match arg.kind {
        ArgKind::Number => Json::object([
            ("type", Json::str("number")),
            ("description", Json::str(arg.description.clone())),
        ]),
        ArgKind::Text { max_chars } => {
            let description = if arg.description.is_empty() {
                format!("at most {max_chars} characters")
            } else {
                format!("{} (at most {max_chars} characters)", arg.description)
            };
            Json::object([
                ("type", Json::str("string")),
                ("maxLength", Json::uint(max_chars as u64)),
                ("description", Json::str(description)),
            ])
        }
    }
}

/// The schema of a tool's `args` object: every argument, in order, all required, nothing
/// else allowed (what OpenAI's strict mode asks for; a tool without arguments takes `{}`).
pub(crate) fn parameters_schema(tool: &ToolSpec) -> Json {
    Json::object([
        ("type", Json::str("object")),
        (
            "properties",
            Json::Object(
                tool.args
                    .iter()
                    .map(|arg| (arg.name.clone(), arg_schema(arg)))
                    .collect(),
            ),
        ),
        (
            "required",
            Json::Array(
                tool.args
                    .iter()
                    .map(|arg| Json::str(arg.name.clone()))
                    .collect(),
            ),
        ),
        ("additionalProperties", Json::Bool(false)),
    ])
}

/// The `tools` entry of one tool: a function definition.
pub(crate) fn function_tool(tool: &ToolSpec) -> Json {
    Json::object([
        ("type", Json::str("function")),
        (
            "function",
            Json::object([
                ("name", Json::str(tool.name.clone())),
                ("description", Json::str(tool.description.clone())),
                ("parameters", parameters_schema(tool)),
            ]),
        ),
    ])
}

/// The schema of the normalised answer `{"tool": NAME, "args": {..}, "reason": TEXT}`.
///
/// The root is one object (OpenAI's strict mode refuses an `anyOf` at the root), so the
/// schema says "a tool of the set, and the arguments of one of the tools" without tying
/// the two together; the agent's parser checks that they belong together. Identical
/// argument schemas (every tool without arguments) appear once.
pub(crate) fn answer_schema(tools: &[ToolSpec]) -> Json {
    let mut args_variants: Vec<Json> = Vec::with_capacity(tools.len());
    for tool in tools {
        let schema = parameters_schema(tool);
        if !args_variants.contains(&schema) {
            args_variants.push(schema);
        }
    }
    let args = if args_variants.len() == 1 {
        args_variants.pop().unwrap_or(Json::Null)
    } else {
        Json::object([("anyOf", Json::Array(args_variants))])
    };
    Json::object([
        ("type", Json::str("object")),
        (
            "properties",
            Json::object([
                (
                    "tool",
                    Json::object([
                        ("type", Json::str("string")),
                        (
                            "enum",
                            Json::Array(tools.iter().map(|t| Json::str(t.name.clone())).collect()),
                        ),
                    ]),
                ),
                ("args", args),
                (
                    "reason",
                    Json::object([
                        ("type", Json::str("string")),
                        ("description", Json::str("why this tool, in one sentence")),
                    ]),
                ),
            ]),
        ),
        (
            "required",
            Json::Array(vec![
                Json::str("tool"),
                Json::str("args"),
                Json::str("reason"),
            ]),
        ),
        ("additionalProperties", Json::Bool(false)),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arg(name: &str, kind: ArgKind) -> ArgSpec {
        ArgSpec {
            name: name.into(),
            kind,
            description: format!("the {name}"),
        }
    }

    fn report_finding() -> ToolSpec {
        ToolSpec {
            name: "report_finding".into(),
            description: "report what was found where".into(),
            args: vec![
                arg("x", ArgKind::Number),
                arg("y", ArgKind::Number),
                arg("label", ArgKind::Text { max_chars: 40 }),
            ],
        }
    }

    fn no_args(name: &str) -> ToolSpec {
        ToolSpec {
            name: name.into(),
            description: String::new(),
            args: Vec::new(),
        }
    }

    #[test]
    fn parameters_list_arguments_in_order_all_required() {
        let text = parameters_schema(&report_finding()).to_text();
        assert_eq!(
            text,
            concat!(
                r#"{"type":"object","properties":{"#,
                r#""x":{"type":"number","description":"the x"},"#,
                r#""y":{"type":"number","description":"the y"},"#,
                r#""label":{"type":"string","maxLength":40,"description":"the label (at most 40 characters)"}},"#,
                r#""required":["x","y","label"],"additionalProperties":false}"#
            )
        );
    }

    #[test]
    fn a_tool_without_arguments_takes_an_empty_object() {
        let value: serde_json::Value =
            serde_json::from_str(&parameters_schema(&no_args("scan_area")).to_text())
                .unwrap_or_default();
        assert_eq!(value["properties"], serde_json::json!({}));
        assert_eq!(value["required"], serde_json::json!([]));
        assert_eq!(value["additionalProperties"], serde_json::json!(false));
    }

    #[test]
    fn function_tool_names_the_function() {
        let value: serde_json::Value =
            serde_json::from_str(&function_tool(&report_finding()).to_text()).unwrap_or_default();
        assert_eq!(value["type"], "function");
        assert_eq!(value["function"]["name"], "report_finding");
        assert_eq!(value["function"]["parameters"]["required"][2], "label");
    }

    #[test]
    fn answer_schema_lists_tools_and_deduplicated_argument_forms() {
        let tools = vec![
            no_args("next_frontier"),
            report_finding(),
            no_args("scan_area"),
        ];
        let text = answer_schema(&tools).to_text();
        // `tool` comes first, so a constrained decoder picks the tool before its arguments.
        let tool_at = text.find(r#""tool""#).unwrap_or(usize::MAX);
        let args_at = text.find(r#""args""#).unwrap_or(0);
        assert!(tool_at < args_at, "{text}");
        let value: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
        assert_eq!(
            value["properties"]["tool"]["enum"],
            serde_json::json!(["next_frontier", "report_finding", "scan_area"])
        );
        let variants = value["properties"]["args"]["anyOf"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        assert_eq!(variants.len(), 2, "{text}");
        assert_eq!(
            value["required"],
            serde_json::json!(["tool", "args", "reason"])
        );
    }

    #[test]
    fn answer_schema_with_one_argument_form_has_no_any_of() {
        let value: serde_json::Value = serde_json::from_str(
            &answer_schema(&[no_args("scan_area"), no_args("gimbal_sweep")]).to_text(),
        )
        .unwrap_or_default();
        assert_eq!(value["properties"]["args"]["type"], "object");
        assert!(value["properties"]["args"].get("anyOf").is_none());
    }
}
