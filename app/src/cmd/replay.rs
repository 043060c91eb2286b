//! `heroic replay FILE.events`: re-runs a recorded mission from its own event log (scene,
//! mode, settings, every operator input at the step it arrived after) and checks that it
//! reproduces the recorded events, outcome and event-log hash; `--fork T:TEXT` also runs
//! the what-if branch with one more operator message at T and prints both outcomes and
//! where they part; `--record` writes the replay as a recording (an .rrd of a lite
//! mission recorded as .events only, say); `--gui` opens it in the console.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use heroic_engine::mission::{log_hash, Event, Outcome};
use heroic_engine::replay::{first_divergence, fork_inputs, EventsLog, ForkPlan, Replay};

use super::record::RecordArgs;

/// Arguments of `heroic replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The mission's event log (.events, written by `--record`).
    pub events: PathBuf,
    /// A what-if branch: one more operator message at sim time T, "T:TEXT".
    #[arg(long, value_name = "T:TEXT")]
    pub fork: Option<String>,
    /// Open the replay (and the fork) in the console, with a timeline to scrub.
    #[arg(long)]
    pub gui: bool,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Recordings of the replay.
    #[command(flatten)]
    pub record: RecordArgs,
}

/// Runs `heroic replay`.
pub fn run(args: &ReplayArgs) -> Result<()> {
    let log = EventsLog::read(&args.events)?;
    let plan = args
        .fork
        .as_deref()
        .map(|f| fork_plan(f, log.header.config.dt_s))
        .transpose()?;
    if args.gui {
        if args.record.connect.is_some() {
            bail!("--connect is not available with --gui (record with --record)");
        }
        return super::gui::open_replay(log, plan, args.record.record.clone());
    }
    let h = &log.header;
    if !args.json {
        println!(
            "{}: {} seed {}, {} ({}), {} operator input(s), {} events{}",
            args.events.display(),
            h.scene.tier,
            h.scene.seed,
            h.config.method,
            mode_name(h.mode),
            log.inputs.len(),
            log.events.len(),
            if log.end.is_some() {
                ""
            } else {
                "; no end line (the run was cut off): checking the events it has"
            }
        );
    }
    let (outcome, events) = replay(&log, &args.record, args.json)?;
    let check = Check::of(&log, &events);
    let fork = plan
        .map(|plan| -> Result<_> {
            let inputs = fork_inputs(&log.inputs, &plan);
            let (outcome, events) =
                Replay::new(h.scene.clone(), h.config.clone(), h.mode, inputs, None)?
                    .with_answers(log.answers.clone())
                    .with_verdicts(&log.events)?
                    .run()?;
            Ok((plan, outcome, events))
        })
        .transpose()?;
    if args.json {
        let fork_json = fork.as_ref().map(|(plan, o, e)| {
            serde_json::json!({
                "at_s": plan.after_step as f32 * h.config.dt_s,
                "text": plan.text,
                "outcome": o,
                "event_log_hash": format!("{:016x}", log_hash(e)),
                "diverges_at_s": first_divergence(&events, e).map(|d| d.t_s),
            })
        });
        let out = serde_json::json!({
            "events_file": args.events,
            "reproduced": check.reproduced,
            "recorded_hash": format!("{:016x}", log.hash()),
            "replayed_hash": format!("{:016x}", log_hash(&events)),
            "outcome": outcome,
            "fork": fork_json,
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        print_check(&check, &outcome, &events);
        if let Some((plan, o, e)) = &fork {
            print_fork(plan, h.config.dt_s, &outcome, o, &events, e);
        }
    }
    if !check.reproduced {
        bail!(
            "the replay did not reproduce the recording ({})",
            check.detail
        );
    }
    Ok(())
}

fn mode_name(mode: heroic_engine::mission::Mode) -> &'static str {
    match mode {
        heroic_engine::mission::Mode::Full => "full",
        heroic_engine::mission::Mode::Lite => "lite",
    }
}

/// The replay, recorded to `record`'s sinks.
fn replay(log: &EventsLog, record: &RecordArgs, json: bool) -> Result<(Outcome, Vec<Event>)> {
    let mut replay = Replay::of_log(log, None)?;
    let mut sinks = record.open(replay.mission())?;
    let mut events = Vec::new();
    while !replay.done() {
        let stepped = replay.step(&mut events);
        sinks.record(replay.mission(), &events);
        if let Err(e) = stepped {
            sinks.finish(replay.mission(), &events);
            return Err(e.into());
        }
    }
    sinks.finish(replay.mission(), &events);
    for path in sinks.paths() {
        // With --json, stdout holds the one JSON object only.
        if json {
            eprintln!("recorded {}", path.display());
        } else {
            println!("recorded {}", path.display());
        }
    }
    super::run::report_sinks(&mut sinks)?;
    let outcome = replay
        .mission()
        .outcome()
        .cloned()
        .context("the replay ended without an outcome")?;
    Ok((outcome, events))
}

/// Whether the replay matched the recording.
struct Check {
    reproduced: bool,
    detail: String,
}

impl Check {
    fn of(log: &EventsLog, events: &[Event]) -> Self {
        let recorded = &log.events;
        let prefix = &events[..recorded.len().min(events.len())];
        if let Some(d) = first_divergence(recorded, prefix) {
            return Self {
                reproduced: false,
                detail: format!(
                    "event {} at {:.1} s differs: recorded {:?}, replayed {:?}",
                    d.index,
                    d.t_s,
                    recorded.get(d.index).map(ToString::to_string),
                    prefix.get(d.index).map(ToString::to_string)
                ),
            };
        }
        match &log.end {
            Some(end) if end.event_log_hash != format!("{:016x}", log_hash(events)) => Self {
                reproduced: false,
                detail: format!(
                    "event-log hash {} recorded, {:016x} replayed",
                    end.event_log_hash,
                    log_hash(events)
                ),
            },
            Some(_) => Self {
                reproduced: true,
                detail: "every event, the outcome and the event-log hash".into(),
            },
            None => Self {
                reproduced: true,
                detail: format!("the {} events the cut-off recording has", recorded.len()),
            },
        }
    }
}

fn print_check(check: &Check, outcome: &Outcome, events: &[Event]) {
    println!(
        "replay: {} ({}); {}, T* {}; event log {:016x}",
        if check.reproduced {
            "reproduced"
        } else {
            "DIVERGED"
        },
        check.detail,
        if outcome.success {
            "SUCCESS"
        } else {
            "FAILURE"
        },
        outcome
            .t_star_s
            .map_or("-".to_string(), |t| format!("{t:.1} s")),
        log_hash(events)
    );
}

fn print_fork(
    plan: &ForkPlan,
    dt_s: f32,
    base: &Outcome,
    fork: &Outcome,
    base_events: &[Event],
    fork_events: &[Event],
) {
    let at = plan.after_step as f32 * dt_s;
    let shown = |o: &Outcome| {
        format!(
            "{} (T* {}, UGV {:.1} m from the victim)",
            if o.success { "SUCCESS" } else { "FAILURE" },
            o.t_star_s.map_or("-".to_string(), |t| format!("{t:.1} s")),
            o.ugv_distance_m
        )
    };
    println!("fork at {at:.1} s: operator says \"{}\"", plan.text);
    println!("  recorded branch: {}", shown(base));
    println!("  fork branch:     {}", shown(fork));
    match first_divergence(base_events, fork_events) {
        Some(d) => println!(
            "  the branches share {} events and part at {:.1} s",
            d.index, d.t_s
        ),
        None => println!("  the branches are the same log"),
    }
}

/// "T:TEXT" as a fork plan, T rounded to a step.
fn fork_plan(s: &str, dt_s: f32) -> Result<ForkPlan> {
    let (t, text) = super::run::parse_timed_text("--fork", s, "300:search the church first")?;
    if text.trim().is_empty() {
        bail!("--fork {s:?}: no text after the time");
    }
    Ok(ForkPlan {
        after_step: (t / dt_s).round() as u64,
        text,
    })
}
