//! `heroic run`: one mission, headless, with the message transcript as it happens and the
//! outcome (success, T*, final distances, and the team's own claim: declared, false
//! [MISSION COMPLETE] messages, identified); `--json` for machines (docs/OUTCOME.md).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use heroic_engine::agent::{Ablation, Ablations, Method};
use heroic_engine::mission::file::ModeName;
use heroic_engine::mission::{log_hash, Mission, MissionConfig, Mode, Outcome};
use heroic_engine::perception::vlm::VerifierBackend;
use heroic_engine::planner::open_backend;
use heroic_engine::protocol::ChannelConfig;
use heroic_engine::scale_law::ScaleLaw;
use heroic_engine::scene::Tier;

use super::faults::FaultArgs;
use super::planner::PlannerArgs;
use super::record::RecordArgs;
use super::{mission_file, SceneSource};

fn parse_method(s: &str) -> Result<Method, String> {
    s.parse()
}

fn parse_ablation(s: &str) -> Result<Ablation, String> {
    s.parse()
}

/// Arguments of `heroic run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scene.
    #[command(flatten)]
    pub source: SceneSource,
    /// A mission file (TOML, docs/MISSION.md); flags given as well override it.
    #[arg(long, value_name = "FILE")]
    pub mission: Option<PathBuf>,
    /// Lite mode: the analytic detector, no rendering.
    #[arg(long, conflicts_with = "full")]
    pub lite: bool,
    /// Full mode (the default, unless a mission file says lite).
    #[arg(long)]
    pub full: bool,
    /// Method: heroic, vlfm, frontier, lawnmower, random, semgraph (default heroic).
    #[arg(long, value_parser = parse_method)]
    pub method: Option<Method>,
    /// A HEROIC ablation (may repeat): no_commit_gate, no_ray_belief, no_scale_altitude,
    /// no_air_role_switch.
    #[arg(long = "ablation", value_parser = parse_ablation, value_name = "NAME")]
    pub ablations: Vec<Ablation>,
    /// Print one JSON object (outcome, event-log hash, events) instead of the transcript.
    #[arg(long)]
    pub json: bool,
    /// Print only the outcome.
    #[arg(long)]
    pub quiet: bool,
    /// An operator message to send at a given time: "T:TEXT" (may repeat); "T!:TEXT" is
    /// urgent (it pre-empts the reflex's target); "T:to UGV: TEXT" addresses one robot.
    #[arg(long = "say", value_name = "T:TEXT")]
    pub say: Vec<String>,
    /// The planner.
    #[command(flatten)]
    pub planner: PlannerArgs,
    /// Channel faults.
    #[command(flatten)]
    pub faults: FaultArgs,
    /// Recordings.
    #[command(flatten)]
    pub record: RecordArgs,
    /// Write each robot's raw frames (colour, depth in mm and m, ids, pose) under DIR
    /// (full mode).
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,
    /// With --frames: every this many sim seconds (default 1: every reflex tick).
    #[arg(long, value_name = "S", default_value = "1", requires = "frames")]
    pub frames_every: f32,
}

