//! Runs a [`SoakPlan`]: worker threads take episodes from one queue; each episode runs
//! under `catch_unwind` (a panic is counted, with its message, and the sweep goes on), and
//! a watchdog on the calling thread marks an episode still running after the plan's hang
//! limit as hung and starts a fresh worker in place of the stuck one, so one hung episode
//! cannot stall the sweep. Each finished episode's log is audited
//! ([`crate::mission::audit`]). Records come back in the plan's job order, whatever the
//! thread count; an episode is a pure function of its (tier, seed, level).

use crate::error::panic_text;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use super::record::{SoakRecord, Status};
use super::{SoakJob, SoakPlan};
use crate::mission::{audit_saved, Mission, MissionConfig, Mode};
use crate::perception::Gpu;
use crate::scene::Scene;

/// What the workers share: the plan, the queue's head and each worker's current job.
struct Shared {
    plan: SoakPlan,
    jobs: Vec<SoakJob>,
    next: AtomicUsize,
    /// Per worker slot: the job it runs and since when.
    running: Mutex<Vec<Option<(usize, Instant)>>>,
    gpu: Option<Gpu>,
    /// What runs one episode ([`episode`]; tests hand in one that panics or hangs).
    run: EpisodeFn,
}

/// Runs one episode of a plan to its record.
type EpisodeFn = fn(&SoakPlan, SoakJob, Option<&Gpu>) -> SoakRecord;

/// Runs one episode to its record (an error from the mission is an incomplete record).
fn episode(plan: &SoakPlan, job: SoakJob, gpu: Option<&Gpu>) -> SoakRecord {
    let level = &plan.levels[job.level];
    let id = (job.tier, job.seed, level.name.as_str(), plan.method);
    let clock = Instant::now();
    let config = MissionConfig {
        method: plan.method,
        channel: level.channel.clone(),
        ..MissionConfig::default()
    };
    let run = Scene::generate(job.tier, job.seed)
        .and_then(|scene| Mission::new(scene, config, plan.mode, gpu))
        .and_then(|mut mission| {
            let (outcome, events) = mission.run()?;
            let problems: Vec<String> = audit_saved(&events, mission.deliveries())
                .iter()
                .map(ToString::to_string)
                .collect();
            let (delivered, lost) = (mission.deliveries().len(), mission.deliveries_lost());
            Ok(SoakRecord::finished(
                id, &outcome, &events, delivered, lost, problems,
            ))
        });
    let mut record = run.unwrap_or_else(|e| {
        SoakRecord::failed(
            id.0,
            id.1,
            id.2,
            id.3,
            Status::Incomplete(vec![e.to_string()]),
        )
    });
    record.wall_s = clock.elapsed().as_secs_f64();
    record
}

/// One worker in slot `slot`: takes jobs until none are left.
fn work(shared: &Shared, slot: usize, done: &mpsc::Sender<(usize, SoakRecord)>) {
    loop {
        let index = shared.next.fetch_add(1, Ordering::Relaxed);
        let Some(&job) = shared.jobs.get(index) else {
            return;
        };
        set_running(shared, slot, Some((index, Instant::now())));
        let plan = &shared.plan;
        let record = catch_unwind(AssertUnwindSafe(|| {
            (shared.run)(plan, job, shared.gpu.as_ref())
        }))
        .unwrap_or_else(|payload| {
            let level = plan.levels[job.level].name.as_str();
            let status = Status::Panicked(panic_text(payload.as_ref()));
            SoakRecord::failed(job.tier, job.seed, level, plan.method, status)
        });
        set_running(shared, slot, None);
        if done.send((index, record)).is_err() {
            return;
        }
    }
}

fn set_running(shared: &Shared, slot: usize, value: Option<(usize, Instant)>) {
    let mut running = shared
        .running
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    if let Some(s) = running.get_mut(slot) {
        *s = value;
    }
}

fn spawn_worker(shared: &Arc<Shared>, done: &mpsc::Sender<(usize, SoakRecord)>) {
    let slot = {
        let mut running = shared
            .running
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        running.push(None);
        running.len() - 1
    };
    let (shared, done) = (Arc::clone(shared), done.clone());
    // A worker that cannot start leaves its jobs to the others.
    let _ = std::thread::Builder::new()
        .name(format!("heroic-soak-{slot}"))
        .spawn(move || work(&shared, slot, &done));
}

/// Runs `plan` on `workers` threads (full mode: one, on `gpu`), calling `progress` with
/// each record as it ends (hung ones included); returns every record in job order.
pub fn run_soak(
    plan: &SoakPlan,
    workers: usize,
    gpu: Option<Gpu>,
    progress: &mut dyn FnMut(&SoakRecord),
) -> Vec<SoakRecord> {
    run_with(plan, workers, gpu, progress, episode)
}

