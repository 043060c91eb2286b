//! The mission-brief parser: finds the goal noun (plurals and synonyms), visible-fraction
//! cues, a victim count and the settings the UAV must clear (paper, Sec. "The Scale Law":
//! "the height h is looked up from the mission prompt noun ... and the visible fraction nu
//! is estimated from the mission brief").

use serde::Serialize;

use super::table::HeightTable;
use crate::error::{InputError, Result, RobotError};

/// Phrases that imply the target is partly hidden, with the visible fraction they imply.
/// Overlapping matches keep the longest phrase; separate cues combine by taking the minimum.
const VISIBILITY_CUES: &[(&str, f32)] = &[
    ("partly visible", 0.5),
    ("partially visible", 0.5),
    ("half visible", 0.5),
    ("partly hidden", 0.5),
    ("partially hidden", 0.5),
    ("partly buried", 0.5),
    ("partially buried", 0.5),
    ("half buried", 0.5),
    ("buried", 0.3),
    ("under rubble", 0.4),
    ("under the rubble", 0.4),
    ("beneath rubble", 0.4),
    ("beneath the rubble", 0.4),
    ("in rubble", 0.4),
    ("in the rubble", 0.4),
    ("under debris", 0.4),
    ("under the debris", 0.4),
    ("pinned", 0.4),
    ("trapped", 0.5),
    ("inside", 0.35),
    ("indoors", 0.35),
];

const NUMBER_WORDS: &[(&str, u32)] = &[
    ("one", 1),
    ("two", 2),
    ("three", 3),
    ("four", 4),
    ("five", 5),
    ("six", 6),
    ("seven", 7),
    ("eight", 8),
    ("nine", 9),
    ("ten", 10),
    ("eleven", 11),
    ("twelve", 12),
];

/// The goal the brief names.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GoalMatch {
    /// Canonical noun from the height table.
    pub noun: String,
    /// The words as written in the brief.
    pub as_written: String,
    /// Height h from the table, metres.
    pub height_m: f32,
    /// The goal's smaller horizontal extent from the table, metres (0 for small objects).
    pub depth_m: f32,
}

/// A setting the brief names that the UAV must fly over.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SettingMatch {
    /// Canonical noun from the table.
    pub noun: String,
    /// Its overhead height, metres.
    pub overhead_m: f32,
    /// Whether it is a canopy.
    pub canopy: bool,
}

/// What the scale law reads from a natural-language mission brief.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MissionBrief {
    /// The brief as given.
    pub text: String,
    /// The goal noun and its height.
    pub goal: GoalMatch,
    /// Estimated visible fraction nu in (0, 1].
    pub visible_fraction: f32,
    /// The cues that set [`Self::visible_fraction`], as written.
    pub visibility_cues: Vec<String>,
    /// The number of victims the brief states, if it states one.
    pub victim_count: Option<u32>,
    /// Settings the UAV must fly over, in brief order.
    pub settings: Vec<SettingMatch>,
}

