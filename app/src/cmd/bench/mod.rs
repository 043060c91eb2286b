//! `heroic bench`: speed tables (never asserted in tests: these machines are noisy).

use std::sync::atomic::Ordering;
use std::time::Instant;

use anyhow::Result;
use clap::{Args, Subcommand};
use heroic_engine::agent::Method;
use heroic_engine::belief::Belief;
use heroic_engine::camera::Intrinsics;
use heroic_engine::mission::{log_hash, Fnv1a, Mission, MissionConfig, Mode, Site, StageTimes};
use heroic_engine::perception::{
    ClassMap, DepthNoise, Detector, LiteCatalog, LiteDetector, Observation, RenderedDetector,
    Vocabulary,
};
use heroic_engine::render::{CameraPose, Gpu, RenderConfig, Renderer};
use heroic_engine::rng::Rng;
use heroic_engine::scale_law::ScaleLaw;
use heroic_engine::scene::{Scene, Tier};
use heroic_engine::world::World;

use super::render::start_poses;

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
    Render(RenderBench),
    /// Detector milliseconds per frame and belief cell updates per second.
    Perception(PerceptionBench),
    /// Full-mode real-time factor and lite-mode episodes per second, per tier.
    Mission(MissionBench),
    /// The console's frame times at 1280x800 against an empty eframe window (needs a
    /// display: run it under `xvfb-run -s "-screen 0 1280x800x24"` on a machine without one).
    Console(ConsoleBench),
}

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

/// Arguments of `heroic bench mission`.
#[derive(Debug, Args)]
pub struct MissionBench {
    /// Lite episodes (seeds) per tier.
    #[arg(long, default_value = "20")]
    pub lite_seeds: u64,
    /// Simulated seconds of the full-mode mission per tier (0 skips full mode).
    #[arg(long, default_value = "120")]
    pub full_s: f32,
    /// Also run the paper's Lite table workload (its three tiers x every method).
    #[arg(long)]
    pub table: bool,
    /// Run only the Lite table workload (no per-tier section, no GPU).
    #[arg(long)]
    pub table_only: bool,
    /// Also hash every table episode's event log and print one digest of them all (a
    /// check that a change left every episode as it was; about 2% of the table's time).
    #[arg(long)]
    pub digest: bool,
    /// Worker threads for the lite episodes (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Arguments of `heroic bench perception`.
#[derive(Debug, Args)]
pub struct PerceptionBench {
    /// Frames timed per tier.
    #[arg(long, default_value = "60")]
    pub frames: u32,
}

/// Arguments of `heroic bench render`.
#[derive(Debug, Args)]
pub struct RenderBench {
    /// Seeds searched for each tier's densest scene.
    #[arg(long, default_value = "8")]
    pub seeds: u64,
    /// Frames timed per configuration.
    #[arg(long, default_value = "60")]
    pub frames: u32,
    /// Image width.
    #[arg(long, default_value = "640")]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value = "480")]
    pub height: u32,
}

/// Runs a benchmark.
pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.what {
        BenchWhat::Render(r) => render(r),
        BenchWhat::Perception(p) => perception(p),
        BenchWhat::Mission(m) => mission(m),
        BenchWhat::Console(c) => console(c),
    }
}

/// Frames per second of `poses` rendered together, and the triangles per submission.
fn fps(renderer: &mut Renderer, poses: &[CameraPose], frames: u32) -> Result<(f64, usize)> {
    renderer.render(poses)?;
    let start = Instant::now();
    for _ in 0..frames {
        renderer.render(poses)?;
    }
    let per_submission = start.elapsed().as_secs_f64() / f64::from(frames.max(1));
    Ok((1.0 / per_submission, renderer.stats().triangles_drawn))
}

