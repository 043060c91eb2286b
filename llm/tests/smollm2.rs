//! The embedded backend on the real model file: skipped (passing) without it; run
//! `scripts/fetch-model` first. With `--release --nocapture` it prints load time, prompt
//! and answer speed, and one turn's latency.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Instant;

use heroic_llm::smollm2::{self, tokenizer::Tokenizer, SmolLm2};
use heroic_llm::{
    ArgKind, ArgSpec, ChatMessage, ChatRequest, LanguageModel, LlmError, Role, ToolSpec,
};

fn arg(name: &str, kind: ArgKind, description: &str) -> ArgSpec {
    ArgSpec {
        name: name.into(),
        kind,
        description: description.into(),
    }
}

fn tool(name: &str, description: &str, args: Vec<ArgSpec>) -> ToolSpec {
    ToolSpec {
        name: name.into(),
        description: description.into(),
        args,
    }
}

/// The agents' eight tools.
fn tools() -> Vec<ToolSpec> {
    let x = || arg("x", ArgKind::Number, "east of the base, metres");
    let y = || arg("y", ArgKind::Number, "north of the base, metres");
    let text = |n| arg("text", ArgKind::Text { max_chars: n }, "the message");
    vec![
        tool("direct_move", "Fly straight to a point", vec![x(), y()]),
        tool(
            "next_frontier",
            "Go to the nearest unexplored frontier",
            vec![],
        ),
        tool(
            "coverage_waypoint",
            "Go to the next waypoint of the lawnmower sweep",
            vec![],
        ),
        tool(
            "gimbal_sweep",
            "Sweep the camera around to look for people",
            vec![],
        ),
        tool(
            "scan_area",
            "Scan the area below with the downward camera",
            vec![],
        ),
        tool(
            "report_finding",
            "Report a person found, at a position",
            vec![
                x(),
                y(),
                arg("label", ArgKind::Text { max_chars: 40 }, "what was seen"),
            ],
        ),
        tool(
            "broadcast",
            "Send a message to the other robots",
            vec![text(160)],
        ),
        tool("strategize", "Write down the team's plan", vec![text(200)]),
    ]
}

/// A planner's turn of about 400 prompt tokens.
fn request() -> ChatRequest {
    let system = "You are the planner of an aerial search robot (a UAV) in a team with a \
        ground robot (a UGV). The mission: find the missing people in a disk of 120 m radius \
        around the base, as fast as possible, and report each one with its position. Each \
        turn you choose one tool call. Prefer exploring unknown ground; report a person as \
        soon as the detector is confident; tell the team what you found.";
    let user = "Time 84 s. Position (12.0, -30.0), altitude 25 m, battery 81 %. Explored \
        34 % of the disk. The nearest frontier is 22 m to the north-east. The detector saw \
        a person-like shape at (18.5, -41.0) with confidence 0.91, near a red car. The UGV \
        is at (-5.0, 10.0) and is searching the buildings to the west. No person has been \
        reported yet. The operator said: report what you see, then keep exploring.";
    ChatRequest {
        messages: vec![
            ChatMessage::text(Role::System, system),
            ChatMessage::text(Role::User, user),
        ],
        tools: tools(),
        max_tokens: 96,
    }
}

/// Ids from Hugging Face's `tokenizers` (BPE from the same vocabulary and merges, the
/// pre-tokenizer SmolLM2 ships: `Digits(individual_digits)`, then `ByteLevel`).
const REFERENCE: &[(&str, &[u32])] = &[
    (
        "The UAV flies to (12.5, -30) and reports: person found near the red car!",
        &[504, 37617, 14000, 288, 365, 33, 34, 30, 37, 28, 731, 35, 32, 25, 284, 4631, 42, 1055, 983, 2141, 260, 2382, 1076, 17],
    ),
    (
        "  indented\n\ttabs, unicode: café, 温度, 🚁 and 2024-06-01",
        &[216, 641, 6574, 198, 197, 100, 7366, 28, 29661, 42, 37366, 28, 17097, 133, 119, 43488, 28, 15107, 244, 219, 284, 216, 34, 32, 34, 36, 29, 32, 38, 29, 32, 33],
    ),
    (
        "{\"tool\": \"direct_move\", \"args\": {\"x\": 12.0, \"y\": -30.0}, \"reason\": \"the operator asked\"}",
        &[39428, 19324, 1799, 476, 9306, 79, 15467, 1002, 476, 2661, 1799, 9583, 104, 1799, 216, 33, 34, 30, 32, 28, 476, 105, 1799, 731, 35, 32, 30, 32, 6663, 476, 23759, 1799, 476, 1195, 12012, 3413, 23597],
    ),
    (
        "<|im_start|>system\nYou are a planner.<|im_end|>\n<|im_start|>assistant\n",
        &[1, 9690, 198, 2683, 359, 253, 34830, 30, 2, 198, 1, 520, 9531, 198],
    ),
    (
        "we'll they're I'M don't  x\n\n\n  y   ",
        &[677, 3060, 502, 2316, 339, 23, 61, 1326, 982, 216, 1792, 1116, 3805, 329, 333],
    ),
    (
        " the 2024",
        &[260, 216, 34, 32, 34, 36],
    ),
    (
        "Time 84 s. Position (12.0, -30.0), altitude 25 m, battery 81 %.\r\n nbsp ¹²³ ½ Ⅻ",
        &[7487, 216, 40, 36, 262, 30, 19905, 365, 33, 34, 30, 32, 28, 731, 35, 32, 30, 32, 643, 14676, 216, 34, 37, 283, 28, 6979, 216, 40, 33, 29139, 2738, 15442, 94, 32093, 216, 43183, 19133, 39050, 216, 16738, 216, 173, 223, 121],
    ),
];

