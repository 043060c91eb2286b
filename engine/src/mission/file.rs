//! A mission file (TOML): what the command-line flags hold, in one place a team can keep
//! beside its results. `heroic run`, `gui`, `soak` and `eval` read it with `--mission
//! FILE`; a flag given as well overrides the file's value; every output names the file.
//!
//! ```toml
//! tier = "disaster"        # or: scene = "my-scene.json" (relative to this file)
//! seed = 7
//! method = "heroic"
//! ablations = []           # e.g. ["no_ray_belief"]
//! mode = "lite"            # or "full"
//! budget_s = 900.0
//!
//! [faults]
//! drop = 0.3               # shares in [0, 1]
//! delay_s = 2.0
//! jitter_s = 1.0
//! duplicate = 0.1
//! reorder = 0.3
//! outages = [{ robot = "uav", from_s = 100.0, to_s = 220.0 }]
//!
//! [planner]
//! backend = "scripted"     # the only one built so far
//!
//! [[say]]                  # operator messages
//! t_s = 120.0
//! text = "search the barn first"
//! ```
//!
//! Unknown keys are refused (a misspelt key would otherwise be silently ignored).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::agent::{Ablation, Method};
use crate::error::{InputError, Result};
use crate::protocol::{ChannelConfig, Outage};
use crate::scene::Tier;

/// Perception mode as a mission file names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeName {
    /// Rendered frames.
    Full,
    /// The analytic detector.
    Lite,
}

/// The `[faults]` table: each key given overrides the default channel's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Faults {
    /// Probability a delivery is lost.
    pub drop: Option<f32>,
    /// Mean latency, seconds.
    pub delay_s: Option<f32>,
    /// Uniform jitter on the latency, seconds.
    pub jitter_s: Option<f32>,
    /// Probability a delivery arrives twice.
    pub duplicate: Option<f32>,
    /// Probability a delivery is held back (reordered).
    pub reorder: Option<f32>,
    /// Windows in which one robot hears nothing.
    #[serde(default)]
    pub outages: Vec<Outage>,
}

impl Faults {
    /// `channel` with these faults in force.
    pub fn apply(&self, channel: &mut ChannelConfig) {
        for (slot, value) in [
            (&mut channel.drop_prob, self.drop),
            (&mut channel.latency_s, self.delay_s),
            (&mut channel.jitter_s, self.jitter_s),
            (&mut channel.duplicate_prob, self.duplicate),
            (&mut channel.reorder_prob, self.reorder),
        ] {
            if let Some(v) = value {
                *slot = v;
            }
        }
        channel.outages.extend(self.outages.iter().copied());
    }

    /// Whether any fault is set.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// The `[planner]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerChoice {
    /// The planner backend: "scripted" (the language-model backends are not built yet).
    pub backend: String,
}

impl Default for PlannerChoice {
    fn default() -> Self {
        Self {
            backend: "scripted".into(),
        }
    }
}

/// One `[[say]]` entry: an operator message at a sim time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Say {
    /// When, sim seconds.
    pub t_s: f32,
    /// What.
    pub text: String,
}

/// A mission file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionFile {
    /// The tier to generate.
    pub tier: Option<Tier>,
    /// The generator seed.
    pub seed: Option<u64>,
    /// A scene file instead of a tier (relative paths are the mission file's).
    pub scene: Option<PathBuf>,
    /// The method.
    pub method: Option<Method>,
    /// HEROIC's ablations.
    #[serde(default)]
    pub ablations: Vec<Ablation>,
    /// Lite or full perception.
    pub mode: Option<ModeName>,
    /// The budget T_max, sim seconds.
    pub budget_s: Option<f32>,
    /// Channel faults.
    #[serde(default)]
    pub faults: Faults,
    /// The planner backend.
    #[serde(default)]
    pub planner: PlannerChoice,
    /// Operator messages.
    #[serde(default)]
    pub say: Vec<Say>,
    /// Where the file was read from (not a key of the file).
    #[serde(skip)]
    pub path: PathBuf,
}

