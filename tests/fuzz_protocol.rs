//! Fuzzing the language protocol: [`protocol::parse`] over arbitrary text and over
//! structure-aware `[TAG] (x, y) body` forms (every tag, spelled oddly; odd, huge and
//! non-finite numbers; many coordinates; waypoint lists; nested and unclosed brackets;
//! unicode bodies), the [GRAPH] body reader [`protocol::graph_nodes`] and SemGraph's ranking
//! over what it reads, and [`Inbox::accept`] over correctly signed envelopes of such text
//! (so that parsing is reached) and tampered ones. Nothing panics; a refusal says why; what
//! is accepted keeps the protocol's promises (a tag on robot text, a point where the tag
//! needs one, finite coordinates inside the disk).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::Vec2;
use heroic_engine::agent::planner::rank_by_word_overlap;
use heroic_engine::protocol::{
    self, format, graph_nodes, Envelope, Inbox, KeyMaker, Message, Rejection, Sender, Tag,
    MAX_BODY_BYTES,
};
use heroic_tests::fuzz_support::{config, tally};
use proptest::prelude::*;

// The envelope side goes through the public signing API only (kept to these two
// functions, so a change of signature scheme touches only them).

/// `text` signed by `sender`'s signer of a mission's keys, sent at `t_s`.
fn sealed(sender: Sender, text: String, t_s: f32) -> Envelope {
    KeyMaker::from_seed(7, "fuzz/7")
        .signer(sender)
        .seal(text, t_s)
}

/// The inbox of `owner` on that mission, for a disk of `radius_m` about `centre_m`.
fn inbox(owner: Sender, centre_m: Vec2, radius_m: f32) -> Inbox {
    Inbox::new(
        owner,
        KeyMaker::from_seed(7, "fuzz/7").roster().clone(),
        centre_m,
        radius_m,
    )
}

fn sender() -> impl Strategy<Value = Sender> {
    proptest::sample::select(vec![Sender::Uav, Sender::Ugv, Sender::Operator])
}

/// How a tag is written: its text in any case, spaces and underscores added or dropped,
/// or something near a tag.
fn tag_text() -> impl Strategy<Value = String> {
    let spelled = (
        proptest::sample::select(Tag::ALL.to_vec()),
        any::<bool>(),
        proptest::sample::select(vec!["", " ", "_", "  ", "\t", "\u{a0}"]),
    )
        .prop_map(|(tag, lower, space)| {
            let t = tag.text().replace(' ', space);
            let t = if lower { t.to_lowercase() } else { t };
            format!("[{t}]")
        });
    let odd = proptest::sample::select(vec![
        "[]",
        "[",
        "]",
        "[[LEAD]]",
        "[LEAD",
        "LEAD]",
        "[LEAD]]",
        "[[",
        "[ ]",
        "[LE AD]",
        "[LEADS]",
        "[İ]",
        "[ı]",
        "[ǅ]",
        "[ß]",
        "[MISSION_COMPLETE]",
        "[NOT_FOUND]",
        "[NOTFOUND]",
        "[\u{0}]",
        "[😀]",
        "[GUIDE][GUIDE]",
        "",
    ])
    .prop_map(str::to_string);
    prop_oneof![4 => spelled, 1 => odd, 1 => any::<String>().prop_map(|s| format!("[{s}]"))]
}

/// A number as written: ordinary, odd, huge, non-finite or not quite a number.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => (-500.0f32..500.0).prop_map(|x| format!("{x:.1}")),
        2 => any::<f32>().prop_map(|x| format!("{x}")),
        1 => any::<f64>().prop_map(|x| format!("{x:e}")),
        2 => proptest::sample::select(vec![
            "NaN", "nan", "-NaN", "inf", "-inf", "+inf", "infinity", "Infinity", "INF", "1e39",
            "-1e39", "3.4028236e38", "1e-50", "-0", "+5", ".5", "5.", "0x10", "1_000", "1,5",
            "", " ", "--1", "1e", "e5", "١", "５", "1e308", "99999999999999999999999999999",
        ])
        .prop_map(str::to_string),
    ]
}

/// A coordinate as written, or something bracket-shaped.
fn coordinate_text() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (number_text(), number_text()).prop_map(|(x, y)| format!("({x}, {y})")),
        1 => (number_text(), number_text(), number_text()).prop_map(|(x, y, z)| format!("({x}, {y}, {z})")),
        1 => number_text().prop_map(|x| format!("({x})")),
        1 => (number_text(), number_text()).prop_map(|(x, y)| format!("(({x}, {y}))")),
        1 => (number_text(), number_text()).prop_map(|(x, y)| format!("({x}, {y}")),
        1 => (number_text(), number_text()).prop_map(|(x, y)| format!("{x}, {y})")),
        1 => Just("()".to_string()),
        1 => Just(")(".to_string()),
    ]
}

/// `[TAG] (x, y) -> (x, y) ... body`.
fn message_text() -> impl Strategy<Value = String> {
    (
        tag_text(),
        proptest::collection::vec(coordinate_text(), 0..12),
        proptest::sample::select(vec![" ", " -> ", "->", "; ", "", " at ", ",", "\n"]),
        prop_oneof![3 => any::<String>(), 1 => Just(String::new()), 1 => Just("x".repeat(2100))],
        any::<bool>(),
    )
        .prop_map(|(tag, coords, sep, body, body_first)| {
            let coords = coords.join(sep);
            if body_first {
                format!("{tag} {body} {coords}")
            } else {
                format!("{tag} {coords} {body}")
            }
        })
}

