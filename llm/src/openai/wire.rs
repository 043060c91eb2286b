//! The chat-completions wire format: the request body, and the completion read back.

use base64::Engine as _;
use serde_json::Value;

use super::answer;
use super::http::cut;
use super::json::Json;
use super::schema;
use super::RequestStyle;
use crate::chat::{ChatMessage, ChatRequest, Completion, Role};
use crate::error::LlmError;

/// The settings of a request that come from the configuration.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RequestSettings<'a> {
    /// The model's name on the server.
    pub(crate) model: &'a str,
    /// How the answer is asked for.
    pub(crate) style: RequestStyle,
    /// The sampling temperature.
    pub(crate) temperature: f64,
}

/// The JSON body of `POST /chat/completions`.
pub(crate) fn request_body(
    settings: &RequestSettings<'_>,
    request: &ChatRequest,
) -> Result<Json, LlmError> {
    let messages = request
        .messages
        .iter()
        .map(message)
        .collect::<Result<Vec<_>, _>>()?;
    let mut body = vec![
        ("model", Json::str(settings.model)),
        ("messages", Json::Array(messages)),
        ("max_tokens", Json::uint(u64::from(request.max_tokens))),
        ("temperature", Json::float(settings.temperature)),
        ("stream", Json::Bool(false)),
    ];
    // Without tools there is nothing to constrain the answer to (an empty `tools` list
    // with `tool_choice: required` is an error on every server).
    if !request.tools.is_empty() {
        match settings.style {
            RequestStyle::ToolCalls => {
                body.push((
                    "tools",
                    Json::Array(request.tools.iter().map(schema::function_tool).collect()),
                ));
                body.push(("tool_choice", Json::str("required")));
            }
            RequestStyle::JsonSchema => body.push((
                "response_format",
                Json::object([
                    ("type", Json::str("json_schema")),
                    (
                        "json_schema",
                        Json::object([
                            ("name", Json::str("tool_call")),
                            ("strict", Json::Bool(true)),
                            ("schema", schema::answer_schema(&request.tools)),
                        ]),
                    ),
                ]),
            )),
        }
    }
    Ok(Json::object(body))
}

fn role_name(role: Role) -> &'static str {
    match role {
        Role::System => "system",
        Role::User => "user",
        Role::Assistant => "assistant",
    }
}

/// One message: its text as a string, or, with images, content parts (the text first,
/// then each image as a `data:` URL).
fn message(message: &ChatMessage) -> Result<Json, LlmError> {
    let content = if message.images.is_empty() {
        Json::str(message.content.clone())
    } else {
        let mut parts = vec![Json::object([
            ("type", Json::str("text")),
            ("text", Json::str(message.content.clone())),
        ])];
        for (index, image) in message.images.iter().enumerate() {
            let mime = image_mime(image).ok_or_else(|| {
                LlmError::Unsupported(format!(
                    "image {index} of a {} message is neither PNG nor JPEG",
                    role_name(message.role)
                ))
            })?;
            let url = format!(
                "data:{mime};base64,{}",
                base64::engine::general_purpose::STANDARD.encode(image)
            );
            parts.push(Json::object([
                ("type", Json::str("image_url")),
                ("image_url", Json::object([("url", Json::str(url))])),
            ]));
        }
        Json::Array(parts)
    };
    Ok(Json::object([
        ("role", Json::str(role_name(message.role))),
        ("content", content),
    ]))
}

/// The image's MIME type from its magic bytes: PNG or JPEG.
pub(crate) fn image_mime(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else {
        None
    }
}