/// [`run_soak`] with `run` running each episode.
fn run_with(
    plan: &SoakPlan,
    workers: usize,
    gpu: Option<Gpu>,
    progress: &mut dyn FnMut(&SoakRecord),
    run: EpisodeFn,
) -> Vec<SoakRecord> {
    let jobs = plan.jobs();
    let total = jobs.len();
    let workers = if plan.mode == Mode::Full {
        1
    } else {
        workers.max(1)
    };
    let shared = Arc::new(Shared {
        plan: plan.clone(),
        jobs,
        next: AtomicUsize::new(0),
        running: Mutex::new(Vec::new()),
        gpu,
        run,
    });
    let (done_tx, done_rx) = mpsc::channel();
    for _ in 0..workers.min(total) {
        spawn_worker(&shared, &done_tx);
    }
    let mut records: Vec<Option<SoakRecord>> = vec![None; total];
    let mut finished = 0;
    let hang_after = Duration::from_secs_f64(plan.hang_after_s.max(0.001));
    while finished < total {
        if let Ok((index, record)) = done_rx.recv_timeout(Duration::from_millis(200)) {
            // A hung episode that ends after all stays hung.
            if records[index].is_none() {
                progress(&record);
                records[index] = Some(record);
                finished += 1;
            }
        }
        for index in overdue(&shared, hang_after) {
            if records[index].is_none() {
                let job = shared.jobs[index];
                let level = plan.levels[job.level].name.as_str();
                let record =
                    SoakRecord::failed(job.tier, job.seed, level, plan.method, Status::Hung);
                progress(&record);
                records[index] = Some(record);
                finished += 1;
                // The stuck worker keeps its thread; a fresh one takes the rest.
                spawn_worker(&shared, &done_tx);
            }
        }
    }
    records.into_iter().flatten().collect()
}

/// Jobs running longer than `limit`, their slots cleared (each is reported once).
fn overdue(shared: &Shared, limit: Duration) -> Vec<usize> {
    let mut running = shared
        .running
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    let mut late = Vec::new();
    for slot in running.iter_mut() {
        if let Some((index, since)) = *slot {
            if since.elapsed() > limit {
                late.push(index);
                *slot = None;
            }
        }
    }
    late
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::Method;
    use crate::eval::soak::FaultLevel;
    use crate::scene::Tier;

    fn plan(seeds: u64, hang_after_s: f64) -> SoakPlan {
        SoakPlan {
            tiers: vec![Tier::Forest],
            seeds: 0..seeds,
            levels: FaultLevel::grid().into_iter().take(2).collect(),
            method: Method::Heroic,
            mode: Mode::Lite,
            hang_after_s,
        }
    }

    /// Seed 1's episodes panic, seed 2's never end; the rest run. The sweep finishes with
    /// each counted as what it was, and the hung ones do not hold up the rest.
    #[test]
    fn panics_and_hangs_are_counted_and_the_sweep_goes_on() {
        fn flaky(plan: &SoakPlan, job: SoakJob, _: Option<&Gpu>) -> SoakRecord {
            match job.seed {
                1 => panic!("a component failed"),
                2 => loop {
                    std::thread::sleep(Duration::from_millis(50));
                },
                _ => {
                    let level = plan.levels[job.level].name.as_str();
                    SoakRecord::failed(job.tier, job.seed, level, plan.method, Status::Complete)
                }
            }
        }
        let plan = plan(5, 0.5);
        let mut seen = 0;
        let records = run_with(&plan, 2, None, &mut |_| seen += 1, flaky);
        assert_eq!((records.len(), seen), (10, 10));
        for r in &records {
            let want = match r.seed {
                1 => matches!(&r.status, Status::Panicked(m) if m.contains("component failed")),
                2 => r.status == Status::Hung,
                _ => r.status == Status::Complete,
            };
            assert!(want, "seed {}: {:?}", r.seed, r.status);
        }
        let order: Vec<(u64, String)> = records.iter().map(|r| (r.seed, r.level.clone())).collect();
        let jobs: Vec<(u64, String)> = plan
            .jobs()
            .iter()
            .map(|j| (j.seed, plan.levels[j.level].name.clone()))
            .collect();
        assert_eq!(order, jobs, "records in job order");
    }

    /// Real episodes: complete logs, and the same records on one thread or two.
    #[test]
    fn real_episodes_are_complete_and_independent_of_the_thread_count() {
        let mut short = plan(2, 600.0);
        for level in &mut short.levels {
            level.channel.drop_prob = level.channel.drop_prob.max(0.3);
        }
        let strip = |mut r: SoakRecord| {
            r.wall_s = 0.0;
            r
        };
        let one: Vec<SoakRecord> = run_soak(&short, 1, None, &mut |_| {})
            .into_iter()
            .map(strip)
            .collect();
        let two: Vec<SoakRecord> = run_soak(&short, 2, None, &mut |_| {})
            .into_iter()
            .map(strip)
            .collect();
        assert_eq!(one, two);
        assert!(one.iter().all(|r| r.status == Status::Complete), "{one:?}");
        assert!(one.iter().all(|r| r.lost > 0 && r.delivered > 0));
    }
}
