//! The planner flags `heroic run` and `heroic gui` share: which planner takes HEROIC's
//! turns (`--planner scripted|openai|smollm2`), the OpenAI-compatible server's address and
//! model, the embedded model's file, and how a turn's latency maps to simulated time.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use heroic_engine::agent::Method;
use heroic_engine::mission::{Mission, MissionConfig};
use heroic_engine::perception::vlm::VerifierBackend;
use heroic_engine::perception::Vocabulary;
use heroic_engine::planner::{
    cues, estimate_goal, open_backend, Backend, LatencyRule, PlannerConfig, SharedModel,
    TurnService,
};
use heroic_engine::scale_law::ScaleLaw;
use heroic_engine::RobotError;
use heroic_llm::openai::{OpenAiConfig, RequestStyle};
use heroic_llm::LanguageModel;

/// Which planner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum PlannerName {
    /// The deterministic offline planner (the default; evaluation and CI use it).
    #[default]
    Scripted,
    /// An OpenAI-compatible chat-completions server (vLLM, llama.cpp's server, Ollama).
    Openai,
    /// The embedded SmolLM2-135M-Instruct (`heroic model fetch` first).
    Smollm2,
}

/// Who writes HEROIC's cue prior when a language model plans.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum CuePriorSource {
    /// The planner's language model, once before the mission (the documented table if its
    /// answer has no usable cue).
    #[default]
    Model,
    /// The documented table (`assets/cue_prior.toml`).
    Table,
}

/// Which verifier full mode's robots ask.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum VerifierName {
    /// The calibrated model of the paper's verifier (the default; evaluation and CI use it).
    #[default]
    Calibrated,
    /// A vision model on the OpenAI-compatible server of --base-url (full mode).
    Openai,
}

/// How the OpenAI-compatible server is asked for a tool call.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum StyleName {
    /// `tools` with `tool_choice: required`.
    #[default]
    ToolCalls,
    /// `response_format` with a strict JSON schema of the answer.
    JsonSchema,
}

/// The planner flags.
#[derive(Clone, Debug, Args)]
pub struct PlannerArgs {
    /// Who takes HEROIC's planner turns.
    #[arg(long, value_enum, default_value_t = PlannerName::Scripted)]
    pub planner: PlannerName,
    /// The OpenAI-compatible server's base URL (with --planner openai).
    #[arg(long, value_name = "URL", default_value = "http://127.0.0.1:8000/v1")]
    pub base_url: String,
    /// The model the server serves (with --planner openai).
    #[arg(long, value_name = "NAME")]
    pub model: Option<String>,
    /// The environment variable holding the server's API key (none set: no key sent).
    #[arg(long, value_name = "VAR", default_value = "OPENAI_API_KEY")]
    pub api_key_env: String,
    /// Seconds per attempt before a turn times out.
    #[arg(long, value_name = "S", default_value = "60")]
    pub llm_timeout: f64,
    /// Retries of a failed attempt (refused, timed out, 429, 5xx).
    #[arg(long, value_name = "N", default_value = "2")]
    pub llm_retries: u32,
    /// How the server is asked for a tool call.
    #[arg(long, value_enum, default_value_t = StyleName::ToolCalls)]
    pub llm_style: StyleName,
    /// The SmolLM2 GGUF file (default: the cache directory's, where `heroic model fetch`
    /// puts it).
    #[arg(long, value_name = "FILE")]
    pub model_path: Option<PathBuf>,
    /// How a turn's latency maps to sim time: `measured` (its wall time; the sim runs no
    /// faster than the clock while a turn is out) or `fixed:S` (S sim seconds, the sim
    /// waits for the model: reproducible batches).
    #[arg(long, value_name = "RULE", default_value = "measured")]
    pub turn_latency: String,
    /// The most tokens one answer may have.
    #[arg(long, value_name = "N", default_value = "96")]
    pub max_tokens: u32,
    /// Who writes the cue prior with a language-model planner (the scripted planner always
    /// uses the table).
    #[arg(long, value_enum, default_value_t = CuePriorSource::Model)]
    pub cue_prior: CuePriorSource,
    /// Who answers the arrival gate's verifier in full mode: the calibrated model, or a
    /// vision model on the server of --base-url (sent the robot's own frame).
    #[arg(long, value_enum, default_value_t = VerifierName::Calibrated)]
    pub verifier: VerifierName,
    /// The vision model the server serves (with --verifier openai; default: --model).
    #[arg(long, value_name = "NAME")]
    pub verifier_model: Option<String>,
}

impl Default for PlannerArgs {
    /// The flags' defaults (as clap gives them).
    fn default() -> Self {
        Self {
            planner: PlannerName::Scripted,
            base_url: "http://127.0.0.1:8000/v1".into(),
            model: None,
            api_key_env: "OPENAI_API_KEY".into(),
            llm_timeout: 60.0,
            llm_retries: 2,
            llm_style: StyleName::ToolCalls,
            model_path: None,
            turn_latency: "measured".into(),
            max_tokens: 96,
            cue_prior: CuePriorSource::Model,
            verifier: VerifierName::Calibrated,
            verifier_model: None,
        }
    }
}