/// Runs `heroic run`.
pub fn run(args: &RunArgs) -> Result<()> {
    let file = mission_file(args.mission.as_deref())?;
    let file = file.as_ref();
    let scene = args.source.scene_or(file)?;
    let mut said: Vec<(f32, String)> = file
        .map(|f| f.say.iter().map(|s| (s.t_s, s.text.clone())).collect())
        .unwrap_or_default();
    said.extend(parse_said(&args.say)?);
    let lite = args.lite || !args.full && file.and_then(|f| f.mode) == Some(ModeName::Lite);
    let mode = if lite { Mode::Lite } else { Mode::Full };
    let method = args
        .method
        .or(file.and_then(|f| f.method))
        .unwrap_or(Method::Heroic);
    let ablations = if args.ablations.is_empty() {
        file.map(|f| f.ablations.clone()).unwrap_or_default()
    } else {
        args.ablations.clone()
    };
    let mut channel = ChannelConfig::default();
    if let Some(f) = file {
        f.faults.apply(&mut channel);
    }
    args.faults.apply(&mut channel)?;
    let mut config = MissionConfig {
        method,
        ablations: ablations
            .iter()
            .fold(Ablations::NONE, |set, a| set.with(*a)),
        channel,
        planner: args.planner.config()?,
        verifier: args.planner.verifier()?,
        budget_s: file
            .and_then(|f| f.budget_s)
            .unwrap_or(MissionConfig::default().budget_s),
        ..MissionConfig::default()
    };
    let tier = scene.tier;
    let seed = scene.seed;
    let brief = scene.mission.clone();
    args.record.validate()?;
    if lite && !config.verifier.is_calibrated() {
        bail!("--verifier openai needs full mode's rendered frames (drop --lite)");
    }
    let model = open_backend(&config.planner).context("opening the planner backend")?;
    let estimate = super::planner::size_unknown_goal(&brief, &mut config, model.as_ref())?;
    let cues = super::planner::write_cue_prior(
        &brief,
        &mut config,
        model.as_ref(),
        args.planner.cue_prior,
    )?;
    let mut mission = Mission::new(scene, config, mode, None)?;
    let planner = super::planner::attach_model(&mut mission, model)?;
    let verifier_stats = match mission.config().verifier.open()? {
        Some((verifiers, stats)) => {
            mission.attach_verifiers(verifiers)?;
            Some(stats)
        }
        None => None,
    };
    let frames = args
        .frames
        .as_ref()
        .map(|dir| super::record::open_frames(dir, args.frames_every, &mission))
        .transpose()?;
    let mut sinks = args.record.open(&mission)?;
    if let Some(frames) = frames {
        sinks.push(frames);
    }
    let live = !args.json && !args.quiet;
    if !live {
        // Not in a transcript: a cue prior the model could not write still says why.
        if let Some(note) = cues.as_ref().filter(|n| n.contains("table stands")) {
            eprintln!("{note}");
        }
    }
    let mode_name = if lite { "lite" } else { "full" };
    let file_path = file.map(|f| f.path.display().to_string());
    if live {
        if let Some(path) = &file_path {
            println!("mission file: {path}");
        }
        println!("{tier} seed {seed}, {method} ({mode_name}): \"{brief}\"");
        for said in estimate.iter().chain(&cues) {
            println!("{said}");
        }
        print_law(mission.agents()[0].law());
        if let VerifierBackend::Openai(c) = &mission.config().verifier {
            println!(
                "verifier: {} at {} (the robots' own frames)",
                c.model, c.base_url
            );
        }
        if let Some(p) = &planner {
            println!("planner: {p}\n");
        }
    }
    let mut events = Vec::new();
    let mut printed = 0;
    while !mission.done() {
        while let Some(k) = said.iter().position(|(t, _)| *t <= mission.t_s()) {
            let (_, text) = said.remove(k);
            mission.send_operator(&text, &mut events);
        }
        let stepped = mission.step(&mut events);
        sinks.record(&mission, &events);
        if let Err(e) = stepped {
            // The mission's own error is the one to report; a recording's goes to stderr.
            sinks.finish(&mission, &events);
            if let Err(r) = report_sinks(&mut sinks) {
                eprintln!("{r}");
            }
            return Err(e.into());
        }
        if live {
            for e in &events[printed..] {
                if let Some(line) = e.transcript_line() {
                    println!("{line}");
                }
            }
            printed = events.len();
        }
    }
    sinks.finish(&mission, &events);
    if let Some(stats) = verifier_stats.filter(|s| s.failed() > 0) {
        // A failed call is "unsure": the run went on, but the operator should know.
        eprintln!(
            "verifier: {} of {} calls to the vision model failed, each answered unsure{} (last: {})",
            stats.failed(),
            stats.calls(),
            if stats.gave_up() {
                "; it stopped asking after 3 in a row, the rest unsure"
            } else {
                ""
            },
            stats.last_error().unwrap_or_default()
        );
    }
    let recorded = sinks.paths();
    let outcome = mission.outcome().cloned();
    let hash = log_hash(&events);
    if args.json {
        let out = serde_json::json!({
            "tier": tier,
            "seed": seed,
            "method": method,
            "ablations": ablations,
            "mode": mode_name,
            "mission_file": file_path,
            "outcome": outcome,
            "event_log_hash": format!("{hash:016x}"),
            "events": events,
        });
        println!("{}", serde_json::to_string(&out)?);
        return report_sinks(&mut sinks);
    }
    if let Some(o) = outcome {
        print_outcome(&o, hash);
        for path in &recorded {
            println!("recorded {}", path.display());
        }
        if args.quiet {
            if let Some(path) = &file_path {
                println!("mission file: {path}");
            }
        }
    }
    report_sinks(&mut sinks)
}

