//! `heroic bench console`: the console's frame times against an empty eframe window, each
//! window in a child process.

use anyhow::Result;
use clap::Args;

use crate::cmd::gui::display_available;

/// Arguments of `heroic bench console`.
#[derive(Debug, Args)]
pub struct ConsoleBench {
    /// Wall seconds per window.
    #[arg(long, default_value = "20")]
    pub seconds: f32,
    /// The mission's speed, sim seconds per wall second.
    #[arg(long, default_value = "10")]
    pub speed: f32,
}

/// Runs one window in a child process (a process opens one event loop) and reads its
/// frame-time summary.
fn window_summary(extra: &[String]) -> Result<serde_json::Value> {
    let exe = std::env::current_exe()?;
    let out = std::process::Command::new(exe)
        .arg("gui")
        .args(extra)
        .arg("--summary-json")
        .output()?;
    if !out.status.success() {
        anyhow::bail!(
            "the window failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().unwrap_or_default();
    Ok(serde_json::from_str(line)?)
}

/// Runs `heroic bench console`.
pub fn run(args: &ConsoleBench) -> Result<()> {
    if !display_available() {
        anyhow::bail!(
            "bench console needs a display; without one run: xvfb-run -s \"-screen 0 1280x800x24\" heroic bench console"
        );
    }
    let seconds = format!("{}", args.seconds.max(3.0));
    let speed = format!("{}", args.speed.clamp(1.0, 50.0));
    println!("console frame times at 1280x800, {seconds} s per window (first 30 frames skipped)");
    println!(
        "{:<28} {:>7} {:>10} {:>10} {:>11} {:>11}",
        "window", "fps", "mean ms", "p95 ms", "ui mean ms", "ui p95 ms"
    );
    let runs: [(&str, Vec<String>); 2] = [
        (
            "empty eframe window",
            vec!["--empty".into(), "--exit-after".into(), seconds.clone()],
        ),
        (
            "console, disaster 7",
            vec![
                "--exit-after".into(),
                seconds.clone(),
                "--speed".into(),
                speed.clone(),
            ],
        ),
    ];
    for (name, extra) in runs {
        let s = window_summary(&extra)?;
        let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
        let label = if name.starts_with("console") {
            format!("{name} at {speed}x")
        } else {
            name.to_string()
        };
        println!(
            "{:<28} {:>7.1} {:>10.1} {:>10.1} {:>11.2} {:>11.2}",
            label,
            f("fps"),
            f("mean_interval_ms"),
            f("p95_interval_ms"),
            f("mean_work_ms"),
            f("p95_work_ms")
        );
    }
    println!("ui ms: the console's own UI code per frame; fps: frames presented");
    Ok(())
}
