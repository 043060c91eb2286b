//! Runs a [`Plan`]'s pending episodes: one queue of (tier, seed) sites over the workers,
//! each site's scene and world built once and every pending condition run on it (the
//! pairing), each finished episode handed to the sink as it ends. A run whose agents never
//! acted is run again, [`RERUNS`] times, then handed on marked as such (never scored).

use std::collections::BTreeSet;
use std::time::Instant;

use crate::error::Result;
use crate::eval::pool::run_queued;
use crate::mission::{log_hash, Event, Mission, MissionConfig, Mode, Site};
use crate::perception::Gpu;
use crate::scene::{Scene, Tier};

use super::plan::Plan;
use super::record::{EpisodeKey, EpisodeRecord};

/// Times a run whose agents never acted is run again before it is given up.
pub const RERUNS: u32 = 1;

/// Whether the agents acted: both robots' detectors ran at least once (an episode that
/// died before its first reflex tick did not).
fn acted(events: &[Event]) -> bool {
    events.iter().any(|e| matches!(e, Event::Detections { .. }))
}

/// Runs one episode on `site`.
fn episode(
    site: &std::sync::Arc<Site>,
    key: EpisodeKey,
    mode: Mode,
    gpu: Option<&Gpu>,
) -> Result<EpisodeRecord> {
    let config = MissionConfig {
        method: key.condition.method,
        ablations: key
            .condition
            .ablation
            .map_or(Default::default(), crate::agent::Ablations::one),
        ..MissionConfig::default()
    };
    let mut tries = 0;
    loop {
        let clock = Instant::now();
        let mut mission = Mission::on_site(site.clone(), config, mode, gpu)?;
        let (outcome, events) = mission.run()?;
        let did = acted(&events);
        if did || tries >= RERUNS {
            let mut record = EpisodeRecord::new(key, mode, &outcome, log_hash(&events), did);
            record.wall_s = clock.elapsed().as_secs_f64();
            return Ok(record);
        }
        tries += 1;
        log::warn!("{key:?}: the agents never acted; running it again");
    }
}

/// Runs every episode of `plan` in `pending` on `workers` threads (full mode: one at a
/// time on `gpu`), handing each record to `sink` as it ends. The first error (a site that
/// would not build, an episode or the sink failing) stops the sweep's remaining sites and
/// is returned; records already handed on stay handed on.
pub fn run_plan(
    plan: &Plan,
    pending: &BTreeSet<EpisodeKey>,
    workers: usize,
    gpu: Option<&Gpu>,
    sink: &(dyn Fn(EpisodeRecord) -> Result<()> + Sync),
) -> Result<()> {
    let sites: Vec<(Tier, u64)> = plan
        .sites()
        .into_iter()
        .filter(|(tier, seed)| pending.iter().any(|k| k.tier == *tier && k.seed == *seed))
        .collect();
    let failed = std::sync::atomic::AtomicBool::new(false);
    let run_site = |&(tier, seed): &(Tier, u64)| -> Result<()> {
        if failed.load(std::sync::atomic::Ordering::Relaxed) {
            return Ok(());
        }
        let result = (|| {
            let site = Site::new(Scene::generate(tier, seed)?)?;
            for condition in &plan.conditions {
                let key = EpisodeKey {
                    tier,
                    seed,
                    condition: *condition,
                };
                if pending.contains(&key) {
                    sink(episode(&site, key, plan.mode, gpu)?)?;
                }
            }
            Ok(())
        })();
        if result.is_err() {
            failed.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        result
    };
    let workers = if plan.mode == Mode::Full { 1 } else { workers };
    run_queued(&sites, workers, run_site).into_iter().collect()
}