impl PlannerArgs {
    /// The planner these flags name.
    pub fn config(&self) -> Result<PlannerConfig> {
        let latency: LatencyRule = self
            .turn_latency
            .parse()
            .map_err(|e: String| anyhow::anyhow!("--turn-latency: {e}"))?;
        if self.llm_retries > 10 {
            bail!("--llm-retries {}: at most 10", self.llm_retries);
        }
        if !(self.llm_timeout.is_finite() && self.llm_timeout > 0.0 && self.llm_timeout <= 600.0) {
            bail!(
                "--llm-timeout {}: must be more than 0 and at most 600 seconds",
                self.llm_timeout
            );
        }
        if !(8..=1024).contains(&self.max_tokens) {
            bail!("--max-tokens {}: must be 8 to 1024", self.max_tokens);
        }
        let backend = match self.planner {
            PlannerName::Scripted => Backend::Scripted,
            PlannerName::Openai => {
                let Some(model) = self.model.clone() else {
                    bail!("--planner openai needs --model NAME (the model the server serves)");
                };
                Backend::Openai(self.server(model))
            }
            PlannerName::Smollm2 => Backend::Smollm2 {
                model_path: self.model_path.clone(),
            },
        };
        Ok(PlannerConfig {
            backend,
            latency,
            max_tokens: self.max_tokens,
        })
    }

    /// The verifier these flags name.
    pub fn verifier(&self) -> Result<VerifierBackend> {
        Ok(match self.verifier {
            VerifierName::Calibrated => VerifierBackend::Calibrated,
            VerifierName::Openai => {
                let Some(model) = self.verifier_model.clone().or_else(|| self.model.clone()) else {
                    bail!("--verifier openai needs --verifier-model NAME or --model NAME (a vision model the server serves)");
                };
                VerifierBackend::Openai(self.server(model))
            }
        })
    }

    /// The OpenAI-compatible server of these flags, asked for `model`.
    fn server(&self, model: String) -> OpenAiConfig {
        let mut c = OpenAiConfig::new(self.base_url.clone(), model);
        c.api_key_env = Some(self.api_key_env.clone()).filter(|v| !v.is_empty());
        c.timeout_s = self.llm_timeout;
        c.retries = self.llm_retries;
        c.style = match self.llm_style {
            StyleName::ToolCalls => RequestStyle::ToolCalls,
            StyleName::JsonSchema => RequestStyle::JsonSchema,
        };
        c
    }
}

/// The backend these flags name, opened once (for the console, whose missions share it).
pub fn open_shared(config: &PlannerConfig) -> Result<Option<SharedModel>> {
    Ok(open_backend(config)
        .context("opening the planner backend")?
        .map(SharedModel))
}

/// Attaches the live backend `model` opened from `mission`'s config (`None`: the scripted
/// planner); returns its description for the transcript.
pub fn attach_model(
    mission: &mut Mission,
    model: Option<Arc<dyn LanguageModel>>,
) -> Result<Option<String>> {
    let Some(model) = model else {
        return Ok(None);
    };
    let service = TurnService::live(model, &mission.config().planner)?;
    let described = service.describe();
    mission.attach_planner(service);
    Ok(Some(described))
}

/// Has the planner's language model write HEROIC's cue prior for `brief` into `config`
/// (`planner::cues`), unless `source` keeps the table or no model plans. A model whose
/// answer has no usable cue leaves the documented table in force: the mission goes on.
/// Returns what happened, for the transcript.
pub fn write_cue_prior(
    brief: &str,
    config: &mut MissionConfig,
    model: Option<&Arc<dyn LanguageModel>>,
    source: CuePriorSource,
) -> Result<Option<String>> {
    let Some(model) = model.filter(|_| source == CuePriorSource::Model) else {
        return Ok(None);
    };
    if config.method != Method::Heroic {
        return Ok(None);
    }
    let (parsed, _) = ScaleLaw::from_text_with(brief, &config.goal_estimates)?;
    let labels = Vocabulary::builtin()?.context;
    let info = model.info();
    Ok(Some(
        match cues::write_cue_prior(Arc::clone(model), brief, &parsed.goal.noun, &labels) {
            Ok((written, dropped)) => {
                let listed: Vec<String> = written
                    .iter()
                    .map(|c| format!("{} {:.1}", c.label, c.weight))
                    .collect();
                config.cue_prior = Some(written);
                format!(
                    "cue prior by {}/{}: {}{}",
                    info.backend,
                    info.model,
                    listed.join(", "),
                    if dropped > 0 {
                        format!(" ({dropped} items dropped)")
                    } else {
                        String::new()
                    }
                )
            }
            Err(e) => format!("{e}; the documented cue table stands"),
        },
    ))
}

/// Where `brief` names a goal the height table lacks, has the planner's language model
/// size it (`planner::goal`) and adds the estimate to `config` (recorded with the mission);
/// without a model, the table's error stands, with how to get an estimate. Returns the
/// estimate for the transcript.
pub fn size_unknown_goal(
    brief: &str,
    config: &mut MissionConfig,
    model: Option<&Arc<dyn LanguageModel>>,
) -> Result<Option<String>> {
    match ScaleLaw::from_text_with(brief, &config.goal_estimates) {
        Err(RobotError::UnknownGoal { .. }) => {}
        _ => return Ok(None),
    }
    let Some(model) = model else {
        let Err(e) = ScaleLaw::from_text(brief) else {
            return Ok(None);
        };
        bail!("{e}; or pass --planner openai|smollm2 to have a language model estimate its height");
    };
    let entry = estimate_goal(Arc::clone(model), brief)?;
    let info = model.info();
    let described = format!(
        "the height table lacks the brief's goal: {}/{} estimates \"{}\" at {:.1} m tall{}",
        info.backend,
        info.model,
        entry.noun,
        entry.height_m,
        entry
            .depth_m
            .map(|d| format!(", {d:.1} m deep"))
            .unwrap_or_default()
    );
    config.goal_estimates.push(entry);
    Ok(Some(described))
}
