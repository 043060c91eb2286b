//! `heroic bench`: speed tables (never asserted in tests: these machines are noisy). One
//! file per benchmark; each parses its arguments, calls the engine and prints.

mod agreement;
mod console;
mod eval;
mod llm;
mod memory;
mod mission;
mod perception;
mod record;
mod render;

use anyhow::Result;
use clap::{Args, Subcommand};

use heroic_engine::mission::start_poses;

/// Arguments of `heroic bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// What to measure.
    #[command(subcommand)]
    pub what: BenchWhat,
}

/// Benchmarks.
#[derive(Debug, Subcommand)]
pub enum BenchWhat {
    /// Frames per second with read-back, per tier's densest seed, one and two cameras.
    Render(render::RenderBench),
    /// Detector milliseconds per frame and belief cell updates per second.
    Perception(perception::PerceptionBench),
    /// Full-mode real-time factor and lite-mode episodes per second, per tier.
    Mission(mission::MissionBench),
    /// HEROIC's success in lite and in full mode on the same seeds, per tier.
    Agreement(agreement::AgreementBench),
    /// Wall time of the paper's Lite table and its ablation block as `heroic eval` runs them.
    Eval(eval::EvalBench),
    /// The console's frame times at 1280x800 against an empty eframe window (needs a
    /// display: run it under `xvfb-run -s "-screen 0 1280x800x24"` on a machine without one).
    Console(console::ConsoleBench),
    /// The console's resident memory over a long run (an hour at 50x by default), a new
    /// mission whenever one ends, each log audited (needs a display, as `console`).
    Memory(memory::MemoryBench),
    /// What recording (.rrd, .mcap, .events) at the default rates costs a mission, lite
    /// and full, against the same missions unrecorded.
    Record(record::RecordBench),
    /// The embedded planner's (SmolLM2) turn latency and tokens per second, on the prompts
    /// of a real lite mission.
    Llm(llm::LlmBench),
}

/// Runs a benchmark.
pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.what {
        BenchWhat::Render(r) => render::run(r),
        BenchWhat::Perception(p) => perception::run(p),
        BenchWhat::Mission(m) => mission::run(m),
        BenchWhat::Agreement(a) => agreement::run(a),
        BenchWhat::Eval(e) => eval::run(e),
        BenchWhat::Console(c) => console::run(c),
        BenchWhat::Memory(m) => memory::run(m),
        BenchWhat::Record(r) => record::run(r),
        BenchWhat::Llm(l) => llm::run(l),
    }
}