fn render(args: &RenderBench) -> Result<()> {
    let gpu = Gpu::headless()?;
    let intrinsics = Intrinsics::PAPER.at_resolution(args.width, args.height);
    println!(
        "render benchmark: {}x{} colour + depth + ids with read-back, {} frames each, on {}",
        args.width,
        args.height,
        args.frames,
        gpu.describe()
    );
    println!("fps = camera frames per second (a two-camera submission counts two frames)\n");
    println!(
        "{:<10} {:>4} {:>6} {:>9} | {:>8} {:>8} {:>8} | {:>9} {:>8} | {:>8} {:>8}",
        "tier",
        "seed",
        "inst",
        "tris",
        "UAV fps",
        "UGV fps",
        "2cam fps",
        "UGV tris",
        "UAV tris",
        "raw fps",
        "raw tris"
    );
    for tier in Tier::ALL {
        let mut densest: Option<Scene> = None;
        for seed in 0..args.seeds.max(1) {
            let s = Scene::generate(tier, seed)?;
            let parts = |s: &Scene| s.entities.iter().map(|e| e.parts.len()).sum::<usize>();
            if densest.as_ref().is_none_or(|d| parts(&s) > parts(d)) {
                densest = Some(s);
            }
        }
        let Some(scene) = densest else { continue };
        let (uav, ugv) = start_poses(&scene)?;
        let config = RenderConfig {
            intrinsics,
            ..RenderConfig::default()
        };
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &scene, config)?;
        let (uav_fps, uav_tris) = fps(&mut renderer, &[uav], args.frames)?;
        let (ugv_fps, ugv_tris) = fps(&mut renderer, &[ugv], args.frames)?;
        let (two_fps, _) = fps(&mut renderer, &[uav, ugv], args.frames)?;
        // The same scene with no culling and no level of detail: raw lavapipe throughput
        // for the scene's full triangle count.
        let raw_config = RenderConfig {
            frustum_culling: false,
            level_of_detail: false,
            ..config
        };
        let mut raw = Renderer::new(&gpu.device, &gpu.queue, &scene, raw_config)?;
        let (raw_fps, raw_tris) = fps(&mut raw, &[ugv], args.frames)?;
        println!(
            "{:<10} {:>4} {:>6} {:>9} | {:>8.1} {:>8.1} {:>8.1} | {:>9} {:>8} | {:>8.1} {:>8}",
            tier.name(),
            scene.seed,
            renderer.stats().instances,
            renderer.scene_triangles(),
            uav_fps,
            ugv_fps,
            2.0 * two_fps,
            ugv_tris,
            uav_tris,
            raw_fps,
            raw_tris
        );
    }
    Ok(())
}

fn perception(args: &PerceptionBench) -> Result<()> {
    let gpu = Gpu::headless()?;
    let vocabulary = Vocabulary::builtin()?;
    println!(
        "perception benchmark: {} frames per tier (seed 0), UGV camera at spawn, on {}",
        args.frames,
        gpu.describe()
    );
    println!(
        "belief: negative evidence from every 2nd pixel of each axis on one core; each sampled"
    );
    println!("pixel is a pixel-to-cell update (a cell takes at most one per frame)\n");
    println!(
        "{:<10} | {:>12} {:>12} {:>12} | {:>13} {:>14}",
        "tier", "rendered ms", "lite ms", "sensing ms", "cells/frame", "M updates/s"
    );
    for tier in Tier::ALL {
        let scene = Scene::generate(tier, 0)?;
        let world = World::from_scene(&scene)?;
        let (_, law) = ScaleLaw::from_text(&scene.mission)?;
        let goal = ScaleLaw::from_text(&scene.mission)?.0.goal.noun;
        let (_, ugv) = start_poses(&scene)?;
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default())?;
        let frame = renderer.render(&[ugv])?.remove(0);
        let mut rendered = RenderedDetector::new(
            ClassMap::from_scene(&scene),
            vocabulary.clone(),
            Rng::new(0, "bench"),
        );
        let mut lite = LiteDetector::new(
            LiteCatalog::new(&scene, &vocabulary),
            vocabulary.clone(),
            Rng::new(0, "bench"),
        );
        let n = args.frames.max(1);
        let t = Instant::now();
        for _ in 0..n {
            std::hint::black_box(rendered.detect(&frame, &goal));
        }
        let rendered_ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(n);
        let t = Instant::now();
        for _ in 0..n {
            std::hint::black_box(lite.detect(&world, &ugv, &frame.intrinsics, &goal));
        }
        let lite_ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(n);
        let t = Instant::now();
        let mut depth = heroic_engine::perception::sense(&frame, &DepthNoise::default(), 0);
        for k in 1..n {
            depth = heroic_engine::perception::sense(&frame, &DepthNoise::default(), u64::from(k));
        }
        let sense_ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(n);
        let mut belief = Belief::new(scene.search_disk.centre_m, scene.search_disk.radius_m);
        let obs = Observation {
            pose: ugv,
            intrinsics: frame.intrinsics,
            detections: Vec::new(),
            depth,
        };
        let radius = law.ugv_sensing_radius_m.max(15.0);
        let t = Instant::now();
        let mut cells = 0usize;
        for k in 0..n {
            cells += belief
                .integrate(&obs, &goal, radius, k as f32)
                .negative_cells;
        }
        let secs = t.elapsed().as_secs_f64();
        // Every sampled pixel is a cell update attempt; count the pixels visited.
        let samples = f64::from(n) * f64::from(frame.width() / 2) * f64::from(frame.height() / 2);
        println!(
            "{:<10} | {:>12.2} {:>12.3} {:>12.2} | {:>13} {:>14.1}",
            tier.name(),
            rendered_ms,
            lite_ms,
            sense_ms,
            cells / n as usize,
            samples / secs / 1e6
        );
    }
    Ok(())
}

