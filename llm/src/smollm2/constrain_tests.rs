//! Tests of the answer's grammar: examples, and properties over random walks.

#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use serde::de::{Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

use super::*;
use crate::smollm2::fixtures::heroic_tools;

/// JSON that keeps its objects' key order (serde_json's map sorts them).
#[derive(Debug, PartialEq)]
enum Json {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Json>),
    Object(Vec<(String, Json)>),
}

impl<'de> Deserialize<'de> for Json {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Json;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("JSON")
            }
            fn visit_unit<E>(self) -> Result<Json, E> {
                Ok(Json::Null)
            }
            fn visit_bool<E>(self, v: bool) -> Result<Json, E> {
                Ok(Json::Bool(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Json, E> {
                Ok(Json::Number(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Json, E> {
                Ok(Json::Number(v as f64))
            }
            fn visit_f64<E>(self, v: f64) -> Result<Json, E> {
                Ok(Json::Number(v))
            }
            fn visit_str<E>(self, v: &str) -> Result<Json, E> {
                Ok(Json::String(v.to_owned()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Json, A::Error> {
                let mut items = Vec::new();
                while let Some(item) = a.next_element()? {
                    items.push(item);
                }
                Ok(Json::Array(items))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<Json, A::Error> {
                let mut members = Vec::new();
                while let Some(member) = a.next_entry()? {
                    members.push(member);
                }
                Ok(Json::Object(members))
            }
        }
        d.deserialize_any(V)
    }
}

/// Checks that `text` is the normalised tool call of one of `tools`.
pub(crate) fn check_shape(text: &str, tools: &[ToolSpec]) -> Result<(), String> {
    let json: Json = serde_json::from_str(text).map_err(|e| format!("{e}: {text}"))?;
    let Json::Object(members) = json else {
        return Err(format!("not an object: {text}"));
    };
    let keys: Vec<&str> = members.iter().map(|(k, _)| k.as_str()).collect();
    if keys != ["tool", "args", "reason"] {
        return Err(format!("keys {keys:?}: {text}"));
    }
    let (Some((_, Json::String(name))), Some((_, Json::Object(args))), Some((_, reason))) =
        (members.first(), members.get(1), members.get(2))
    else {
        return Err(format!("member types: {text}"));
    };
    let tool = tools
        .iter()
        .find(|t| &t.name == name)
        .ok_or_else(|| format!("unknown tool {name}"))?;
    let arg_keys: Vec<&str> = args.iter().map(|(k, _)| k.as_str()).collect();
    let want: Vec<&str> = tool.args.iter().map(|a| a.name.as_str()).collect();
    if arg_keys != want {
        return Err(format!("args {arg_keys:?}, want {want:?}: {text}"));
    }
    for ((_, value), spec) in args.iter().zip(&tool.args) {
        match (spec.kind, value) {
            (ArgKind::Number, Json::Number(v)) if v.abs() < 10_000.0 => {}
            (ArgKind::Text { max_chars }, Json::String(s)) if s.chars().count() <= max_chars => {}
            _ => return Err(format!("arg {} is {value:?}: {text}", spec.name)),
        }
    }
    match reason {
        Json::String(s) if s.chars().count() <= REASON_MAX_CHARS => Ok(()),
        _ => Err(format!("reason {reason:?}: {text}")),
    }
}

fn grammar() -> ToolGrammar {
    ToolGrammar::new(&heroic_tools()).unwrap()
}

/// The bytes a matcher accepts next.
fn accepted(m: &Matcher) -> Vec<u8> {
    (0..=255u8).filter(|&b| m.clone().push(b)).collect()
}

/// A walk through the grammar: each choice picks among the accepted bytes, or (one in
/// `bias`) takes the shortest completion's next byte.
fn walk<'g>(g: &'g ToolGrammar, choices: &[u16], bias: u16) -> (Matcher<'g>, Vec<u8>) {
    let mut m = g.matcher();
    let mut bytes = Vec::new();
    for &c in choices {
        if m.is_complete() {
            break;
        }
        let next = if bias > 0 && c % bias == 0 {
            m.shortest_completion().first().copied()
        } else {
            let ok = accepted(&m);
            ok.get(usize::from(c) % ok.len().max(1)).copied()
        };
        let Some(b) = next else {
            break;
        };
        assert!(m.push(b));
        bytes.push(b);
    }
    (m, bytes)
}

#[test]
fn accepts_the_documented_examples() {
    let g = grammar();
    for text in [
        r#"{"tool": "direct_move", "args": {"x": 12.0, "y": -30.0}, "reason": "the operator asked"}"#,
        r#"{"tool": "next_frontier", "args": {}, "reason": ""}"#,
        r#"{"tool": "report_finding", "args": {"x": 0, "y": -9999.99, "label": "person \"A\" \\ é"}, "reason": "seen"}"#,
        r#"{"tool": "broadcast", "args": {"text": "north is clear ✓"}, "reason": "tell"}"#,
    ] {
        assert!(g.is_complete(text), "{text}");
        check_shape(text, &heroic_tools()).unwrap();
    }
}

#[test]
fn refuses_what_the_spec_does_not_allow() {
    let g = grammar();
    for text in [
        r#"{"tool": "fly""#,                                     // unknown tool
        r#"{"tool":"direct_move""#,                              // spacing
        r#"{ "tool""#,                                           // spacing
        r#"{"tool": "direct_move", "args": {"y""#,               // order
        r#"{"tool": "direct_move", "args": {"x": 12345"#,        // 5 integer digits
        r#"{"tool": "direct_move", "args": {"x": 1.234"#,        // 3 decimals
        r#"{"tool": "direct_move", "args": {"x": 01"#,           // leading zero
        r#"{"tool": "direct_move", "args": {"x": +1"#,           // plus sign
        r#"{"tool": "direct_move", "args": {"x": 1e3"#,          // exponent
        r#"{"tool": "direct_move", "args": {"x": 1., "#,         // no decimals
        r#"{"tool": "direct_move", "args": {"x": "1""#,          // string for number
        r#"{"tool": "scan_area", "args": {"x""#,                 // args it lacks
        r#"{"tool": "broadcast", "args": {"text": "a\nb"#,       // escape not allowed
        "{\"tool\": \"broadcast\", \"args\": {\"text\": \"a\tb", // control char
        r#"{"tool": "scan_area", "args": {}, "reason": "x"} "#,  // trailing bytes
    ] {
        assert!(!g.accepts_prefix(text), "{text}");
    }
    let long = format!(
        r#"{{"tool": "report_finding", "args": {{"x": 1, "y": 2, "label": "{}"#,
        "a".repeat(41)
    );
    assert!(!g.accepts_prefix(&long));
    assert!(g.accepts_prefix(&long[..long.len() - 1]));
    assert!(!g.is_complete(r#"{"tool": "scan_area", "args": {}, "reason": "x""#));
    assert!(ToolGrammar::new(&[]).is_err());
}

#[test]
fn forces_the_fixed_bytes_and_unique_names() {
    let g = grammar();
    let m = g.matcher();
    assert_eq!(m.forced(), b"{\"tool\": \"");
    let mut m = g.matcher();
    assert!(m.push_bytes(b"{\"tool\": \"g"));
    assert_eq!(m.forced(), b"imbal_sweep\", \"args\": {}, \"reason\": \"");
    let mut m = g.matcher();
    assert!(m.push_bytes(b"{\"tool\": \"s"));
    assert!(m.forced().is_empty()); // scan_area or strategize
    let mut m = g.matcher();
    assert!(m.push_bytes(b"{\"tool\": \"direct_move\", \"args\": {\"x\": 1"));
    assert!(m.forced().is_empty());
    assert_eq!(
        String::from_utf8(m.shortest_completion()).unwrap(),
        ", \"y\": 0}, \"reason\": \"\"}"
    );
}

#[test]
fn names_that_prefix_others_work() {
    let tools = vec![
        ToolSpec {
            name: "scan".into(),
            description: String::new(),
            args: vec![],
        },
        ToolSpec {
            name: "scan_area".into(),
            description: String::new(),
            args: vec![],
        },
    ];
    let g = ToolGrammar::new(&tools).unwrap();
    assert!(g.is_complete(r#"{"tool": "scan", "args": {}, "reason": ""}"#));
    assert!(g.is_complete(r#"{"tool": "scan_area", "args": {}, "reason": ""}"#));
    let mut m = g.matcher();
    assert!(m.push_bytes(b"{\"tool\": \"scan"));
    assert_eq!(m.only_next(), None);
    assert_eq!(
        m.shortest_completion(),
        b"\", \"args\": {}, \"reason\": \"\"}"
    );
}

#[test]
fn completes_a_cut_multibyte_character_and_escape() {
    let g = grammar();
    let mut m = g.matcher();
    assert!(m.push_bytes(b"{\"tool\": \"broadcast\", \"args\": {\"text\": \"\xe2"));
    let mut text = b"{\"tool\": \"broadcast\", \"args\": {\"text\": \"\xe2".to_vec();
    text.extend(m.shortest_completion());
    let text = String::from_utf8(text).unwrap();
    assert!(g.is_complete(&text));
    check_shape(&text, &heroic_tools()).unwrap();

    let mut m = g.matcher();
    assert!(m.push_bytes(b"{\"tool\": \"broadcast\", \"args\": {\"text\": \"\\"));
    let mut text = b"{\"tool\": \"broadcast\", \"args\": {\"text\": \"\\".to_vec();
    text.extend(m.shortest_completion());
    check_shape(&String::from_utf8(text).unwrap(), &heroic_tools()).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A walk of accepted bytes is a valid prefix: it never gets stuck before the end,
    /// and its shortest completion is a complete answer of the spec's shape.
    #[test]
    fn random_walks_stay_valid_prefixes(choices in prop::collection::vec(any::<u16>(), 0..300)) {
        let g = grammar();
        let (m, mut bytes) = walk(&g, &choices, 0);
        prop_assert!(m.is_complete() || !accepted(&m).is_empty());
        bytes.extend(m.shortest_completion());
        let text = String::from_utf8(bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(g.is_complete(&text), "{}", text);
        prop_assert_eq!(check_shape(&text, &heroic_tools()), Ok(()));
    }

    /// Every string the automaton calls complete parses and has the spec's shape.
    #[test]
    fn complete_answers_parse(choices in prop::collection::vec(any::<u16>(), 0..600)) {
        let g = grammar();
        let (m, bytes) = walk(&g, &choices, 5);
        if m.is_complete() {
            let text = String::from_utf8(bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert_eq!(check_shape(&text, &heroic_tools()), Ok(()));
        }
    }

    /// Random text is refused unless it is a prefix of the fixed start (or goes on past it
    /// validly, when its completion is an answer).
    #[test]
    fn garbage_is_refused(text in any::<String>()) {
        let g = grammar();
        let head = "{\"tool\": \"";
        if g.accepts_prefix(&text) {
            prop_assert!(head.starts_with(text.as_str()) || text.starts_with(head));
        }
        if !head.starts_with(text.as_str()) && !text.starts_with(head) {
            prop_assert!(!g.accepts_prefix(&text));
        }
    }

    /// A complete answer with one byte changed is refused, or is still an answer.
    #[test]
    fn mutated_answers_are_refused_or_still_valid(
        choices in prop::collection::vec(any::<u16>(), 0..600),
        at in any::<usize>(),
        byte in any::<u8>(),
    ) {
        let g = grammar();
        let (m, mut bytes) = walk(&g, &choices, 3);
        bytes.extend(m.shortest_completion());
        let len = bytes.len();
        if let Some(slot) = bytes.get_mut(at % len) {
            *slot = byte;
        }
        if let Ok(text) = String::from_utf8(bytes) {
            if g.is_complete(&text) {
                prop_assert_eq!(check_shape(&text, &heroic_tools()), Ok(()));
            }
        }
    }
}