impl MissionBrief {
    /// Parses `text` against `table`. Fails with [`RobotError::UnknownGoal`] when no goal
    /// noun of the table appears in the brief.
    pub fn parse(text: &str, table: &HeightTable) -> Result<Self> {
        let words = tokenize(text);

        // Every match of a table phrase, longest first at each position.
        let goal_hits = find_phrases(
            &words,
            table
                .goal
                .iter()
                .enumerate()
                .flat_map(|(i, g)| names(&g.noun, &g.synonyms).map(move |n| (i, n))),
        );
        let setting_hits = find_phrases(
            &words,
            table
                .setting
                .iter()
                .enumerate()
                .flat_map(|(i, s)| names(&s.noun, &s.synonyms).map(move |n| (i, n))),
        );

        // The goal is the earliest goal noun that is not part of a setting phrase
        // ("search the collapsed house for survivors"); failing that, the earliest.
        let inside_setting = |h: &Hit| {
            setting_hits
                .iter()
                .any(|s| s.start <= h.start && h.end <= s.end)
        };
        let goal_hit = goal_hits
            .iter()
            .find(|h| !inside_setting(h))
            .or_else(|| goal_hits.first())
            .ok_or_else(|| {
                let known: Vec<&str> = table.goal.iter().take(8).map(|g| g.noun.as_str()).collect();
                RobotError::UnknownGoal {
                    brief: text.to_string(),
                    known: known.join(", "),
                }
            })?;
        let goal_entry = table.goal.get(goal_hit.entry).ok_or_else(|| {
            InputError::invalid("the height table", "goal", goal_hit.entry, "no such entry")
        })?;
        let goal = GoalMatch {
            noun: goal_entry.noun.clone(),
            as_written: words[goal_hit.start..goal_hit.end].join(" "),
            height_m: goal_entry.height_m,
            depth_m: goal_entry.depth_m.unwrap_or(0.0).max(0.0),
        };

        let mut settings: Vec<SettingMatch> = Vec::new();
        for hit in &setting_hits {
            let overlaps_goal = hit.start < goal_hit.end && goal_hit.start < hit.end;
            if overlaps_goal && !(hit.start <= goal_hit.start && goal_hit.end < hit.end) {
                continue;
            }
            if let Some(s) = table.setting.get(hit.entry) {
                if !settings.iter().any(|m| m.noun == s.noun) {
                    settings.push(SettingMatch {
                        noun: s.noun.clone(),
                        overhead_m: s.overhead_m,
                        canopy: s.canopy,
                    });
                }
            }
        }

        let (visible_fraction, visibility_cues) = visible_fraction(text, &words);
        let victim_count = victim_count(&words, goal_hit.start);

        Ok(Self {
            text: text.to_string(),
            goal,
            visible_fraction,
            visibility_cues,
            victim_count,
            settings,
        })
    }

    /// The highest overhead named by the brief (structure or canopy), if any.
    pub fn overhead_m(&self) -> Option<f32> {
        self.settings
            .iter()
            .map(|s| s.overhead_m)
            .fold(None, |acc: Option<f32>, h| {
                Some(acc.map_or(h, |a| a.max(h)))
            })
    }

    /// Whether any named setting is a canopy.
    pub fn canopy(&self) -> bool {
        self.settings.iter().any(|s| s.canopy)
    }
}

/// Lower-case words; digits and '%' stay inside tokens, everything else splits.
fn tokenize(text: &str) -> Vec<String> {
    text.to_lowercase()
        .split(|c: char| !(c.is_alphanumeric() || c == '%' || c == '.' || c == '\''))
        .map(|w| w.trim_matches(|c| c == '.' || c == '\''))
        .filter(|w| !w.is_empty())
        .map(str::to_string)
        .collect()
}

fn names<'a>(noun: &'a str, synonyms: &'a [String]) -> impl Iterator<Item = &'a str> + 'a {
    std::iter::once(noun).chain(synonyms.iter().map(String::as_str))
}

/// Whether a brief word is `name` or one of its regular plurals.
fn word_matches(word: &str, name: &str) -> bool {
    if word == name {
        return true;
    }
    if let Some(stem) = word.strip_suffix("ies") {
        if name.strip_suffix('y') == Some(stem) {
            return true;
        }
    }
    if let Some(stem) = word.strip_suffix("es") {
        if stem == name {
            return true;
        }
    }
    word.strip_suffix('s') == Some(name)
}

#[derive(Clone, Copy, Debug)]
struct Hit {
    entry: usize,
    start: usize,
    end: usize,
}

/// Finds every occurrence of the named phrases, keeping the longest at each start and
/// dropping matches contained in an earlier, longer one. Sorted by position.
fn find_phrases<'a>(words: &[String], phrases: impl Iterator<Item = (usize, &'a str)>) -> Vec<Hit> {
    let phrases: Vec<(usize, Vec<&str>)> = phrases
        .map(|(entry, p)| (entry, p.split_whitespace().collect()))
        .collect();
    let mut hits: Vec<Hit> = Vec::new();
    for start in 0..words.len() {
        let mut best: Option<Hit> = None;
        for (entry, parts) in &phrases {
            let end = start + parts.len();
            let Some(window) = words.get(start..end) else {
                continue;
            };
            let last = parts.len().saturating_sub(1);
            let matched = window.iter().zip(parts).enumerate().all(|(k, (w, p))| {
                if k == last {
                    word_matches(w, p)
                } else {
                    w == p
                }
            });
            if matched && best.is_none_or(|b| end > b.end) {
                best = Some(Hit {
                    entry: *entry,
                    start,
                    end,
                });
            }
        }
        if let Some(hit) = best {
            if !hits
                .iter()
                .any(|h| h.start <= hit.start && hit.end <= h.end)
            {
                hits.push(hit);
            }
        }
    }
    hits
}

