//! The offline cue prior (paper, Sec. "Role Assignment", aerial triage): for the goal
//! class, weights over the detector's context labels, so that the same code ranks rubble
//! for a trapped person and a trail for a hiker. The paper has a language model read the
//! brief and write the prior; until one is configured this documented general table
//! (`assets/cue_prior.toml`), keyed by the goal class alone, stands in for it: it never
//! reads a tier's words.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{InputError, Result};

const BUILTIN_TOML: &str = include_str!("../../../assets/cue_prior.toml");

/// One cue: a context label and its weight (1.0 is neutral).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Cue {
    /// The detector's context label.
    pub label: String,
    /// Its weight.
    pub weight: f32,
}

/// The cues of one goal class.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GoalCues {
    /// The goal class (the scale law's goal noun).
    pub class: String,
    /// Its cues.
    pub cues: Vec<Cue>,
}

/// The cue table: cues per goal class.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CueTable {
    /// One entry per goal class.
    pub goal: Vec<GoalCues>,
}

impl CueTable {
    /// The table shipped in `assets/cue_prior.toml`.
    pub fn builtin() -> Result<Self> {
        Self::parse(BUILTIN_TOML, "assets/cue_prior.toml")
    }

    /// A table of the same form (labels and positive weights per goal class) from the
    /// TOML `text` of the file `path` (named in errors); VLFM's affinity table is one.
    pub fn parse(text: &str, path: &str) -> Result<Self> {
        let table: Self = toml::from_str(text).map_err(|e| InputError::Parse {
            path: Path::new(path).to_path_buf(),
            message: e.message().to_string(),
        })?;
        if let Some(c) = table
            .goal
            .iter()
            .flat_map(|g| &g.cues)
            .find(|c| !(c.weight.is_finite() && c.weight > 0.0))
        {
            return Err(InputError::invalid(
                path,
                format!("weight of {:?}", c.label),
                c.weight,
                "must be a positive number",
            )
            .into());
        }
        Ok(table)
    }

    /// The prior for goal class `class`: its cues' labels and weights (none for a class
    /// the table does not list).
    pub fn prior(&self, class: &str) -> Vec<(String, f32)> {
        self.goal
            .iter()
            .find(|g| g.class == class)
            .map(|g| g.cues.iter().map(|c| (c.label.clone(), c.weight)).collect())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prior depends on the goal class only: a person's cues are the same whatever the
    /// brief says of farms or trails (regression: "farm", "barn" and "shed" in the brief
    /// switched on the farm generator's own cue objects).
    #[test]
    fn the_prior_is_keyed_by_the_goal_class_alone() {
        let table = CueTable::builtin().expect("the built-in cue table parses");
        let person = table.prior("person");
        for label in ["smoke", "open door", "trail", "backpack", "rubble", "barn"] {
            assert!(
                person.iter().any(|(l, w)| l == label && *w > 1.0),
                "{label}"
            );
        }
        assert!(table.prior("bench").is_empty());
    }
}