/// The model, or `None` (with the skip line printed) without its file.
fn model() -> Option<(SmolLm2, f64)> {
    let path = smollm2::model_path();
    if !path.is_file() {
        println!(
            "skipped: SmolLM2 model file not found at {}; run scripts/fetch-model",
            path.display()
        );
        return None;
    }
    let started = Instant::now();
    let model = SmolLm2::load(&path).unwrap();
    Some((model, started.elapsed().as_secs_f64()))
}

fn check_answer(text: &str, tools: &[ToolSpec]) {
    let value: serde_json::Value = serde_json::from_str(text).unwrap();
    let name = value["tool"].as_str().unwrap();
    let tool = tools.iter().find(|t| t.name == name).unwrap();
    let args = value["args"].as_object().unwrap();
    assert_eq!(args.len(), tool.args.len(), "{text}");
    for spec in &tool.args {
        match spec.kind {
            ArgKind::Number => assert!(args[&spec.name].is_number(), "{text}"),
            ArgKind::Text { max_chars } => {
                let s = args[&spec.name].as_str().unwrap();
                assert!(s.chars().count() <= max_chars, "{text}");
            }
        }
    }
    assert!(value["reason"].is_string(), "{text}");
}

#[test]
fn answers_a_planner_turn_with_a_valid_tool_call() {
    let Some((model, load_secs)) = model() else {
        return;
    };
    let request = request();
    let runtime = tokio::runtime::Builder::new_current_thread()
        .build()
        .unwrap();
    let started = Instant::now();
    let completion = runtime.block_on(model.complete(&request)).unwrap();
    let turn_secs = started.elapsed().as_secs_f64();
    println!("answer: {}", completion.text);
    check_answer(&completion.text, &request.tools);
    assert!(completion.prompt_tokens > 200);
    assert!(completion.completion_tokens > 0);
    assert!(completion.completion_tokens <= request.max_tokens);
    assert_eq!(model.info().backend, "smollm2");
    assert_eq!(model.info().model, "SmolLM2-135M-Instruct-Q4_1");

    // Same request, same answer (a fresh KV cache each time); and the numbers.
    let (again, stats) = model.complete_with_stats(&request).unwrap();
    assert_eq!(again.text, completion.text);
    let sampled = stats.sampled_tokens.max(1) as f64;
    println!(
        "load {load_secs:.2} s; prompt {} tokens in {:.2} s ({:.0} tokens/s); answer {} tokens \
         ({} chosen, {} forced) in {:.2} s ({:.1} chosen tokens/s, {} forward passes); \
         turn {turn_secs:.2} s",
        stats.prompt_tokens,
        stats.prompt_secs,
        stats.prompt_tokens as f64 / stats.prompt_secs,
        stats.answer_tokens(),
        stats.sampled_tokens,
        stats.forced_tokens,
        stats.answer_secs,
        sampled / stats.answer_secs.max(1e-9),
        stats.forward_calls,
    );
}

#[test]
fn a_short_budget_still_gives_a_complete_answer() {
    let Some((model, _)) = model() else {
        return;
    };
    let mut request = request();
    request.max_tokens = 12;
    let completion = model.complete_blocking(&request).unwrap();
    println!("answer in 12 tokens: {}", completion.text);
    check_answer(&completion.text, &request.tools);
}

#[test]
fn images_are_unsupported() {
    let Some((model, _)) = model() else {
        return;
    };
    let mut request = request();
    request.messages[1].images.push(vec![0xff, 0xd8, 0xff]);
    let err = model.complete_blocking(&request).unwrap_err();
    assert!(matches!(err, LlmError::Unsupported(_)), "{err}");
}

#[test]
fn the_real_tokenizer_round_trips_and_knows_chatml() {
    let Some((model, _)) = model() else {
        return;
    };
    let tok: &Tokenizer = model.tokenizer();
    assert_eq!(tok.vocab_size(), 49152);
    let im_start = tok.encode("<|im_start|>");
    assert_eq!(im_start, vec![1]);
    assert_eq!(tok.special_id("<|im_end|>"), Some(2));
    for text in [
        "The UAV flies to (12.5, -30) and reports: person found near the red car!",
        "  indented\n\ttabs, unicode: café, 温度, 🚁 and 2024-06-01",
        "{\"tool\": \"direct_move\", \"args\": {\"x\": 12.0, \"y\": -30.0}}",
    ] {
        let ids = tok.encode(text);
        assert_eq!(tok.decode(&ids), text);
        assert!(ids.len() < text.len(), "{text}: {} tokens", ids.len());
    }
    for (text, ids) in REFERENCE {
        assert_eq!(tok.encode(text), *ids, "{text}");
        assert_eq!(tok.decode(ids), *text);
    }
}
