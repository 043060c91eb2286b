//! Which planner takes the agents' turns, and how a turn's latency maps to simulated time.

use std::path::PathBuf;
use std::str::FromStr;

use heroic_llm::openai::OpenAiConfig;
use serde::{Deserialize, Serialize};

/// How a language model's answer time maps to simulated time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LatencyRule {
    /// The answer enters at the first step at least its measured wall time after the ask.
    /// While a turn is out the simulation runs no faster than the wall clock, so a slow
    /// model costs simulated time as it would on a robot (the paper's missions are
    /// budgeted in simulated time for the same reason).
    Measured,
    /// The answer enters this many simulated seconds after the ask, however long the
    /// model took (the simulation waits for it): reproducible batches.
    Fixed {
        /// Seconds.
        seconds: f32,
    },
}

impl FromStr for LatencyRule {
    type Err = String;

    /// `measured` or `fixed:SECONDS`.
    fn from_str(s: &str) -> Result<Self, String> {
        let s = s.trim();
        if s == "measured" {
            return Ok(Self::Measured);
        }
        let seconds = s
            .strip_prefix("fixed:")
            .and_then(|x| x.trim().parse::<f32>().ok())
            .filter(|x| x.is_finite() && (0.0..=600.0).contains(x))
            .ok_or_else(|| {
                format!("turn latency `{s}`: expected `measured` or `fixed:SECONDS` (0 to 600)")
            })?;
        Ok(Self::Fixed { seconds })
    }
}

/// The language-model backend.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// The deterministic offline planner (`ScriptedPlanner`), no model.
    #[default]
    Scripted,
    /// An OpenAI-compatible chat-completions server (vLLM, llama.cpp's server, Ollama).
    Openai(OpenAiConfig),
    /// The embedded SmolLM2-135M-Instruct (GGUF, Q4_1).
    Smollm2 {
        /// The model file (`None`: the cache directory's, where `heroic model fetch` puts
        /// it).
        model_path: Option<PathBuf>,
    },
}

/// The planner of a mission's agents.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerConfig {
    /// Which backend.
    pub backend: Backend,
    /// How answers enter simulated time.
    pub latency: LatencyRule,
    /// The most tokens one answer may have.
    pub max_tokens: u32,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            backend: Backend::Scripted,
            latency: LatencyRule::Measured,
            max_tokens: 96,
        }
    }
}

impl PlannerConfig {
    /// Whether this is the scripted default (no language model).
    pub fn is_scripted(&self) -> bool {
        self.backend == Backend::Scripted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latency_rules_parse_and_bad_ones_are_named() {
        assert_eq!("measured".parse(), Ok(LatencyRule::Measured));
        assert_eq!("fixed:2.5".parse(), Ok(LatencyRule::Fixed { seconds: 2.5 }));
        for bad in ["fast", "fixed:", "fixed:-1", "fixed:nan", "fixed:9999"] {
            let e = bad.parse::<LatencyRule>().unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }
}
