//! Regression (found by `fuzz_operator`): `Mission::send_operator` measured the 500-character
//! limit in bytes, so 200 characters of a non-Latin script (600 bytes) were logged as "cut
//! to 500 characters" and sent whole. The limit counts characters, as the console's hint
//! does; the warning now comes only when something is cut.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::mission::{Event, Mission, MissionConfig, Mode};
use heroic_engine::scene::{Scene, Tier};

fn warnings_and_sent(text: &str) -> (Vec<String>, Vec<String>) {
    let scene = Scene::generate(Tier::Standard, 0).unwrap();
    let mut mission = Mission::new(scene, MissionConfig::default(), Mode::Lite, None).unwrap();
    let mut events = Vec::new();
    mission.send_operator(text, &mut events);
    let mut warnings = Vec::new();
    let mut sent = Vec::new();
    for e in events {
        match e {
            Event::OperatorWarning { warning, .. } => warnings.push(warning),
            Event::Message { text, .. } => sent.push(text),
            _ => {}
        }
    }
    (warnings, sent)
}

#[test]
fn two_hundred_wide_characters_are_sent_whole_without_a_cut_warning() {
    let text = "搜".repeat(200);
    let (warnings, sent) = warnings_and_sent(&text);
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(sent, vec![text]);
}

#[test]
fn five_hundred_and_one_characters_are_cut_with_the_warning() {
    let (warnings, sent) = warnings_and_sent(&"搜".repeat(501));
    assert_eq!(warnings, vec!["operator message cut to 500 characters"]);
    assert_eq!(sent[0].chars().count(), 500);
}
