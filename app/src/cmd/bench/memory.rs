//! `heroic bench memory`: the console left running for a long time (an hour by default)
//! at a high speed, starting the next mission whenever one ends (`heroic gui --cycle`), in
//! a child process whose resident memory is sampled; prints the samples, the missions that
//! ended and whether each log was complete, and the memory at the end against the memory
//! after five minutes (issue 19: within 10%).

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use anyhow::{bail, Context, Result};
use clap::Args;

use crate::cmd::gui::display_available;

/// Arguments of `heroic bench memory`.
#[derive(Debug, Args)]
pub struct MemoryBench {
    /// Wall minutes to run the console.
    #[arg(long, default_value = "60")]
    pub minutes: f32,
    /// Sim seconds per wall second.
    #[arg(long, default_value = "50")]
    pub speed: f32,
    /// Seconds between memory samples.
    #[arg(long, default_value = "30")]
    pub every: f32,
    /// The tier the missions run on (seeds from 0 up).
    #[arg(long, default_value = "disaster")]
    pub tier: String,
}

/// Runs `heroic bench memory`.
pub fn run(args: &MemoryBench) -> Result<()> {
    if !display_available() {
        bail!(
            "bench memory needs a display; without one run: xvfb-run -s \"-screen 0 1280x800x24\" heroic bench memory"
        );
    }
    if !(args.minutes.is_finite() && args.minutes > 0.0 && args.every > 0.0) {
        bail!("--minutes and --every must be positive");
    }
    let seconds = (args.minutes * 60.0).max(10.0);
    let exe = std::env::current_exe()?;
    let mut child = Command::new(exe)
        .args(["gui", "--cycle", "--tier", &args.tier, "--seed", "0"])
        .args(["--speed", &format!("{}", args.speed.clamp(1.0, 50.0))])
        .args(["--exit-after", &format!("{seconds}")])
        .args(["--memory-log", &format!("{}", args.every)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .context("cannot start the console")?;
    let stderr = child.stderr.take().context("no stderr")?;
    let missions = std::thread::spawn(move || {
        let (mut ended, mut incomplete, mut full) = (0u64, 0u64, 0u64);
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if line.contains(" ended at ") {
                ended += 1;
                incomplete += u64::from(line.contains("LOG INCOMPLETE"));
                full += u64::from(line.contains("full mode"));
                eprintln!("{line}");
            }
        }
        (ended, incomplete, full)
    });
    println!(
        "the console at {}x for {} min, sampling every {} s",
        args.speed, args.minutes, args.every
    );
    println!("{:>8} {:>10}", "wall s", "RSS MiB");
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let stdout = child.stdout.take().context("no stdout")?;
    for line in BufReader::new(stdout).lines().map_while(Result::ok) {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(&line) else {
            continue;
        };
        let (Some(t), Some(kib)) = (v["wall_s"].as_f64(), v["rss_kib"].as_f64()) else {
            continue;
        };
        // A sample in the last interval may fall in the window's shutdown, when memory
        // is being given back: it is printed, not counted.
        let closing = f64::from(seconds) - f64::from(args.every) < t;
        println!(
            "{t:>8.0} {:>10.1}{}",
            kib / 1024.0,
            if closing { "  (closing)" } else { "" }
        );
        if !closing {
            samples.push((t, kib / 1024.0));
        }
    }
    let status = child.wait()?;
    let (ended, incomplete, full) = missions.join().unwrap_or((0, 0, 0));
    if !status.success() {
        bail!("the console exited with {status}");
    }
    let at = |t: f64| samples.iter().find(|(s, _)| *s >= t).map(|(_, m)| *m);
    let (Some(five), Some(&(last_t, last))) = (at(300.0), samples.last()) else {
        bail!("too few samples: run at least five minutes");
    };
    let growth = 100.0 * (last - five) / five;
    let (low, high) = samples
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), (_, m)| {
            (lo.min(*m), hi.max(*m))
        });
    println!("RSS over the run: {low:.1} to {high:.1} MiB");
    println!(
        "missions ended: {ended} ({full} in full mode), logs incomplete: {incomplete}; RSS {five:.1} MiB at 5 min, {last:.1} MiB at {:.0} min: {growth:+.1}% (goal: within 10%)",
        last_t / 60.0,
    );
    if ended == 0 || incomplete > 0 || growth.abs() > 10.0 {
        bail!(
            "the long run missed its goal: {ended} missions ended, {incomplete} logs incomplete, memory {growth:+.1}%"
        );
    }
    Ok(())
}
