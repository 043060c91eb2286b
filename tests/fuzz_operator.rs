//! Fuzzing operator text (the console's message box, `heroic run --say T:TEXT`):
//! [`Mission::send_operator`] with arbitrary and structure-aware text on lite missions
//! that go on stepping, and the planner's reading of it ([`redirect_target`]). Nothing
//! panics; the warnings are the designed ones: an empty message is not sent, one over 500
//! characters is cut, one that opens like a robot tag is sent as plain operator text.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::{Arc, Mutex, OnceLock};

use glam::Vec2;
use heroic_engine::agent::planner::redirect_target;
use heroic_engine::belief::ContextObject;
use heroic_engine::mission::{Event, Mission, MissionConfig, Mode, Site};
use heroic_engine::scene::{Scene, Tier};
use heroic_tests::fuzz_support::{config, tally};
use proptest::prelude::*;

/// The standard tier's scene 0, built once.
fn site() -> Arc<Site> {
    static S: OnceLock<Arc<Site>> = OnceLock::new();
    S.get_or_init(|| Site::new(Scene::generate(Tier::Standard, 0).unwrap()).unwrap())
        .clone()
}

fn lite_mission() -> Mission {
    Mission::on_site(site(), MissionConfig::default(), Mode::Lite, None).unwrap()
}

/// Operator text: arbitrary, or built from what the planner and the inbox read.
fn operator_text() -> impl Strategy<Value = String> {
    let piece = prop_oneof![
        proptest::sample::select(vec![
            "search the barn first",
            "go to",
            "north-east",
            "the south west corner",
            "barn",
            "[LEAD]",
            "[MISSION COMPLETE]",
            "[",
            "[[",
            "]",
            "(",
            ")",
            "(12, -30)",
            "(NaN, 1)",
            "(inf, -inf)",
            "(1e39, 0)",
            "12, -30",
            "-",
            ".",
            "--5",
            "1e-45",
            "\u{0}",
            "\n",
            "\r",
            "\u{1b}[31m",
            "\u{7f}",
            "\u{85}",
            "\u{200b}",
            "\u{feff}",
            "  ",
            "é",
            "😀",
            "operator says:",
        ])
        .prop_map(str::to_string),
        any::<String>(),
        any::<f32>().prop_map(|x| x.to_string()),
        (1usize..700, any::<char>()).prop_map(|(n, c)| c.to_string().repeat(n)),
    ];
    prop_oneof![
        2 => any::<String>(),
        3 => proptest::collection::vec(piece, 0..6).prop_map(|p| p.join(" ")),
    ]
}

/// Sends `text` and checks the events it logged against the design.
fn send_and_check(
    mission: &mut Mission,
    text: &str,
    events: &mut Vec<Event>,
) -> Result<(), TestCaseError> {
    let before = events.len();
    mission.send_operator(text, events);
    let new = &events[before..];
    let warnings: Vec<&str> = new
        .iter()
        .filter_map(|e| match e {
            Event::OperatorWarning { warning, .. } => Some(warning.as_str()),
            _ => None,
        })
        .collect();
    let sent: Vec<&str> = new
        .iter()
        .filter_map(|e| match e {
            Event::Message { text, .. } => Some(text.as_str()),
            _ => None,
        })
        .collect();
    let clean: String = text.trim().chars().filter(|c| !c.is_control()).collect();
    for w in &warnings {
        tally(if w.contains("empty") {
            "warning: empty"
        } else if w.contains("cut") {
            "warning: cut"
        } else {
            "warning: tag"
        });
    }
    if clean.is_empty() {
        prop_assert_eq!(warnings, vec!["empty operator message not sent"]);
        prop_assert!(sent.is_empty());
        return Ok(());
    }
    prop_assert_eq!(sent.len(), 1, "{:?}", new);
    let out = sent[0];
    prop_assert!(!out.chars().any(char::is_control), "{:?}", out);
    let cut = warnings.iter().any(|w| w.contains("cut to 500"));
    prop_assert_eq!(cut, clean.chars().count() > 500, "{:?}", warnings);
    let tagged = warnings
        .iter()
        .any(|w| w.contains("looks like a robot tag"));
    prop_assert_eq!(tagged, clean.starts_with('['));
    if tagged {
        prop_assert!(out.starts_with("operator says: "));
    }
    prop_assert!(out.chars().count() <= 500 + "operator says: ".len());
    Ok(())
}

proptest! {
    #![proptest_config(config(1024, 1))]

    /// Text sent into one long-running lite mission, which steps once (0.1 s) after each
    /// message, so the robots receive, reject and plan on the messages as they come (a
    /// new mission starts when one ends).
    #[test]
    fn operator_text_in_a_running_mission(text in operator_text()) {
        static RUNNING: Mutex<Option<(Mission, Vec<Event>)>> = Mutex::new(None);
        let mut running = RUNNING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if running.as_ref().is_none_or(|(m, _)| m.done()) {
            *running = Some((lite_mission(), Vec::new()));
        }
        let (mission, events) = running.as_mut().unwrap();
        events.clear();
        send_and_check(mission, &text, events)?;
        prop_assert!(mission.step(events).is_ok());
    }

    /// The planner's reading of operator words against seen objects and the disk.
    #[test]
    fn redirect_targets(
        text in operator_text(),
        labels in proptest::collection::vec(prop_oneof![any::<String>(), Just("barn".to_string()), Just(String::new())], 0..4),
        xy in proptest::collection::vec((-1e4f32..1e4, -1e4f32..1e4, any::<f32>()), 4),
        centre in (-100.0f32..100.0, -100.0f32..100.0),
        radius_m in 10.0f32..200.0,
    ) {
        let context: Vec<ContextObject> = labels
            .into_iter()
            .zip(&xy)
            .map(|(label, (x, y, t))| ContextObject { label, position_m: Vec2::new(*x, *y), count: 1, last_seen_s: *t })
            .collect();
        let disk = (Vec2::new(centre.0, centre.1), radius_m);
        if let Some(p) = redirect_target(&text, &context, disk) {
            // A point from numbers or a compass word lies in (or by) the disk; one from a
            // seen object is where the object was seen.
            let from_context = context.iter().any(|o| o.position_m == p);
            prop_assert!(from_context || p.distance(disk.0) <= radius_m + 10.0, "{p}");
        }
    }
}

proptest! {
    #![proptest_config(config(64, 200))]

    /// A fresh lite mission, a few messages at random times over its first ten seconds.
    #[test]
    fn operator_text_at_times(texts in proptest::collection::vec((0u32..100, operator_text()), 1..6)) {
        let mut mission = lite_mission();
        let mut events = Vec::new();
        let mut texts = texts;
        texts.sort_by_key(|(step, _)| *step);
        let mut next = texts.into_iter().peekable();
        for step in 0..100 {
            while let Some((_, text)) = next.next_if(|(s, _)| *s <= step) {
                send_and_check(&mut mission, &text, &mut events)?;
            }
            prop_assert!(mission.step(&mut events).is_ok());
        }
    }
}
