//! The OpenAI-compatible client against a loopback HTTP/1.1 server (tests/support): the
//! real client, real sockets, hand-written answers.

mod support;

use std::time::{Duration, Instant};

use base64::Engine as _;
use heroic_llm::openai::{OpenAi, OpenAiConfig, RequestStyle};
use heroic_llm::{ChatMessage, ChatRequest, LanguageModel, LlmError, Role};
use serde_json::{json, Value};
use support::{
    agent_tools, content_completion, run, tool_call_completion, Answer, Server, TestResult,
};

fn request() -> ChatRequest {
    ChatRequest {
        messages: vec![
            ChatMessage::text(Role::System, "You command a search drone. Call one tool."),
            ChatMessage::text(Role::User, "A person was seen at (12.5, -30)."),
        ],
        tools: agent_tools(),
        max_tokens: 128,
    }
}

/// A client for `server`, no key, quick time-outs and retries.
fn config(server: &Server) -> OpenAiConfig {
    OpenAiConfig {
        api_key_env: None,
        timeout_s: 5.0,
        ..OpenAiConfig::new(server.base_url.clone(), "test-model")
    }
}

fn parsed(text: &str) -> Result<Value, serde_json::Error> {
    serde_json::from_str(text)
}

#[test]
fn a_tool_call_answer_is_normalised_and_the_request_carries_everything() -> TestResult {
    run(async {
        let server = Server::start(vec![Answer::ok(tool_call_completion(
            "report_finding",
            r#"{"label": "person", "y": -30, "x": 12.5}"#,
            Some("a person, reported where seen"),
        ))])
        .await?;
        std::env::set_var("HEROIC_TEST_OPENAI_KEY_A", "sk-test-a");
        let client = OpenAi::new(OpenAiConfig {
            api_key_env: Some("HEROIC_TEST_OPENAI_KEY_A".into()),
            ..config(&server)
        })?;
        assert!(client.has_api_key());
        let completion = client.complete(&request()).await?;

        assert_eq!(
            completion.text,
            r#"{"tool":"report_finding","args":{"x":12.5,"y":-30,"label":"person"},"reason":"a person, reported where seen"}"#
        );
        let answer = parsed(&completion.text)?;
        assert_eq!(answer["tool"], "report_finding");
        assert_eq!(
            answer["args"],
            json!({"x": 12.5, "y": -30, "label": "person"})
        );
        assert_eq!(
            (completion.prompt_tokens, completion.completion_tokens),
            (321, 17)
        );

        let requests = server.requests();
        assert_eq!(requests.len(), 1);
        let sent = &requests[0];
        assert_eq!(
            (sent.method.as_str(), sent.path.as_str()),
            ("POST", "/v1/chat/completions")
        );
        assert_eq!(sent.header("authorization"), Some("Bearer sk-test-a"));
        assert_eq!(sent.header("content-type"), Some("application/json"));
        let body = sent.json();
        assert_eq!(body["model"], "test-model");
        assert_eq!(body["max_tokens"], 128);
        assert_eq!(body["temperature"], 0.0);
        assert_eq!(
            body["messages"],
            json!([
                {"role": "system", "content": "You command a search drone. Call one tool."},
                {"role": "user", "content": "A person was seen at (12.5, -30)."}
            ])
        );
        assert_eq!(body["tool_choice"], "required");
        let tools = body["tools"].as_array().cloned().unwrap_or_default();
        let names: Vec<&str> = tools
            .iter()
            .filter_map(|t| t["function"]["name"].as_str())
            .collect();
        assert_eq!(
            names,
            [
                "direct_move",
                "next_frontier",
                "coverage_waypoint",
                "gimbal_sweep",
                "scan_area",
                "report_finding",
                "broadcast",
                "strategize"
            ]
        );
        assert!(tools.iter().all(|t| t["type"] == "function"));
        assert_eq!(
            tools[5]["function"]["parameters"],
            json!({
                "type": "object",
                "properties": {
                    "x": {"type": "number", "description": "east, m"},
                    "y": {"type": "number", "description": "north, m"},
                    "label": {"type": "string", "maxLength": 40, "description": "what it is (at most 40 characters)"}
                },
                "required": ["x", "y", "label"],
                "additionalProperties": false
            })
        );
        assert_eq!(tools[1]["function"]["parameters"]["properties"], json!({}));
        assert_eq!(
            tools[6]["function"]["parameters"]["properties"]["text"]["maxLength"],
            160
        );
        assert_eq!(
            tools[7]["function"]["parameters"]["properties"]["text"]["maxLength"],
            200
        );
        assert!(body.get("response_format").is_none());
        Ok(())
    })
}