/// The completion in a `200` answer's body, its text normalised (see [`answer`]).
pub(crate) fn parse_completion(body: &[u8], request: &ChatRequest) -> Result<Completion, LlmError> {
    let value: Value = serde_json::from_slice(body).map_err(|e| {
        LlmError::Protocol(format!(
            "the body is not JSON ({e}): {:?}",
            cut(&String::from_utf8_lossy(body), 200)
        ))
    })?;
    let Some(choices) = value.get("choices") else {
        if let Some(error) = value.get("error") {
            let message = error
                .get("message")
                .and_then(Value::as_str)
                .map_or_else(|| error.to_string(), str::to_owned);
            return Err(LlmError::Protocol(format!(
                "the server says: {}",
                cut(&message, 200)
            )));
        }
        return Err(LlmError::Protocol(format!(
            "no \"choices\" in {:?}",
            cut(&value.to_string(), 200)
        )));
    };
    let message = choices
        .as_array()
        .and_then(|c| c.first())
        .and_then(|choice| choice.get("message"))
        .filter(|m| m.is_object())
        .ok_or_else(|| {
            LlmError::Protocol(format!(
                "no message in \"choices\": {:?}",
                cut(&choices.to_string(), 200)
            ))
        })?;
    let content = content_text(message.get("content"));
    // The current form (`tool_calls`) or the legacy one (`function_call`).
    let call = message
        .get("tool_calls")
        .and_then(Value::as_array)
        .and_then(|calls| {
            if calls.len() > 1 {
                log::debug!(
                    "{} tool calls in one answer; the first is taken",
                    calls.len()
                );
            }
            calls.first()
        })
        .map(|call| call.get("function").unwrap_or(call))
        .or_else(|| message.get("function_call"));
    let text = match call {
        Some(function) => {
            let name = function
                .get("name")
                .and_then(Value::as_str)
                .ok_or_else(|| {
                    LlmError::Protocol(format!(
                        "a tool call without a function name: {:?}",
                        cut(&function.to_string(), 200)
                    ))
                })?;
            let arguments = function.get("arguments").unwrap_or(&Value::Null);
            answer::from_tool_call(name, arguments, content.trim(), &request.tools)
        }
        None => answer::from_content(&content, &request.tools),
    };
    let usage = value.get("usage");
    let tokens = |key: &str| {
        usage
            .and_then(|u| u.get(key))
            .and_then(Value::as_u64)
            .map_or(0, |n| u32::try_from(n).unwrap_or(u32::MAX))
    };
    Ok(Completion {
        text,
        prompt_tokens: tokens("prompt_tokens"),
        completion_tokens: tokens("completion_tokens"),
    })
}

/// A message's content as text: a string, or the text parts of a content-part array
/// joined; empty when absent or `null`.
fn content_text(content: Option<&Value>) -> String {
    match content {
        Some(Value::String(text)) => text.clone(),
        Some(Value::Array(parts)) => parts
            .iter()
            .filter_map(|part| part.get("text").and_then(Value::as_str))
            .collect::<Vec<_>>()
            .join(""),
        _ => String::new(),
    }
}

