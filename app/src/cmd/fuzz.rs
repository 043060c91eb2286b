//! Fuzzing the binary's own argument parsers (docs/FUZZING.md): `--say T:TEXT`, the
//! calibration's `--seeds a..b | N`, `--seed`, `--tier`, and the console's `--speed` and
//! `--exit-after`. Each takes any text; what it accepts is in range, what it refuses is
//! an error that says what was expected. The case count is the fuzz suite's
//! (`HEROIC_FUZZ_CASES`, 256 by default).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use proptest::test_runner::Config;

use super::calibrate::parse_seeds;
use super::gui::{parse_seconds, parse_speed};
use super::run::parse_said;
use super::{parse_seed, parse_tier};

fn config() -> Config {
    let cases = std::env::var("HEROIC_FUZZ_CASES")
        .ok()
        .and_then(|v| v.trim().parse::<u32>().ok())
        .unwrap_or(256);
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

/// Text shaped like the flags' values: numbers (odd ones too), separators, words.
fn flag_text() -> impl Strategy<Value = String> {
    let number = prop_oneof![
        any::<u64>().prop_map(|n| n.to_string()),
        any::<i64>().prop_map(|n| n.to_string()),
        any::<f32>().prop_map(|x| x.to_string()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        proptest::sample::select(vec![
            "",
            " ",
            "0",
            "-0",
            "+1",
            "1.5",
            "NaN",
            "nan",
            "inf",
            "-inf",
            "infinity",
            "1e39",
            "1e-50",
            "18446744073709551616",
            "0x10",
            "٣",
            "\u{0}",
            " 12 ",
        ])
        .prop_map(str::to_string),
    ];
    let sep = proptest::sample::select(vec![":", "..", "::", ": ", "", "/", "..."]);
    let text = prop_oneof![
        any::<String>(),
        proptest::sample::select(vec!["search the barn first", "[LEAD] (1, 2)", ":", ""])
            .prop_map(str::to_string),
    ];
    prop_oneof![
        (number.clone(), sep, text.clone()).prop_map(|(n, s, t)| format!("{n}{s}{t}")),
        number,
        text,
    ]
}

proptest! {
    #![proptest_config(config())]

    /// `--say T:TEXT` (any number of them): times in seconds that a mission reaches
    /// (finite, not negative), or an error that shows the form.
    #[test]
    fn say_messages(say in proptest::collection::vec(flag_text(), 0..4)) {
        match parse_said(&say) {
            Ok(said) => {
                prop_assert_eq!(said.len(), say.len());
                for (t, _) in &said {
                    prop_assert!(t.is_finite() && *t >= 0.0, "time {}", t);
                }
            }
            Err(e) => prop_assert!(e.to_string().starts_with("--say"), "{e}"),
        }
    }

    /// The calibration's seeds: a non-empty range, or an error naming the flag.
    #[test]
    fn calibration_seeds(text in flag_text()) {
        match parse_seeds(&text) {
            Ok(r) => prop_assert!(r.start < r.end),
            Err(e) => prop_assert!(e.starts_with("seeds"), "{e}"),
        }
    }

    /// `--seed`, `--tier`, `--speed`, `--exit-after`.
    #[test]
    fn single_values(text in flag_text()) {
        if let Err(e) = parse_seed(&text) {
            prop_assert!(e.contains("seed"));
        }
        if let Ok(t) = parse_tier(&text) {
            prop_assert_eq!(parse_tier(t.name()), Ok(t));
        }
        match parse_speed(&text) {
            Ok(x) => prop_assert!((1.0..=50.0).contains(&x)),
            Err(e) => prop_assert!(e.contains("speed")),
        }
        match parse_seconds(&text) {
            Ok(x) => prop_assert!(x.is_finite() && x > 0.0),
            Err(e) => prop_assert!(e.contains("seconds")),
        }
    }
}