#[test]
fn no_key_in_the_environment_means_no_authorization_header() -> TestResult {
    run(async {
        let server = Server::start(vec![Answer::ok(tool_call_completion(
            "scan_area",
            "",
            None,
        ))])
        .await?;
        let client = OpenAi::new(OpenAiConfig {
            api_key_env: Some("HEROIC_TEST_OPENAI_KEY_NEVER_SET".into()),
            ..config(&server)
        })?;
        assert!(!client.has_api_key());
        let completion = client.complete(&request()).await?;
        assert_eq!(
            completion.text,
            r#"{"tool":"scan_area","args":{},"reason":""}"#
        );
        let requests = server.requests();
        assert_eq!(requests.len(), 1);
        assert_eq!(requests[0].header("authorization"), None);
        Ok(())
    })
}

#[test]
fn a_json_schema_answer_in_the_content_passes_through() -> TestResult {
    run(async {
        let answer = r#"{"tool": "direct_move", "args": {"x": 40.0, "y": -12.0}, "reason": "the operator asked"}"#;
        let server = Server::start(vec![Answer::ok(content_completion(answer))]).await?;
        let client = OpenAi::new(OpenAiConfig {
            style: RequestStyle::JsonSchema,
            ..config(&server)
        })?;
        let completion = client.complete(&request()).await?;
        assert_eq!(completion.text, answer);
        assert_eq!(
            (completion.prompt_tokens, completion.completion_tokens),
            (0, 0)
        );

        let body = server.requests()[0].json();
        assert!(body.get("tools").is_none() && body.get("tool_choice").is_none());
        let format = &body["response_format"];
        assert_eq!(format["type"], "json_schema");
        assert_eq!(format["json_schema"]["strict"], true);
        assert!(format["json_schema"]["name"].is_string());
        let schema = &format["json_schema"]["schema"];
        assert_eq!(schema["type"], "object");
        assert_eq!(schema["required"], json!(["tool", "args", "reason"]));
        assert_eq!(
            schema["properties"]["tool"]["enum"]
                .as_array()
                .map(Vec::len),
            Some(8)
        );
        // Four tools share the empty argument form: 8 tools, 5 distinct forms.
        assert_eq!(
            schema["properties"]["args"]["anyOf"]
                .as_array()
                .map(Vec::len),
            Some(5)
        );
        Ok(())
    })
}

#[test]
fn fenced_json_and_json_despite_tools_are_extracted_prose_goes_on_raw() -> TestResult {
    run(async {
        let answer = r#"{"tool": "broadcast", "args": {"text": "north sector clear"}, "reason": "keep the team informed"}"#;
        let fenced = format!("Here is my call:\n```json\n{answer}\n```\n");
        let prose = "I would scan the area first, then move north.";
        let server = Server::start(vec![
            Answer::ok(content_completion(&fenced)),
            Answer::ok(content_completion(answer)),
            Answer::ok(content_completion(prose)),
        ])
        .await?;
        let json_style = OpenAi::new(OpenAiConfig {
            style: RequestStyle::JsonSchema,
            ..config(&server)
        })?;
        assert_eq!(json_style.complete(&request()).await?.text, answer);
        // A server that ignores the tools and answers JSON in the content.
        let tool_style = OpenAi::new(config(&server))?;
        assert_eq!(tool_style.complete(&request()).await?.text, answer);
        // Neither: the raw text, for the agent's parser to reject.
        assert_eq!(tool_style.complete(&request()).await?.text, prose);
        Ok(())
    })
}

