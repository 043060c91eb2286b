//! `heroic`: the HEROIC mission-control command line.
//!
//! A thin shell over `heroic-engine`: every subcommand parses its arguments, calls the
//! engine and prints. Errors print as one line and exit with code 2.

mod cmd;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// HEROIC mission control: air-ground robot search missions.
#[derive(Debug, Parser)]
#[command(name = "heroic", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Generate a scene (or read one back), write it and a top-down map.
    Scene(cmd::scene::SceneArgs),
    /// Derive the scale-law parameters and the role they imply from a mission brief.
    Law(cmd::law::LawArgs),
    /// Open the operator console on a live mission.
    Gui(cmd::gui::GuiArgs),
    /// Run one mission headless and print its transcript and outcome.
    Run(cmd::run::RunArgs),
    /// Render a robot's camera frame: color.png, depth.png, ids.png.
    Render(cmd::render::RenderArgs),
    /// Measure speed and print a table.
    Bench(cmd::bench::BenchArgs),
    /// Print the detector statistics the paper states, full beside lite, per tier.
    Calibrate(cmd::calibrate::CalibrateArgs),
    /// Preview the default mission: its brief, scale law and scene.
    Preview(cmd::preview::PreviewArgs),
    /// The paired evaluation: methods and ablations over tiers and seeds, with the
    /// paper's tables and statistics (`eval merge` joins a sharded sweep).
    Eval(cmd::eval::EvalArgs),
    /// Episodes under a grid of channel faults, each under a panic catcher and a hang
    /// watchdog, its log audited: success against fault level, and panics, hung and
    /// incomplete counts.
    Soak(cmd::soak::SoakArgs),
    /// Re-run a recorded mission from its .events log, check it reproduces, and fork it.
    Replay(cmd::replay::ReplayArgs),
    /// The embedded planner's model file: fetch it, or say where it is looked for.
    Model(cmd::model::ModelArgs),
}

fn main() -> ExitCode {
    quiet_on_closed_pipe();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            let rendered = e.render().to_string();
            // clap's message up to its usage block, on one line.
            let message: Vec<&str> = rendered
                .lines()
                .map(str::trim)
                .take_while(|l| !l.is_empty() && !l.starts_with("Usage:"))
                .collect();
            let line = if message.is_empty() {
                "error: bad arguments".to_string()
            } else {
                message.join(" ")
            };
            eprintln!("{line}");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Some(Command::Scene(args)) => cmd::scene::run(&args),
        Some(Command::Law(args)) => cmd::law::run(&args),
        Some(Command::Preview(args)) => cmd::preview::run(&args),
        Some(Command::Render(args)) => cmd::render::run(&args),
        Some(Command::Run(args)) => cmd::run::run(&args),
        Some(Command::Model(args)) => cmd::model::run(&args),
        Some(Command::Bench(args)) => cmd::bench::run(&args),
        Some(Command::Calibrate(args)) => cmd::calibrate::run(&args),
        Some(Command::Gui(args)) => cmd::gui::run(&args),
        Some(Command::Eval(args)) => cmd::eval::run(&args),
        Some(Command::Soak(args)) => cmd::soak::run(&args),
        Some(Command::Replay(args)) => cmd::replay::run(&args),
        None => default_job(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

/// A reader that closes the pipe early (`heroic run | head`) ends the process quietly, as
/// it ends any Unix filter, instead of `println!` panicking on the broken pipe: SIGPIPE
/// gets back its default action, which Rust's runtime sets to "ignore". Sockets are
/// unaffected (the standard library sends with `MSG_NOSIGNAL`).
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    #[allow(unsafe_code)]
    // SAFETY: `signal` only changes this process's disposition of SIGPIPE; it is called
    // first thing in `main`, before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// `heroic` with no arguments: the console on the default disaster mission where there is
/// a display; otherwise (or if the window cannot open) the same mission headless.
fn default_job() -> anyhow::Result<()> {
    if cmd::gui::display_available() {
        match cmd::gui::run(&cmd::gui::GuiArgs::default()) {
            Ok(()) => return Ok(()),
            Err(e) => eprintln!(
                "note: {}; running the mission headless instead",
                one_line(&e)
            ),
        }
    } else {
        eprintln!("note: no display; running the mission headless (the console needs a display)");
    }
    cmd::run::default_mission()
}

/// An error and its causes on one line.
fn one_line(e: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in e.chain() {
        let s = cause.to_string().replace('\n', " ");
        if !parts.iter().any(|p| p.contains(&s)) {
            parts.push(s);
        }
    }
    parts.join(": ")
}