/// Many coordinates: a long [GUIDE].
fn long_guide() -> impl Strategy<Value = String> {
    (
        proptest::collection::vec((-60.0f32..60.0, -60.0f32..60.0), 0..400),
        any::<bool>(),
    )
        .prop_map(|(points, spaced)| {
            let pts: Vec<String> = points
                .iter()
                .map(|(x, y)| format!("({x:.1}, {y:.1})"))
                .collect();
            format!(
                "[GUIDE] {} route",
                pts.join(if spaced { " -> " } else { "->" })
            )
        })
}

/// Parses, and checks what a parse promises.
fn check_parse(sender: Sender, text: &str) -> Result<Option<Message>, TestCaseError> {
    match protocol::parse(sender, text) {
        Ok(m) => {
            tally("parse: message");
            prop_assert!(text.len() <= MAX_BODY_BYTES);
            prop_assert_eq!(m.sender, sender);
            if sender != Sender::Operator {
                prop_assert!(m.tag.is_some(), "robot text without a tag: {:?}", text);
            }
            if let Some(tag) = m.tag {
                prop_assert!(!tag.needs_point() || m.point_m.is_some(), "{:?}", text);
                prop_assert!(tag.keeps_every_point() || m.waypoints_m.is_empty());
            }
            for p in m.point_m.iter().chain(&m.waypoints_m) {
                prop_assert!(p.is_finite(), "{:?} from {:?}", p, text);
            }
            // What parsed formats back to text that parses, with the same tag.
            let again = format(&m);
            if again.len() <= MAX_BODY_BYTES {
                let m2 = protocol::parse(sender, &again);
                prop_assert!(m2.is_ok(), "{:?} -> {:?}: {:?}", text, again, m2);
                prop_assert_eq!(m2.unwrap().tag, m.tag);
            }
            Ok(Some(m))
        }
        Err(e) => {
            tally("parse: refused");
            prop_assert!(!e.to_string().is_empty());
            Ok(None)
        }
    }
}

/// Reads a [GRAPH] body and ranks what it holds against a mission.
fn check_graph(body: &str, mission: &str) -> Result<(), TestCaseError> {
    let nodes = graph_nodes(body);
    for n in &nodes {
        prop_assert!(!n.label.trim().is_empty() && n.position_m.is_finite());
    }
    let ranked = rank_by_word_overlap(mission, "person", &nodes);
    prop_assert!(ranked.iter().all(|&i| i < nodes.len()));
    Ok(())
}

proptest! {
    #![proptest_config(config(1024, 1))]

    /// Arbitrary text from any sender.
    #[test]
    fn arbitrary_text(sender in sender(), text in any::<String>()) {
        check_parse(sender, &text)?;
    }

    /// Structure-aware messages.
    #[test]
    fn tagged_text(sender in sender(), text in message_text()) {
        check_parse(sender, &text)?;
    }

    /// Long waypoint lists.
    #[test]
    fn long_guides(sender in sender(), text in long_guide()) {
        check_parse(sender, &text)?;
    }

    /// [GRAPH] bodies: arbitrary, and `node <label> at (x, y); ...` with odd parts.
    #[test]
    fn graph_bodies(
        raw in any::<String>(),
        parts in proptest::collection::vec((any::<String>(), coordinate_text(), proptest::sample::select(vec!["node", "Node", "", "node node"])), 0..10),
        mission in any::<String>(),
    ) {
        check_graph(&raw, &mission)?;
        let body: Vec<String> = parts.iter().map(|(label, at, node)| format!("{node} {label} at {at}")).collect();
        check_graph(&body.join("; "), &mission)?;
        check_parse(Sender::Uav, &format!("[GRAPH] {}", body.join("; ")))?;
    }

    /// Correctly signed envelopes reach the parser: accepted with the protocol's promises
    /// and inside the disk, or refused with a reason; the same envelope tampered with is
    /// refused as forged.
    #[test]
    fn signed_envelopes(
        from in sender(),
        owner in sender(),
        text in prop_oneof![message_text(), any::<String>(), long_guide()],
        t_s in prop_oneof![0.0f32..1200.0, any::<f32>()],
        centre in (-100.0f32..100.0, -100.0f32..100.0),
        radius_m in 10.0f32..200.0,
        flip in any::<(usize, u8)>(),
    ) {
        let centre_m = Vec2::new(centre.0, centre.1);
        let mut inbox = inbox(owner, centre_m, radius_m);
        let envelope = sealed(from, text.clone(), t_s);
        match inbox.accept(&envelope) {
            Ok(m) => {
                tally("envelope: accepted");
                prop_assert!(from != owner);
                let parsed = check_parse(from, &text)?;
                prop_assert!(parsed.is_some());
                for p in m.point_m.iter().chain(&m.waypoints_m) {
                    prop_assert!(p.distance(centre_m) <= radius_m + 10.0);
                }
                prop_assert_eq!(m.seq, envelope.seq);
                prop_assert_eq!(
                    inbox.accept(&envelope),
                    Err(Rejection::Duplicate(from, envelope.seq))
                );
            }
            Err(e) => {
                tally("envelope: rejected");
                prop_assert!(!e.to_string().is_empty());
            }
        }
        // Tampered: one byte of the text changed (the text stays UTF-8), or of the signature.
        let mut forged = envelope.clone();
        if forged.text.is_empty() || flip.0 % 2 == 0 {
            let k = flip.0 % forged.signature.0.len();
            forged.signature.0[k] ^= flip.1.max(1);
        } else {
            let mut chars: Vec<char> = forged.text.chars().collect();
            let k = flip.0 % chars.len();
            chars[k] = if chars[k] == 'a' { 'b' } else { 'a' };
            forged.text = chars.into_iter().collect();
        }
        prop_assert_eq!(inbox.accept(&forged), Err(Rejection::Forged(from)));
    }
}