fn mission(args: &MissionBench) -> Result<()> {
    let workers = match args.threads {
        Some(0) => anyhow::bail!("--threads: 0 is not a thread count (give 1 or more)"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if args.table_only {
        println!("lite episodes run on {workers} threads, one episode per thread at a time");
        return lite_table(args.lite_seeds, workers, args.digest);
    }
    // Full mode needs an adapter; lite mode (and `--full-s 0`) none.
    let gpu = if args.full_s > 0.0 {
        Some(Gpu::headless()?)
    } else {
        None
    };
    let full = match &gpu {
        Some(gpu) => format!(
            "full mode {} s simulated per tier (renderer + rendered detector on {})",
            args.full_s,
            gpu.describe()
        ),
        None => "full mode skipped (--full-s 0)".to_string(),
    };
    println!(
        "mission benchmark: {full}; lite mode {} episodes per tier (each to success or the budget)\n",
        args.lite_seeds
    );
    println!("lite episodes run on {workers} threads, one episode per thread at a time\n");
    println!(
        "{:<10} | {:>14} | {:>14} {:>12} | {:>28}",
        "tier", "full RTF (x)", "lite ep/s", "lite success", "lite ms/ep: setup phys sense agent"
    );
    let mut total_lite = 0.0;
    for tier in Tier::ALL {
        let config = MissionConfig {
            budget_s: args.full_s,
            ..MissionConfig::default()
        };
        let rtf = if let Some(gpu) = &gpu {
            let mut full = Mission::new(Scene::generate(tier, 0)?, config, Mode::Full, Some(gpu))?;
            let t = Instant::now();
            let mut events = Vec::new();
            while !full.done() {
                full.step(&mut events)?;
            }
            format!("{:.1}", f64::from(full.t_s()) / t.elapsed().as_secs_f64())
        } else {
            "skipped".to_string()
        };
        let t = Instant::now();
        let (outcomes, times) = lite_episodes(tier, Method::Heroic, args.lite_seeds, workers)?;
        let wins = outcomes.iter().filter(|s| **s).count();
        let secs = t.elapsed().as_secs_f64();
        let eps = args.lite_seeds as f64 / secs;
        total_lite += secs;
        let ms = |s: f64| 1e3 * s / args.lite_seeds.max(1) as f64;
        println!(
            "{:<10} | {:>14} | {:>14.1} {:>9}/{} | {:>10.1} {:>5.1} {:>5.1} {:>5.1}",
            tier.name(),
            rtf,
            eps,
            wins,
            args.lite_seeds,
            ms(times.setup_s),
            ms(times.physics_s),
            ms(times.sensing_s),
            ms(times.agents_s),
        );
    }
    println!(
        "\nlite, HEROIC: {:.1} episodes/s over the six tiers",
        (6 * args.lite_seeds) as f64 / total_lite,
    );
    if args.table {
        lite_table(args.lite_seeds, workers, args.digest)?;
    }
    Ok(())
}

/// The paper's Lite table workload: its three shared tiers x every method, `seeds` paired
/// episodes per cell, and the time 300 per cell (4,500 in all) would take at that rate. It
/// runs as the table would: one queue of (tier, seed) sites over `workers` threads, each
/// site's world built once and every method run on it (the pairing). With `digest`, also
/// one hash of every episode's event log.
fn lite_table(seeds: u64, workers: usize, digest: bool) -> Result<()> {
    const TIERS: [Tier; 3] = [Tier::Standard, Tier::Forest, Tier::Disaster];
    let methods = Method::ALL;
    println!(
        "\nthe Lite table's workload: {} x {} methods, {seeds} seeds per cell\n",
        TIERS.map(|t| t.name()).join(", "),
        methods.len()
    );
    let sites: Vec<(usize, u64)> = (0..TIERS.len())
        .flat_map(|t| (0..seeds).map(move |seed| (t, seed)))
        .collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let runs = std::sync::Mutex::new(Vec::<Result<Run>>::new());
    let (site_s, started) = (std::sync::Mutex::new(0.0f64), Instant::now());
    std::thread::scope(|scope| {
        for _ in 0..workers.max(1) {
            scope.spawn(|| {
                while let Some(&(t, seed)) = sites.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let clock = Instant::now();
                    let site = Scene::generate(TIERS[t], seed).and_then(Site::new);
                    *lock(&site_s) += clock.elapsed().as_secs_f64();
                    let site = match site {
                        Ok(site) => site,
                        Err(e) => {
                            lock(&runs).push(Err(e.into()));
                            continue;
                        }
                    };
                    for (m, method) in methods.iter().enumerate() {
                        let config = MissionConfig {
                            method: *method,
                            ..MissionConfig::default()
                        };
                        let clock = Instant::now();
                        let run = Mission::on_site(site.clone(), config, Mode::Lite, None)
                            .and_then(|mut mission| {
                                let (outcome, events) = mission.run()?;
                                let thread_s = clock.elapsed().as_secs_f64();
                                Ok(Run {
                                    tier: t,
                                    seed,
                                    method: m,
                                    success: outcome.success,
                                    thread_s,
                                    times: *mission.times(),
                                    log_hash: if digest { log_hash(&events) } else { 0 },
                                })
                            })
                            .map_err(Into::into);
                        lock(&runs).push(run);
                    }
                }
            });
        }
    });
    let wall_s = started.elapsed().as_secs_f64();
    let mut runs = runs
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .into_iter()
        .collect::<Result<Vec<Run>>>()?;
    runs.sort_by_key(|r| (r.tier, r.seed, r.method));
    println!(
        "{:<10} {:<10} | {:>9} {:>8} | {:>28}",
        "tier", "method", "ms/ep", "success", "ms/ep: setup phys sense agent"
    );
    for (t, tier) in TIERS.iter().enumerate() {
        for (m, method) in methods.iter().enumerate() {
            let cell: Vec<&Run> = runs
                .iter()
                .filter(|r| r.tier == t && r.method == m)
                .collect();
            let mut times = StageTimes::default();
            for r in &cell {
                times += r.times;
            }
            let ms = |s: f64| 1e3 * s / cell.len().max(1) as f64;
            println!(
                "{:<10} {:<10} | {:>9.1} {:>5}/{} | {:>13.1} {:>5.1} {:>5.1} {:>5.1}",
                tier.name(),
                method.name(),
                ms(cell.iter().map(|r| r.thread_s).sum()),
                cell.iter().filter(|r| r.success).count(),
                seeds,
                ms(times.setup_s),
                ms(times.physics_s),
                ms(times.sensing_s),
                ms(times.agents_s),
            );
        }
    }
    let episodes = runs.len();
    let rate = episodes as f64 / wall_s;
    println!(
        "\nms/ep: one thread's time per episode; sites (scene and world, one per tier and seed, shared by the methods): {:.1} ms each",
        1e3 * *lock(&site_s) / sites.len().max(1) as f64
    );
    println!(
        "{episodes} episodes in {wall_s:.1} s, {rate:.1} episodes/s on {workers} threads: the paper's Lite table (3 tiers x 5 methods x 300 seeds = 4,500 episodes) would take {:.0} s at this rate (goal: 60 s)",
        4500.0 / rate
    );
    if digest {
        println!(
            "event logs: digest {:016x} (FNV-1a over every episode's log hash, in tier, seed, method order: the same for any thread count)",
            table_digest(runs.iter().map(|r| r.log_hash))
        );
    }
    Ok(())
}

/// One Lite-table episode.
struct Run {
    tier: usize,
    seed: u64,
    method: usize,
    success: bool,
    /// One thread's seconds on it.
    thread_s: f64,
    times: StageTimes,
    /// Its event log's hash (0 without `--digest`).
    log_hash: u64,
}

/// One hash of many event-log hashes, in the order given (FNV-1a over their bytes).
fn table_digest(hashes: impl Iterator<Item = u64>) -> u64 {
    let mut h = Fnv1a::default();
    for hash in hashes {
        h.write(&hash.to_le_bytes());
    }
    h.finish()
}

/// A mutex's contents, poisoned or not (a panicking worker loses only its own episode).
fn lock<T>(m: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Runs lite episodes of seeds `0..seeds` on `workers` threads; returns each seed's
/// success, in seed order (an episode is a pure function of its inputs, so the thread
/// count changes the time, not the results).
fn lite_episodes(
    tier: Tier,
    method: Method,
    seeds: u64,
    workers: usize,
) -> Result<(Vec<bool>, StageTimes)> {
    let config = MissionConfig {
        method,
        ..MissionConfig::default()
    };
    let next = std::sync::atomic::AtomicU64::new(0);
    let results = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..workers.max(1) {
            scope.spawn(|| loop {
                let seed = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if seed >= seeds {
                    break;
                }
                let outcome = Scene::generate(tier, seed)
                    .and_then(|scene| Mission::new(scene, config, Mode::Lite, None))
                    .and_then(|mut m| m.run().map(|(o, _)| (o.success, *m.times())));
                results
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner)
                    .push((seed, outcome));
            });
        }
    });
    let mut results = results
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    results.sort_by_key(|(seed, _)| *seed);
    let mut times = StageTimes::default();
    let mut wins = Vec::with_capacity(results.len());
    for (_, r) in results {
        let (success, t) = r?;
        times += t;
        wins.push(success);
    }
    Ok((wins, times))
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

fn console(args: &ConsoleBench) -> Result<()> {
    if !super::gui::display_available() {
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