#[test]
fn a_chunked_answer_is_read() -> TestResult {
    run(async {
        let server = Server::start(vec![Answer::Chunked {
            body: tool_call_completion("direct_move", r#"{"x": 1, "y": 2}"#, None),
            chunk_bytes: 7,
        }])
        .await?;
        let completion = OpenAi::new(config(&server))?.complete(&request()).await?;
        assert_eq!(
            completion.text,
            r#"{"tool":"direct_move","args":{"x":1,"y":2},"reason":""}"#
        );
        Ok(())
    })
}

#[test]
fn garbage_answers_are_protocol_errors_and_not_retried() -> TestResult {
    run(async {
        let html = Answer::Body {
            status: 200,
            content_type: "text/html",
            body: "<html><body>Welcome to nginx!</body></html>".into(),
        };
        for (answer, what) in [
            (html, "HTML"),
            (Answer::ok("this is not JSON"), "not JSON"),
            (Answer::ok(r#"{"id": "x", "choices": []}"#), "no choices"),
            (
                Answer::ok(r#"{"object": "list", "data": []}"#),
                "another endpoint's answer",
            ),
        ] {
            let server = Server::start(vec![answer]).await?;
            let result = OpenAi::new(config(&server))?.complete(&request()).await;
            assert!(
                matches!(result, Err(LlmError::Protocol(_))),
                "{what}: {result:?}"
            );
            assert_eq!(server.count(), 1, "{what}");
        }
        Ok(())
    })
}

#[test]
fn a_slow_server_times_out_after_the_retries_within_bounded_time() -> TestResult {
    run(async {
        let server = Server::start(vec![Answer::Slow(
            Duration::from_secs(30),
            Box::new(Answer::ok(content_completion("{}"))),
        )])
        .await?;
        let timeout_s = 0.3;
        let client = OpenAi::new(OpenAiConfig {
            timeout_s,
            retries: 1,
            ..config(&server)
        })?;
        let started = Instant::now();
        let result = client.complete(&request()).await;
        let elapsed_s = started.elapsed().as_secs_f64();
        match result {
            Err(LlmError::Timeout { seconds }) => {
                assert!((f64::from(seconds) - timeout_s).abs() < 1e-6)
            }
            other => return Err(format!("expected a time-out, got {other:?}").into()),
        }
        assert_eq!(server.count(), 2, "one attempt and one retry");
        // Two full time-outs at least; far less than the server's 30 s pause at most (a
        // generous bound: 2 × 0.3 s of attempts and a 0.25 s pause in fact).
        assert!(elapsed_s >= 2.0 * timeout_s, "{elapsed_s} s");
        assert!(elapsed_s < 15.0, "{elapsed_s} s");
        Ok(())
    })
}

#[test]
fn a_refused_connection_is_a_connect_error() -> TestResult {
    run(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
        let port = listener.local_addr()?.port();
        drop(listener);
        let client = OpenAi::new(OpenAiConfig {
            api_key_env: None,
            retries: 1,
            ..OpenAiConfig::new(format!("http://127.0.0.1:{port}/v1"), "m")
        })?;
        match client.complete(&request()).await {
            Err(LlmError::Connect { url, .. }) => {
                assert_eq!(url, format!("http://127.0.0.1:{port}/v1/chat/completions"));
            }
            other => return Err(format!("expected a connect error, got {other:?}").into()),
        }
        assert!(matches!(
            client.list_models().await,
            Err(LlmError::Connect { .. })
        ));
        Ok(())
    })
}

#[test]
fn a_server_that_hangs_up_is_a_connect_error_after_the_retries() -> TestResult {
    run(async {
        let server = Server::start(vec![Answer::Hangup]).await?;
        let client = OpenAi::new(OpenAiConfig {
            retries: 2,
            ..config(&server)
        })?;
        let result = client.complete(&request()).await;
        assert!(
            matches!(result, Err(LlmError::Connect { .. })),
            "{result:?}"
        );
        assert_eq!(server.count(), 3);
        Ok(())
    })
}

#[test]
fn a_500_then_a_good_answer_succeeds_on_the_retry() -> TestResult {
    run(async {
        let server = Server::start(vec![
            Answer::status(500, r#"{"error": {"message": "engine warming up"}}"#),
            Answer::status(429, r#"{"error": {"message": "slow down"}}"#),
            Answer::ok(tool_call_completion("next_frontier", "{}", Some("explore"))),
        ])
        .await?;
        let completion = OpenAi::new(config(&server))?.complete(&request()).await?;
        assert_eq!(
            completion.text,
            r#"{"tool":"next_frontier","args":{},"reason":"explore"}"#
        );
        assert_eq!(server.count(), 3);
        Ok(())
    })
}

#[test]
fn a_400_is_a_status_error_without_retry() -> TestResult {
    run(async {
        let long_message = "x".repeat(1000);
        let server = Server::start(vec![
            Answer::status(
                400,
                format!(r#"{{"error": {{"message": "bad schema {long_message}"}}}}"#),
            ),
            Answer::ok(tool_call_completion("scan_area", "{}", None)),
        ])
        .await?;
        let result = OpenAi::new(config(&server))?.complete(&request()).await;
        match result {
            Err(LlmError::Status { status, body }) => {
                assert_eq!(status, 400);
                assert!(
                    body.starts_with(r#"{"error": {"message": "bad schema"#),
                    "{body}"
                );
                assert!(
                    body.chars().count() <= 201,
                    "{} characters",
                    body.chars().count()
                );
            }
            other => return Err(format!("expected HTTP 400, got {other:?}").into()),
        }
        assert_eq!(server.count(), 1);
        Ok(())
    })
}

#[test]
fn persistent_5xx_gives_up_after_the_retries() -> TestResult {
    run(async {
        let server = Server::start(vec![Answer::status(503, "overloaded")]).await?;
        let result = OpenAi::new(OpenAiConfig {
            retries: 2,
            ..config(&server)
        })?
        .complete(&request())
        .await;
        assert!(
            matches!(&result, Err(LlmError::Status { status: 503, body }) if body == "overloaded"),
            "{result:?}"
        );
        assert_eq!(server.count(), 3);
        Ok(())
    })
}

#[test]
fn an_image_goes_as_a_data_url_part() -> TestResult {
    run(async {
        let server = Server::start(vec![Answer::ok(tool_call_completion(
            "gimbal_sweep",
            "{}",
            None,
        ))])
        .await?;
        let png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR-not-a-real-image".to_vec();
        let jpeg = vec![0xFF, 0xD8, 0xFF, 0xDB, 0, 0x43];
        let mut request = request();
        request.messages[1].images = vec![png.clone(), jpeg.clone()];
        OpenAi::new(config(&server))?.complete(&request).await?;

        let body = server.requests()[0].json();
        assert_eq!(
            body["messages"][0]["content"],
            "You command a search drone. Call one tool."
        );
        let parts = body["messages"][1]["content"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        assert_eq!(parts.len(), 3);
        assert_eq!(
            parts[0],
            json!({"type": "text", "text": "A person was seen at (12.5, -30)."})
        );
        let base64 = base64::engine::general_purpose::STANDARD;
        for (part, mime, bytes) in [
            (&parts[1], "image/png", &png),
            (&parts[2], "image/jpeg", &jpeg),
        ] {
            assert_eq!(part["type"], "image_url");
            let url = part["image_url"]["url"].as_str().unwrap_or_default();
            let prefix = format!("data:{mime};base64,");
            let encoded = url
                .strip_prefix(&prefix)
                .ok_or(format!("{url} lacks {prefix}"))?;
            assert_eq!(&base64.decode(encoded).map_err(|e| e.to_string())?, bytes);
        }
        Ok(())
    })
}

#[test]
fn list_models_reads_the_ids() -> TestResult {
    run(async {
        let server = Server::start(vec![Answer::ok(
            r#"{"object": "list", "data": [{"id": "qwen2.5:7b", "object": "model"}, {"id": "llava"}]}"#,
        )])
        .await?;
        let models = OpenAi::new(config(&server))?.list_models().await?;
        assert_eq!(models, ["qwen2.5:7b", "llava"]);
        let requests = server.requests();
        assert_eq!(
            (requests[0].method.as_str(), requests[0].path.as_str()),
            ("GET", "/v1/models")
        );
        Ok(())
    })
}

#[test]
fn the_client_is_a_shareable_language_model() -> TestResult {
    fn assert_shareable<T: Send + Sync + 'static>(_: &T) {}
    let client = OpenAi::new(OpenAiConfig::new("http://127.0.0.1:9/v1", "m"))?;
    assert_shareable(&client);
    let boxed: Box<dyn LanguageModel> = Box::new(client);
    assert_eq!(boxed.info().backend, "openai");
    Ok(())
}
