//! Fuzzing the mission brief (the scene file's `mission`, `heroic law "<brief>"`):
//! [`ScaleLaw::from_text`] over arbitrary unicode and over the generators' own briefs with
//! words swapped, dropped, repeated and replaced by goal nouns, settings, visibility cues,
//! counts and odd numbers, up to tens of thousands of words. A brief is refused with an
//! error that quotes it, or gives a law of finite, positive numbers; a mission runs a few
//! lite steps on whatever brief it accepts.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::OnceLock;

use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::scale_law::{HeightTable, ScaleLaw};
use heroic_engine::scene::{Scene, Tier};
use heroic_tests::fuzz_support::{config, tally};
use proptest::prelude::*;

/// The generators' briefs (every tier, seeds 0 to 7) and a vocabulary to splice in.
struct Fixtures {
    briefs: Vec<String>,
    words: Vec<String>,
    scene: Scene,
}

/// Words the parser looks for, and numbers it reads.
const EXTRA_WORDS: &[&str] = &[
    "partly visible",
    "partially hidden",
    "buried",
    "under the rubble",
    "in the rubble",
    "pinned",
    "trapped",
    "inside",
    "indoors",
    "half",
    "percent",
    "%",
    "40%",
    "0%",
    "-5%",
    "100%",
    "100.0001%",
    "1e-30%",
    "1e39%",
    "nan%",
    "inf%",
    "NaN",
    "inf",
    "0.0000001",
    "1e39",
    "-3",
    "0",
    "4294967296",
    "99999999999999999999",
    "twelve",
    "one",
    "all",
    "victims",
    "survivors",
    "people",
    "ies",
    "es",
    "s",
    "'",
    ".",
    "..",
    "'s",
    "İ",
    "ß",
    "ǅ",
    "\u{301}",
    "\u{0}",
    "\u{200b}",
    "٣",
    "🚁",
];

fn fixtures() -> &'static Fixtures {
    static F: OnceLock<Fixtures> = OnceLock::new();
    F.get_or_init(|| {
        let mut briefs = Vec::new();
        for tier in Tier::ALL {
            for seed in 0..8 {
                briefs.push(Scene::generate(tier, seed).unwrap().mission);
            }
        }
        briefs.sort();
        briefs.dedup();
        let table = HeightTable::builtin().unwrap();
        let mut words: Vec<String> = EXTRA_WORDS.iter().map(|w| w.to_string()).collect();
        for g in &table.goal {
            words.push(g.noun.clone());
            words.extend(g.synonyms.iter().cloned());
        }
        for s in &table.setting {
            words.push(s.noun.clone());
            words.extend(s.synonyms.iter().cloned());
        }
        for b in &briefs {
            words.extend(b.split_whitespace().map(str::to_string));
        }
        Fixtures {
            briefs,
            words,
            scene: Scene::generate(Tier::Standard, 0).unwrap(),
        }
    })
}

/// One edit of a brief's word list.
#[derive(Clone, Debug)]
enum WordEdit {
    Swap(usize, usize),
    Drop(usize),
    Insert(usize, usize),
    Replace(usize, usize),
    Repeat(usize, usize),
    Upper(usize),
    Number(usize, f64),
}

/// One edit, a word repeated at most `max_repeat` times.
fn word_edit(max_repeat: usize) -> impl Strategy<Value = WordEdit> {
    let i = any::<usize>();
    prop_oneof![
        1 => (i, any::<usize>()).prop_map(|(a, b)| WordEdit::Swap(a, b)),
        1 => i.prop_map(WordEdit::Drop),
        3 => (i, any::<usize>()).prop_map(|(a, w)| WordEdit::Insert(a, w)),
        2 => (i, any::<usize>()).prop_map(|(a, w)| WordEdit::Replace(a, w)),
        1 => (i, 0..=max_repeat).prop_map(|(a, n)| WordEdit::Repeat(a, n)),
        1 => i.prop_map(WordEdit::Upper),
        1 => (i, any::<f64>()).prop_map(|(a, x)| WordEdit::Number(a, x)),
    ]
}

/// Separators to join the words with.
const SEPARATORS: &[&str] = &[" ", "  ", "", "\n", ",", ", ", "-", "\u{a0}", "\t", "/"];

