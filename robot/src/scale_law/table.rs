//! The goal-noun height table (`assets/goal_heights.toml`): about 40 goal nouns with
//! heights, plus the settings the UAV must fly over.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{read_text, InputError, Result};

/// The built-in table, compiled in from `assets/goal_heights.toml`.
const BUILTIN_TOML: &str = include_str!("../../../assets/goal_heights.toml");

/// A goal class the scale law knows the height of.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GoalEntry {
    /// Canonical noun (may be several words, e.g. "water tower").
    pub noun: String,
    /// Upright height h in metres.
    pub height_m: f32,
    /// The smaller horizontal extent of a structure or vehicle, metres (none for small
    /// objects).
    #[serde(default)]
    pub depth_m: Option<f32>,
    /// Other names, matched like the noun (plurals included).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub synonyms: Vec<String>,
}

impl GoalEntry {
    /// Checks the entry (`context` names it in the error): a noun with a letter or digit
    /// (an empty one would match anywhere in a brief), a positive finite height, a
    /// non-negative finite depth.
    pub fn validate(&self, context: &str) -> Result<()> {
        if !self.noun.chars().any(char::is_alphanumeric) {
            return Err(InputError::invalid(
                context,
                "goal noun",
                format!("{:?}", self.noun),
                "must name something",
            )
            .into());
        }
        if !(self.height_m.is_finite() && self.height_m > 0.0) {
            return Err(InputError::invalid(
                context,
                format!("goal '{}'.height_m", self.noun),
                self.height_m,
                "must be a positive number of metres",
            )
            .into());
        }
        if let Some(d) = self.depth_m.filter(|d| !(d.is_finite() && *d >= 0.0)) {
            return Err(InputError::invalid(
                context,
                format!("goal '{}'.depth_m", self.noun),
                d,
                "must be a non-negative number of metres",
            )
            .into());
        }
        Ok(())
    }
}

/// A setting the UAV has to clear: a structure or canopy named by the brief.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SettingEntry {
    /// Canonical noun.
    pub noun: String,
    /// Height of the structure or canopy top above ground, metres.
    pub overhead_m: f32,
    /// Whether this is a canopy (tilts the camera to a 60 deg decline).
    #[serde(default)]
    pub canopy: bool,
    /// Other names.
    #[serde(default)]
    pub synonyms: Vec<String>,
}

/// The goal-noun height table.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeightTable {
    /// Goal classes.
    pub goal: Vec<GoalEntry>,
    /// Settings to fly over.
    #[serde(default)]
    pub setting: Vec<SettingEntry>,
}

impl HeightTable {
    /// The table shipped in `assets/goal_heights.toml`.
    pub fn builtin() -> Result<Self> {
        Self::parse(BUILTIN_TOML, Path::new("assets/goal_heights.toml"))
    }

    /// Reads a table from a TOML file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        Self::parse(&text, path)
    }

    /// Parses a table from TOML text; `path` names the source in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let table: Self = toml::from_str(text).map_err(|e| InputError::Parse {
            path: path.to_path_buf(),
            message: e.message().to_string(),
        })?;
        let context = path.display().to_string();
        for g in &table.goal {
            g.validate(&context)?;
        }
        for s in &table.setting {
            if !(s.overhead_m.is_finite() && s.overhead_m >= 0.0) {
                return Err(InputError::invalid(
                    &context,
                    format!("setting '{}'.overhead_m", s.noun),
                    s.overhead_m,
                    "must be a non-negative number of metres",
                )
                .into());
            }
        }
        Ok(table)
    }

    /// The goal entry whose canonical noun is `noun`.
    pub fn goal(&self, noun: &str) -> Option<&GoalEntry> {
        self.goal.iter().find(|g| g.noun == noun)
    }

    /// The table with `extra` goals after its own (a language model's estimate for a noun
    /// the table lacks; a noun the table has keeps the table's entry, listed first).
    pub fn with_goals(mut self, extra: &[GoalEntry]) -> Self {
        self.goal.extend(extra.iter().cloned());
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_has_about_forty_goals() {
        let t = HeightTable::builtin().unwrap();
        assert!(t.goal.len() >= 38, "{}", t.goal.len());
        assert_eq!(t.goal("church").unwrap().height_m, 15.0);
        assert_eq!(t.goal("person").unwrap().height_m, 1.7);
    }

    #[test]
    fn negative_height_is_rejected_with_its_name() {
        let err = HeightTable::parse(
            "[[goal]]\nnoun = \"x\"\nheight_m = -1.0\n",
            Path::new("t.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("goal 'x'.height_m") && err.contains("-1"),
            "{err}"
        );
    }
}