/// The visible fraction the brief implies, and the cues found.
fn visible_fraction(text: &str, words: &[String]) -> (f32, Vec<String>) {
    // An explicit percentage wins: "about 40% visible", "40 percent".
    for (i, w) in words.iter().enumerate() {
        let number = if let Some(n) = w.strip_suffix('%') {
            n.parse::<f32>().ok()
        } else if words.get(i + 1).is_some_and(|n| n == "percent" || n == "%") {
            w.parse::<f32>().ok()
        } else {
            None
        };
        // The fraction, not the percentage, must be above 0 (a tiny percentage underflows).
        if let Some(pct) = number.filter(|p| p.is_finite() && *p / 100.0 > 0.0 && *p <= 100.0) {
            let cue = if w.ends_with('%') {
                w.clone()
            } else {
                format!("{w} percent")
            };
            return (pct / 100.0, vec![cue]);
        }
    }
    let _ = text;
    let hits = find_phrases(
        words,
        VISIBILITY_CUES
            .iter()
            .enumerate()
            .map(|(i, (p, _))| (i, *p)),
    );
    let mut nu = 1.0_f32;
    let mut cues = Vec::new();
    for hit in hits {
        if let Some((phrase, value)) = VISIBILITY_CUES.get(hit.entry) {
            nu = nu.min(*value);
            cues.push((*phrase).to_string());
        }
    }
    (nu, cues)
}

/// A count stated within two words before the goal noun: "3 victims", "all four workers".
fn victim_count(words: &[String], goal_start: usize) -> Option<u32> {
    let from = goal_start.saturating_sub(2);
    words.get(from..goal_start)?.iter().rev().find_map(|w| {
        w.parse::<u32>().ok().filter(|n| *n > 0).or_else(|| {
            NUMBER_WORDS
                .iter()
                .find(|(name, _)| name == w)
                .map(|(_, n)| *n)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> MissionBrief {
        MissionBrief::parse(text, &HeightTable::builtin().unwrap()).unwrap()
    }

    #[test]
    fn goal_nouns_plurals_and_synonyms() {
        assert_eq!(parse("Find the church").goal.noun, "church");
        assert_eq!(parse("find the survivors").goal.noun, "person");
        assert_eq!(parse("locate two hikers").goal.noun, "person");
        assert_eq!(parse("Find the hut in the forest.").goal.noun, "hut");
        assert_eq!(parse("find the red fire truck").goal.noun, "fire truck");
        assert_eq!(parse("find the bench").goal.noun, "bench");
        assert_eq!(parse("look for the children").goal.noun, "child");
    }

    #[test]
    fn a_setting_does_not_steal_the_goal() {
        let b = parse("Search the collapsed house for survivors");
        assert_eq!(b.goal.noun, "person");
        assert_eq!(b.settings[0].noun, "collapsed house");
        assert_eq!(parse("find the house").goal.noun, "house");
    }

    #[test]
    fn visibility_cues() {
        assert_eq!(
            parse("find the person trapped in the collapsed house").visible_fraction,
            0.5
        );
        assert_eq!(
            parse("a person is buried near the barn").visible_fraction,
            0.3
        );
        assert_eq!(
            parse("a person, about 55% visible, lies in the rubble").visible_fraction,
            0.55
        );
        assert_eq!(
            parse("find the person, 30 percent visible").visible_fraction,
            0.3
        );
        assert_eq!(
            parse("find the person partly buried by debris").visible_fraction,
            0.5
        );
        assert_eq!(parse("find the church").visible_fraction, 1.0);
    }

    #[test]
    fn victim_counts() {
        assert_eq!(
            parse("find the 4 workers trapped in the warehouse").victim_count,
            Some(4)
        );
        assert_eq!(parse("find all three victims").victim_count, Some(3));
        assert_eq!(parse("find the victims").victim_count, None);
    }

    #[test]
    fn unknown_goal_is_an_error() {
        let err = MissionBrief::parse("find the thing", &HeightTable::builtin().unwrap())
            .unwrap_err()
            .to_string();
        assert!(err.contains("names no goal"), "{err}");
    }
}