/// The model ids in a `GET /models` answer (`{"data": [{"id": ..}, ..]}`), in its order.
pub(crate) fn parse_models(body: &[u8]) -> Result<Vec<String>, LlmError> {
    let value: Value = serde_json::from_slice(body).map_err(|e| {
        LlmError::Protocol(format!(
            "the model list is not JSON ({e}): {:?}",
            cut(&String::from_utf8_lossy(body), 200)
        ))
    })?;
    let data = value.get("data").and_then(Value::as_array).ok_or_else(|| {
        LlmError::Protocol(format!(
            "no \"data\" list in {:?}",
            cut(&value.to_string(), 200)
        ))
    })?;
    Ok(data
        .iter()
        .filter_map(|model| model.get("id").and_then(Value::as_str).map(str::to_owned))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::{ArgKind, ArgSpec, ToolSpec};

    fn request() -> ChatRequest {
        ChatRequest {
            messages: vec![
                ChatMessage::text(Role::System, "you fly a drone"),
                ChatMessage::text(Role::User, "where next?"),
            ],
            tools: vec![ToolSpec {
                name: "direct_move".into(),
                description: "fly to a point".into(),
                args: vec![
                    ArgSpec {
                        name: "x".into(),
                        kind: ArgKind::Number,
                        description: "east, m".into(),
                    },
                    ArgSpec {
                        name: "y".into(),
                        kind: ArgKind::Number,
                        description: "north, m".into(),
                    },
                ],
            }],
            max_tokens: 64,
        }
    }

    fn settings(style: RequestStyle) -> RequestSettings<'static> {
        RequestSettings {
            model: "m",
            style,
            temperature: 0.0,
        }
    }

    fn body(style: RequestStyle) -> Value {
        let json = request_body(&settings(style), &request()).unwrap_or_else(|e| panic!("{e}"));
        serde_json::from_str(&json.to_text()).unwrap_or_default()
    }

    #[test]
    fn tool_call_style_body() {
        let body = body(RequestStyle::ToolCalls);
        assert_eq!(body["model"], "m");
        assert_eq!(body["max_tokens"], 64);
        assert_eq!(
            body["messages"][1],
            serde_json::json!({"role": "user", "content": "where next?"})
        );
        assert_eq!(body["tools"][0]["function"]["name"], "direct_move");
        assert_eq!(body["tool_choice"], "required");
        assert!(body.get("response_format").is_none());
    }

    #[test]
    fn json_schema_style_body() {
        let body = body(RequestStyle::JsonSchema);
        assert_eq!(body["response_format"]["type"], "json_schema");
        assert_eq!(body["response_format"]["json_schema"]["strict"], true);
        assert_eq!(
            body["response_format"]["json_schema"]["schema"]["properties"]["tool"]["enum"],
            serde_json::json!(["direct_move"])
        );
        assert!(body.get("tools").is_none() && body.get("tool_choice").is_none());
    }

    #[test]
    fn no_tools_no_constraint() {
        let mut r = request();
        r.tools.clear();
        let json =
            request_body(&settings(RequestStyle::ToolCalls), &r).unwrap_or_else(|e| panic!("{e}"));
        let body: Value = serde_json::from_str(&json.to_text()).unwrap_or_default();
        assert!(body.get("tools").is_none() && body.get("tool_choice").is_none());
    }

    #[test]
    fn images_become_data_url_parts_and_unknown_images_are_refused() {
        let mut r = request();
        r.messages[1].images = vec![vec![0xFF, 0xD8, 0xFF, 0xE0, 1, 2]];
        let json =
            request_body(&settings(RequestStyle::ToolCalls), &r).unwrap_or_else(|e| panic!("{e}"));
        let body: Value = serde_json::from_str(&json.to_text()).unwrap_or_default();
        let parts = &body["messages"][1]["content"];
        assert_eq!(
            parts[0],
            serde_json::json!({"type": "text", "text": "where next?"})
        );
        assert_eq!(parts[1]["type"], "image_url");
        assert_eq!(
            parts[1]["image_url"]["url"],
            "data:image/jpeg;base64,/9j/4AEC"
        );
        r.messages[1].images = vec![b"GIF89a".to_vec()];
        assert!(matches!(
            request_body(&settings(RequestStyle::ToolCalls), &r),
            Err(LlmError::Unsupported(_))
        ));
    }

    #[test]
    fn completion_from_tool_calls_with_usage() {
        let body = br#"{"choices":[{"message":{"role":"assistant","content":null,
            "tool_calls":[{"id":"c1","type":"function","function":{"name":"direct_move","arguments":"{\"y\":2,\"x\":1}"}}]}}],
            "usage":{"prompt_tokens":120,"completion_tokens":9}}"#;
        let c = parse_completion(body, &request()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            c.text,
            r#"{"tool":"direct_move","args":{"x":1,"y":2},"reason":""}"#
        );
        assert_eq!((c.prompt_tokens, c.completion_tokens), (120, 9));
    }

    #[test]
    fn completion_from_legacy_function_call_and_part_content() {
        let body = br#"{"choices":[{"message":{"content":[{"type":"text","text":"go "},{"type":"text","text":"east"}],
            "function_call":{"name":"direct_move","arguments":{"x":1,"y":2}}}}]}"#;
        let c = parse_completion(body, &request()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            c.text,
            r#"{"tool":"direct_move","args":{"x":1,"y":2},"reason":"go east"}"#
        );
        assert_eq!((c.prompt_tokens, c.completion_tokens), (0, 0));
    }

    #[test]
    fn not_a_completion_is_protocol() {
        for body in [
            &b"<html>502</html>"[..],
            br#"{"object":"list"}"#,
            br#"{"choices":[]}"#,
            br#"{"choices":[{"text":"legacy completion"}]}"#,
            br#"{"error":{"message":"model not loaded"}}"#,
            br#"{"choices":[{"message":{"tool_calls":[{"function":{"arguments":"{}"}}]}}]}"#,
        ] {
            assert!(
                matches!(
                    parse_completion(body, &request()),
                    Err(LlmError::Protocol(_))
                ),
                "{}",
                String::from_utf8_lossy(body)
            );
        }
    }

    #[test]
    fn model_list() {
        let ids = parse_models(br#"{"object":"list","data":[{"id":"b"},{"id":"a"}]}"#)
            .unwrap_or_default();
        assert_eq!(ids, ["b", "a"]);
        assert!(parse_models(b"[]").is_err());
    }
}
