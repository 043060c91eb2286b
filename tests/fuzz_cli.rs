//! Fuzzing the evaluation's small parsers (`heroic eval --seeds a..b --shard k/N`, the
//! tier, method and ablation names every subcommand takes) and its JSON-lines reader
//! (`DIR/episodes.jsonl`, read when a sweep resumes and by `heroic eval merge`): arbitrary
//! text, and real records serialised, mutated and damaged. A bad line is an error naming
//! the file and the line, or (the last line, cut short) dropped; never a panic; and what
//! is read can be summarised. The binary's own argument parsers (`--say T:TEXT`, the
//! calibration's seeds, speeds) are fuzzed in the binary (`app/src/cmd/fuzz.rs`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use heroic_engine::agent::{Ablation, Method};
use heroic_engine::eval::campaign::{
    parse_seeds, read_records, Condition, EpisodeRecord, EpisodeStore, Shard, Summary,
    EPISODES_FILE, EPISODE_FORMAT_VERSION,
};
use heroic_engine::mission::FailureCause;
use heroic_engine::scene::Tier;
use heroic_tests::fuzz_support::{apply, config, damage, damaged, edits, tally, to_json};
use proptest::prelude::*;
use toml::Value;

/// Text shaped like the small parsers' input.
fn spec_text() -> impl Strategy<Value = String> {
    let number = prop_oneof![
        any::<u64>().prop_map(|n| n.to_string()),
        any::<u32>().prop_map(|n| n.to_string()),
        any::<i64>().prop_map(|n| n.to_string()),
        proptest::sample::select(vec![
            "",
            " ",
            "0",
            "00",
            "-0",
            "+1",
            "18446744073709551616",
            "4294967296",
            "1.5",
            "1e3",
            "٣",
            "0x10",
            "NaN",
            "\u{0}",
            "k",
            "N",
        ])
        .prop_map(str::to_string),
    ];
    let sep = proptest::sample::select(vec![
        "..", "/", "...", "..=", " .. ", "/ ", "//", ":", "-", "",
    ]);
    prop_oneof![
        (number.clone(), sep, number.clone()).prop_map(|(a, s, b)| format!("{a}{s}{b}")),
        number,
        any::<String>(),
    ]
}

proptest! {
    #![proptest_config(config(1024, 1))]

    /// `--seeds a..b`: a non-empty half-open range, or an error naming the flag.
    #[test]
    fn seed_ranges(text in spec_text()) {
        match parse_seeds(&text) {
            Ok(r) => prop_assert!(r.start < r.end),
            Err(e) => prop_assert!(e.to_string().contains("seeds"), "{e}"),
        }
    }

    /// `--shard k/N`: 0 <= k < N, or an error naming the flag.
    #[test]
    fn shards(text in spec_text()) {
        match Shard::parse(&text) {
            Ok(s) => {
                prop_assert!(s.index < s.count);
                prop_assert!(s.owns(s.index as usize));
            }
            Err(e) => prop_assert!(e.to_string().contains("shard"), "{e}"),
        }
    }

    /// Tier, method and ablation names: a known one (its name parses back to it), or an
    /// error that lists the choices.
    #[test]
    fn names(text in prop_oneof![any::<String>(), proptest::sample::select(vec!["heroic", "Heroic", " vlfm ", "forest", "FARM", "no_commit_gate", "no-commit-gate", ""]).prop_map(str::to_string)]) {
        match text.parse::<Tier>() {
            Ok(t) => prop_assert_eq!(t.name().parse::<Tier>().ok(), Some(t)),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
        match text.parse::<Method>() {
            Ok(m) => prop_assert_eq!(m.name().parse::<Method>().ok(), Some(m)),
            Err(e) => prop_assert!(!e.is_empty()),
        }
        if let Err(e) = text.parse::<Ablation>() {
            prop_assert!(!e.is_empty());
        }
    }
}

/// Real records: successes and failures, methods and ablations.
fn records() -> &'static Vec<Value> {
    static R: OnceLock<Vec<Value>> = OnceLock::new();
    R.get_or_init(|| {
        let base = EpisodeRecord {
            format_version: EPISODE_FORMAT_VERSION,
            tier: Tier::Disaster,
            seed: 3,
            method: Method::Heroic,
            ablation: None,
            mode: "lite".into(),
            success: true,
            time_to_find_s: Some(212.5),
            declared: true,
            false_declarations: 0,
            mission_complete_messages: 2,
            identified: true,
            failure_cause: None,
            ended_s: 212.5,
            log_hash: "00ff00ff00ff00ff".into(),
            acted: true,
            wall_s: 1.25,
            error: None,
        };
        let failed = EpisodeRecord {
            tier: Tier::Farm,
            seed: 11,
            method: Method::Frontier,
            success: false,
            time_to_find_s: None,
            declared: false,
            false_declarations: 3,
            identified: false,
            failure_cause: Some(FailureCause::CouldNotReach),
            ended_s: 900.0,
            ..base.clone()
        };
        let ablated = EpisodeRecord {
            ablation: Some(Ablation::ALL[0]),
            seed: 4,
            ..base.clone()
        };
        let broken = EpisodeRecord {
            acted: false,
            error: Some("scene: bad".into()),
            seed: 5,
            ..failed.clone()
        };
        [base, failed, ablated, broken]
            .iter()
            .map(|r| Value::try_from(r).unwrap())
            .collect()
    })
}