impl MissionFile {
    /// Reads and checks a mission file; the error names the file and the problem (with
    /// line and column for a TOML error).
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and checks mission-file `text` read from `path`.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut file: Self = toml::from_str(text).map_err(|e| InputError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().replace('\n', " "),
        })?;
        file.path = path.to_path_buf();
        if let Some(scene) = &file.scene {
            if file.tier.is_some() || file.seed.is_some() {
                return Err(file.invalid(
                    "scene",
                    scene.display(),
                    "give a scene file or a tier and seed, not both",
                ));
            }
            if scene.is_relative() {
                let dir = path.parent().unwrap_or(Path::new("."));
                file.scene = Some(dir.join(scene));
            }
        }
        if let Some(b) = file.budget_s {
            if !(b.is_finite() && b > 0.0 && b <= 86_400.0) {
                return Err(file.invalid("budget_s", b, "must be positive seconds, at most a day"));
            }
        }
        if file.planner.backend != "scripted" {
            return Err(file.invalid(
                "planner.backend",
                &file.planner.backend,
                "only \"scripted\" is built in this version (the language-model backends are not)",
            ));
        }
        if let Some(s) = file
            .say
            .iter()
            .find(|s| !(s.t_s.is_finite() && s.t_s >= 0.0))
        {
            return Err(file.invalid("say.t_s", s.t_s, "must be a time >= 0 s"));
        }
        file.channel().map_err(|e| file.invalid("faults", "", &e))?;
        Ok(file)
    }

    fn invalid(
        &self,
        field: &str,
        value: impl std::fmt::Display,
        reason: &str,
    ) -> crate::EngineError {
        InputError::invalid(self.path.display().to_string(), field, value, reason).into()
    }

    /// The default channel with this file's faults, checked.
    pub fn channel(&self) -> std::result::Result<ChannelConfig, String> {
        let mut channel = ChannelConfig::default();
        self.faults.apply(&mut channel);
        channel.validate()?;
        Ok(channel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"
tier = "disaster"
seed = 7
method = "heroic"
ablations = ["no_ray_belief"]
mode = "lite"
budget_s = 600.0

[faults]
drop = 0.3
delay_s = 2.0
outages = [{ robot = "uav", from_s = 100.0, to_s = 220.0 }]

[[say]]
t_s = 120.0
text = "search the barn first"
"#;

    #[test]
    fn the_documented_example_reads_back() {
        let f = MissionFile::parse(EXAMPLE, Path::new("m.toml")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (f.tier, f.seed, f.method),
            (Some(Tier::Disaster), Some(7), Some(Method::Heroic))
        );
        assert_eq!(f.ablations, vec![Ablation::NoRayBelief]);
        assert_eq!(f.mode, Some(ModeName::Lite));
        let c = f.channel().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((c.drop_prob, c.latency_s, c.outages.len()), (0.3, 2.0, 1));
        assert_eq!(
            c.jitter_s,
            ChannelConfig::default().jitter_s,
            "unset keys keep the default"
        );
        assert_eq!(f.say[0].text, "search the barn first");
    }

    #[test]
    fn the_module_docs_example_reads_back() {
        let docs: String = include_str!("file.rs")
            .lines()
            .skip_while(|l| !l.starts_with("//! ```toml"))
            .skip(1)
            .take_while(|l| !l.starts_with("//! ```"))
            .map(|l| l.trim_start_matches("//!").trim_start_matches(' '))
            .collect::<Vec<_>>()
            .join("\n");
        let docs = docs.replace(
            "tier = \"disaster\"        # or: scene = \"my-scene.json\" (relative to this file)",
            "tier = \"disaster\"",
        );
        assert!(
            MissionFile::parse(&docs, Path::new("doc.toml")).is_ok(),
            "{docs}"
        );
    }

    #[test]
    fn bad_files_are_refused_naming_the_file_and_the_problem() {
        for (text, word) in [
            ("tier = \"moon\"", "moon"),
            ("tyer = \"forest\"", "tyer"),
            ("budget_s = -5.0", "budget_s"),
            ("[faults]\ndrop = 2.0", "drop"),
            ("[planner]\nbackend = \"openai\"", "scripted"),
            ("tier = \"forest\"\nscene = \"s.json\"", "not both"),
            ("seed = -1", "seed"),
            ("[[say]]\nt_s = nan\ntext = \"x\"", "say"),
            ("tier = ", "m.toml"),
        ] {
            let e = MissionFile::parse(text, Path::new("m.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(word) && e.contains("m.toml"), "{text:?}: {e}");
        }
    }
}
