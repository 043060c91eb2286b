//! `heroic bench llm`: the embedded planner's turn latency and tokens per second on this
//! machine, on the prompts a real lite mission's agents send (captured from the mission's
//! first turns, then answered by SmolLM2 one after another).

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::{bail, Result};
use clap::Args;
use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::planner::{Backend, LatencyRule, PlannerConfig, TurnService};
use heroic_engine::scene::{Scene, Tier};
use heroic_llm::smollm2::SmolLm2;
use heroic_llm::{ChatRequest, Completion, LanguageModel, ModelInfo, Reply};

/// Arguments of `heroic bench llm`.
#[derive(Debug, Args)]
pub struct LlmBench {
    /// Turns to time.
    #[arg(long, default_value = "6")]
    pub turns: usize,
    /// The SmolLM2 GGUF file (default: the cache directory's).
    #[arg(long, value_name = "FILE")]
    pub model_path: Option<PathBuf>,
    /// The most tokens one answer may have (as `--max-tokens` of `heroic run`).
    #[arg(long, default_value = "96")]
    pub max_tokens: u32,
}

/// Keeps every request a mission's agents send, answering each with a thought.
struct Capture(Mutex<Vec<ChatRequest>>);

impl LanguageModel for Capture {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            backend: "capture".into(),
            model: "bench".into(),
        }
    }

    fn complete<'a>(&'a self, request: &'a ChatRequest) -> Reply<'a> {
        if let Ok(mut kept) = self.0.lock() {
            kept.push(request.clone());
        }
        Box::pin(async {
            Ok(Completion {
                text: r#"{"tool": "strategize", "args": {"text": "keep sweeping"}}"#.into(),
                prompt_tokens: 0,
                completion_tokens: 0,
            })
        })
    }
}

/// The requests of the first `n` turns of a lite disaster mission (both robots).
fn real_prompts(n: usize, max_tokens: u32) -> Result<Vec<ChatRequest>> {
    let planner = PlannerConfig {
        backend: Backend::Smollm2 { model_path: None },
        latency: LatencyRule::Fixed { seconds: 0.0 },
        max_tokens,
    };
    let config = MissionConfig {
        budget_s: 900.0,
        planner: planner.clone(),
        ..MissionConfig::default()
    };
    let mut mission = Mission::new(
        Scene::generate(Tier::Disaster, 1)?,
        config,
        Mode::Lite,
        None,
    )?;
    let capture = Arc::new(Capture(Mutex::new(Vec::new())));
    mission.attach_planner(TurnService::live(capture.clone(), &planner)?);
    let mut events = Vec::new();
    while !mission.done() && capture.0.lock().map_or(0, |k| k.len()) < n {
        mission.step(&mut events)?;
    }
    let kept = capture.0.lock().map(|k| k.clone()).unwrap_or_default();
    Ok(kept.into_iter().take(n).collect())
}

/// Runs `heroic bench llm`.
pub fn run(args: &LlmBench) -> Result<()> {
    if args.turns == 0 {
        bail!("--turns must be at least 1");
    }
    let path = args
        .model_path
        .clone()
        .unwrap_or_else(heroic_llm::smollm2::model_path);
    let loading = Instant::now();
    let model = SmolLm2::load(&path)?;
    let load_s = loading.elapsed().as_secs_f64();
    let requests = real_prompts(args.turns, args.max_tokens)?;
    println!(
        "SmolLM2-135M-Instruct (Q4_1 file, Q8_0 in memory) on {} ({} CPU threads available): load {load_s:.2} s",
        std::env::consts::ARCH,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!(
        "{:>4} {:>7} {:>7} {:>9} {:>9} {:>10} {:>10}  answer",
        "turn", "prompt", "answer", "prompt s", "answer s", "prompt t/s", "answer t/s"
    );
    let (mut wall, mut sampled, mut answer_s) = (0.0, 0usize, 0.0);
    for (k, request) in requests.iter().enumerate() {
        let started = Instant::now();
        let (completion, stats) = model.complete_with_stats(request)?;
        let turn_s = started.elapsed().as_secs_f64();
        wall += turn_s;
        sampled += stats.sampled_tokens;
        answer_s += stats.answer_secs;
        let rate = |n: usize, s: f64| if s > 0.0 { n as f64 / s } else { 0.0 };
        println!(
            "{:>4} {:>7} {:>7} {:>9.2} {:>9.2} {:>10.1} {:>10.1}  {}",
            k + 1,
            stats.prompt_tokens,
            stats.answer_tokens(),
            stats.prompt_secs,
            stats.answer_secs,
            rate(stats.prompt_tokens, stats.prompt_secs),
            rate(stats.sampled_tokens, stats.answer_secs),
            completion.text.chars().take(70).collect::<String>()
        );
    }
    let n = requests.len().max(1) as f64;
    println!(
        "mean turn latency {:.2} s over {} turns; {:.1} model-chosen answer tokens/s (grammar-forced tokens are not counted)",
        wall / n,
        requests.len(),
        if answer_s > 0.0 { sampled as f64 / answer_s } else { 0.0 }
    );
    Ok(())
}