/// A scratch directory for property `name` of this process (the properties run on
/// threads of their own); put it on a RAM disk (`TMPDIR=/dev/shm`) for long runs.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("heroic-fuzz-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Reads `text` as an episode log: records, or an error naming the file and a line. What
/// is read is summarised; opening the store leaves the file ending at a line's end.
fn check_log(name: &str, text: &str) -> Result<(), TestCaseError> {
    let dir = scratch(name);
    let checked = check_log_in(&dir, text);
    std::fs::remove_dir_all(&dir).unwrap();
    checked
}

fn check_log_in(dir: &Path, text: &str) -> Result<(), TestCaseError> {
    let path = dir.join(EPISODES_FILE);
    std::fs::write(&path, text).unwrap();
    match read_records(&path) {
        Ok(records) => {
            tally(if records.is_empty() {
                "log: no records"
            } else {
                "log: records"
            });
            let records: Vec<EpisodeRecord> = records.into_values().collect();
            let mut conditions: Vec<Condition> =
                records.iter().map(|r| r.key().condition).collect();
            conditions.sort();
            conditions.dedup();
            let summary = Summary::new(&records, &Tier::ALL, &conditions);
            prop_assert_eq!(summary.cells.len(), Tier::ALL.len() * conditions.len());
            let (_, again) = EpisodeStore::open(dir).unwrap();
            prop_assert_eq!(again.len(), records.len());
            let after = std::fs::read_to_string(&path).unwrap();
            prop_assert!(after.is_empty() || after.ends_with('\n'));
        }
        Err(e) => {
            tally("log: refused");
            let message = e.to_string();
            prop_assert!(message.contains(EPISODES_FILE), "{}", message);
            prop_assert!(message.contains("line "), "{}", message);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(1024, 1))]

    /// Arbitrary text as an episode log: one line, or several with or without the last
    /// newline.
    #[test]
    fn arbitrary_logs(text in prop_oneof![
        any::<String>(),
        (proptest::collection::vec(any::<String>(), 1..5), any::<bool>())
            .prop_map(|(lines, end)| lines.join("\n") + if end { "\n" } else { "" }),
    ]) {
        check_log("arbitrary", &text)?;
    }

    /// Logs of real records, one of them mutated, the whole log possibly damaged (cut at a
    /// byte, a token spliced in).
    #[test]
    fn mutated_logs(
        picks in proptest::collection::vec(any::<usize>(), 1..6),
        bad in any::<usize>(),
        edits in edits(3, 4),
        damage in damage(),
        newline in any::<bool>(),
    ) {
        let all = records();
        let mut lines: Vec<String> = Vec::new();
        for (i, k) in picks.iter().enumerate() {
            let mut tree = all[k % all.len()].clone();
            if i == bad % picks.len() {
                apply(&mut tree, &edits);
            }
            if let Some(line) = to_json(&tree) {
                lines.push(line);
            }
        }
        let mut text = lines.join("\n");
        if newline {
            text.push('\n');
        }
        check_log("mutated", &damaged(&text, &damage))?;
    }
}