/// A generator's brief with `edits` applied, joined by `sep`.
fn edited(pick: usize, edits: &[WordEdit], sep: &str) -> String {
    let f = fixtures();
    let mut words: Vec<String> = f.briefs[pick % f.briefs.len()]
        .split_whitespace()
        .map(str::to_string)
        .collect();
    let vocab = |k: usize| f.words[k % f.words.len()].clone();
    for e in edits {
        let n = words.len().max(1);
        match *e {
            WordEdit::Swap(a, b) if !words.is_empty() => words.swap(a % n, b % n),
            WordEdit::Drop(a) if !words.is_empty() => {
                words.remove(a % n);
            }
            WordEdit::Insert(a, w) => words.insert(a % (words.len() + 1), vocab(w)),
            WordEdit::Replace(a, w) if !words.is_empty() => words[a % n] = vocab(w),
            WordEdit::Repeat(a, times) if !words.is_empty() => {
                let w = words[a % n].clone();
                let at = a % n;
                words.splice(at..at, std::iter::repeat_n(w, times));
            }
            WordEdit::Upper(a) if !words.is_empty() => words[a % n] = words[a % n].to_uppercase(),
            WordEdit::Number(a, x) => words.insert(a % (words.len() + 1), format!("{x}")),
            _ => {}
        }
    }
    words.join(sep)
}

/// A brief is refused with an error that quotes it (or its start), or yields a law whose
/// numbers are finite and positive.
fn check(text: &str) -> Result<(), TestCaseError> {
    match ScaleLaw::from_text(text) {
        Ok((brief, law)) => {
            tally("brief: law");
            let nu = brief.visible_fraction;
            prop_assert!(nu > 0.0 && nu <= 1.0, "nu {nu} from {text:?}");
            for (name, x) in [
                ("r_max_m", law.r_max_m),
                ("altitude_m", law.altitude_m),
                ("sweep_spacing_m", law.sweep_spacing_m),
                ("lowest_safe_altitude_m", law.lowest_safe_altitude_m),
            ] {
                prop_assert!(x.is_finite() && x > 0.0, "{name} = {x} from {text:.200?}");
            }
            prop_assert!(law.camera_decline_rad.is_finite());
        }
        Err(e) => {
            tally("brief: no goal");
            let message = e.to_string();
            prop_assert!(message.contains("names no goal"), "{message}");
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(1024, 1))]

    /// Arbitrary unicode text.
    #[test]
    fn arbitrary_text(text in any::<String>()) {
        check(&text)?;
    }

    /// Arbitrary words of the parser's own vocabulary, in any order and number.
    #[test]
    fn vocabulary_soup(picks in proptest::collection::vec(any::<usize>(), 0..40), sep in proptest::sample::select(SEPARATORS)) {
        let f = fixtures();
        let words: Vec<&str> = picks.iter().map(|k| f.words[k % f.words.len()].as_str()).collect();
        check(&words.join(sep))?;
    }

    /// The generators' briefs, edited.
    #[test]
    fn edited_briefs(pick in any::<usize>(), edits in proptest::collection::vec(word_edit(200), 1..6), sep in proptest::sample::select(SEPARATORS)) {
        check(&edited(pick, &edits, sep))?;
    }
}

proptest! {
    // Few cases in CI: a debug build takes up to a second a case.
    #![proptest_config(config(8, 200))]

    /// Huge briefs: one word repeated 1,000 to 50,000 times, and a few small edits.
    #[test]
    fn huge_briefs(
        pick in any::<usize>(),
        (at, times) in (any::<usize>(), 1000usize..=50_000),
        edits in proptest::collection::vec(word_edit(20), 0..3),
    ) {
        let mut edits = edits;
        edits.push(WordEdit::Repeat(at, times));
        check(&edited(pick, &edits, " "))?;
    }
}

proptest! {
    #![proptest_config(config(64, 100))]

    /// An edited brief in a real scene: a lite mission starts on it (or refuses it
    /// clearly) and runs two seconds.
    #[test]
    fn edited_briefs_run(pick in any::<usize>(), edits in proptest::collection::vec(word_edit(20), 1..4)) {
        let mut scene = fixtures().scene.clone();
        scene.mission = edited(pick, &edits, " ");
        match Mission::new(scene, MissionConfig::default(), Mode::Lite, None) {
            Ok(mut mission) => {
                let mut events = Vec::new();
                for _ in 0..20 {
                    mission.step(&mut events).unwrap();
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("names no goal"), "{e}"),
        }
    }
}