/// The recording sinks' failures, as an error after the mission has finished (the other
/// sinks and the transcript are complete).
pub(super) fn report_sinks(sinks: &mut heroic_engine::record::Recorders) -> Result<()> {
    let failures = sinks.take_failures();
    if failures.is_empty() {
        return Ok(());
    }
    bail!("recording failed: {}", failures.join("; "))
}

/// The transcript's closing lines: co-arrival success, then the team's own claim.
fn print_outcome(o: &Outcome, hash: u64) {
    println!(
        "\n{}: T* = {}, final distances UAV {:.1} m, UGV {:.1} m; victims found {:?}; event log {hash:016x}",
        if o.success { "SUCCESS" } else { "FAILURE" },
        o.t_star_s.map_or("-".to_string(), |t| format!("{t:.1} s")),
        o.uav_distance_m,
        o.ugv_distance_m,
        o.victims_found
    );
    let yes = |b: bool| if b { "yes" } else { "no" };
    println!(
        "claim: declared {}; false declarations {} of {} [MISSION COMPLETE] messages; identified {}",
        yes(o.declared),
        o.false_declarations,
        o.mission_complete_messages,
        yes(o.identified)
    );
    if let Some(cause) = o.failure_cause {
        println!("failure cause: {}", cause.name());
    }
}

/// The `--say T:TEXT` messages as (sim time in seconds, text); `T!:TEXT` is urgent (its
/// text gets the [`URGENT_PREFIX`](heroic_engine::agent::turns::operator::URGENT_PREFIX)).
pub(super) fn parse_said(say: &[String]) -> Result<Vec<(f32, String)>> {
    say.iter()
        .map(|s| {
            let urgent = s
                .split_once(':')
                .is_some_and(|(t, _)| t.trim_end().ends_with('!'));
            let plain = if urgent {
                s.replacen('!', "", 1)
            } else {
                s.clone()
            };
            let (t, text) = parse_timed_text("--say", &plain, "120:search the barn first")?;
            let prefix = if urgent {
                heroic_engine::agent::turns::operator::URGENT_PREFIX
            } else {
                ""
            };
            Ok((t, format!("{prefix}{text}")))
        })
        .collect()
}

/// One "T:TEXT" value of `flag` as (sim time in seconds, text); `example` shows the form.
pub(super) fn parse_timed_text(flag: &str, s: &str, example: &str) -> Result<(f32, String)> {
    let Some((t, text)) = s.split_once(':') else {
        bail!("{flag} {s:?}: expected T:TEXT, for example {flag} \"{example}\"");
    };
    let t: f32 = t
        .trim()
        .parse()
        .ok()
        .filter(|t: &f32| t.is_finite() && *t >= 0.0)
        .ok_or_else(|| {
            anyhow::anyhow!("{flag} {s:?}: '{t}' is not a time in seconds (0 or more)")
        })?;
    Ok((t, text.to_string()))
}

/// The transcript's second line: the scale law the robots derived from the brief.
fn print_law(law: &ScaleLaw) {
    println!(
        "law: R_max {:.1} m, altitude {:.1} m, spacing {:.1} m, blind bit {}\n",
        law.r_max_m,
        law.altitude_m,
        law.sweep_spacing_m,
        u8::from(law.blind)
    );
}

/// `heroic` with no arguments: the default disaster mission, headless in the terminal (the
/// console arrives with its own issue). Full mode when a GPU adapter (or lavapipe) is
/// there, lite mode otherwise.
pub fn default_mission() -> Result<()> {
    let lite = match heroic_engine::render::Gpu::headless() {
        Ok(_) => false,
        Err(e) => {
            eprintln!("note: {e}; running in lite mode");
            true
        }
    };
    run(&RunArgs {
        source: SceneSource::generated(Tier::Disaster, 7),
        mission: None,
        lite,
        full: !lite,
        method: None,
        ablations: Vec::new(),
        json: false,
        quiet: false,
        planner: PlannerArgs::default(),
        say: Vec::new(),
        faults: FaultArgs::default(),
        record: RecordArgs::default(),
        frames: None,
        frames_every: 1.0,
    })
}
