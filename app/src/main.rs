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
    /// Run one mission headless and print its transcript and outcome.
    Run(cmd::run::RunArgs),
    /// Render a robot's camera frame: color.png, depth.png, ids.png.
    Render(cmd::render::RenderArgs),
    /// Measure speed and print a table.
    Bench(cmd::bench::BenchArgs),
    /// Preview the default mission: its brief, scale law and scene.
    Preview(cmd::preview::PreviewArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            let rendered = e.render().to_string();
            let first = rendered.lines().next().unwrap_or("error: bad arguments");
            eprintln!("{first}");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Some(Command::Scene(args)) => cmd::scene::run(&args),
        Some(Command::Law(args)) => cmd::law::run(&args),
        Some(Command::Preview(args)) => cmd::preview::run(&args),
        Some(Command::Render(args)) => cmd::render::run(&args),
        Some(Command::Run(args)) => cmd::run::run(&args),
        Some(Command::Bench(args)) => cmd::bench::run(&args),
        None => cmd::run::default_mission(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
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
