//! Runs a [`Plan`]'s pending episodes: one queue of (tier, seed) sites over the workers,
//! each site's scene and world built once and every pending condition run on it (the
//! pairing), each finished episode handed to the sink as it ends. A run whose agents never
//! acted (no robot ever sent a message: the heartbeat alone is one every 8 s) or that
//! failed with an error is run again, [`RERUNS`] times, then handed on marked as such
//! (`acted: false`, with the error): never scored, and the sweep goes on.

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

/// Whether the agents acted: a robot sent a message (each agent's tick sends its
/// [POSITION] heartbeat every 8 s; an episode whose agents never ticked sent none).
pub fn acted(events: &[Event]) -> bool {
    use crate::protocol::Sender;
    events.iter().any(|e| {
        matches!(
            e,
            Event::Message {
                from: Sender::Uav | Sender::Ugv,
                ..
            }
        )
    })
}

/// Runs one episode on `site`: its record, or why it failed.
fn try_episode(
    site: &std::sync::Arc<Site>,
    key: EpisodeKey,
    plan: &Plan,
    gpu: Option<&Gpu>,
) -> Result<EpisodeRecord> {
    let (mode, channel) = (plan.mode, &plan.channel);
    let config = MissionConfig {
        method: key.condition.method,
        ablations: key
            .condition
            .ablation
            .map_or(Default::default(), crate::agent::Ablations::one),
        channel: channel.clone(),
        ..MissionConfig::default()
    };
    let clock = Instant::now();
    let mut mission = Mission::on_site(site.clone(), config, mode, gpu)?;
    let (outcome, events) = mission.run()?;
    let mut record = EpisodeRecord::new(key, mode, &outcome, log_hash(&events), acted(&events));
    record.wall_s = clock.elapsed().as_secs_f64();
    Ok(record)
}

/// Runs one episode, again up to [`RERUNS`] times while its agents never acted or it
/// failed; the last try's record (an error kept as a record that is never scored).
fn episode(
    site: &std::sync::Arc<Site>,
    key: EpisodeKey,
    plan: &Plan,
    gpu: Option<&Gpu>,
) -> EpisodeRecord {
    let (mut tries, mode) = (0, plan.mode);
    loop {
        let record = try_episode(site, key, plan, gpu)
            .unwrap_or_else(|e| EpisodeRecord::not_run(key, mode, &e.to_string()));
        if record.acted || tries >= RERUNS {
            return record;
        }
        tries += 1;
        log::warn!(
            "{key:?}: the agents never acted ({:?}); running it again",
            record.error
        );
    }
}

/// Runs every episode of `plan` in `pending` on `workers` threads (full mode: one at a
/// time on `gpu`), handing each record to `sink` as it ends. A site that will not build
/// gives its episodes as records that are never scored; the first error of the sink (the
/// records cannot be kept) stops the sweep's remaining sites and is returned.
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
            let site = Scene::generate(tier, seed).and_then(Site::new);
            for condition in &plan.conditions {
                let key = EpisodeKey {
                    tier,
                    seed,
                    condition: *condition,
                };
                if !pending.contains(&key) {
                    continue;
                }
                let record = match &site {
                    Ok(site) => episode(site, key, plan, gpu),
                    Err(e) => EpisodeRecord::not_run(key, plan.mode, &e.to_string()),
                };
                sink(record)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{Sender, Tag};

    /// Only a robot's own message shows its agent acted; the engine's per-tick events and
    /// the operator's messages do not.
    #[test]
    fn acting_is_a_robot_speaking() {
        let tick = Event::Detections {
            t_s: 1.0,
            robot: Sender::Ugv,
            goal: 0,
            other: 3,
        };
        let operator = Event::Message {
            t_s: 2.0,
            from: Sender::Operator,
            tag: None,
            text: "search the barn".into(),
        };
        assert!(!acted(&[tick.clone(), operator.clone()]));
        let heartbeat = Event::Message {
            t_s: 8.0,
            from: Sender::Uav,
            tag: Some(Tag::Position),
            text: "[POSITION] (1.0, 2.0)".into(),
        };
        assert!(acted(&[tick, operator, heartbeat]));
    }

    /// An episode on a site that will not run is kept as a record that is never scored,
    /// with its error, and the sweep goes on.
    #[test]
    fn an_episode_that_cannot_run_is_recorded_not_scored() {
        use crate::agent::{Ablation, Method};
        use crate::eval::campaign::{Condition, Plan, Shard};
        use std::sync::Mutex;
        let plan = Plan {
            tiers: vec![Tier::Forest],
            seeds: 0..1,
            // A baseline with an ablation is refused by the mission runner.
            conditions: vec![
                Condition {
                    method: Method::Random,
                    ablation: Some(Ablation::NoRayBelief),
                },
                Condition::method(Method::Random),
            ],
            mode: Mode::Lite,
            shard: Shard::ALL,
            channel: Default::default(),
        };
        let pending: BTreeSet<EpisodeKey> = plan.episodes().into_iter().collect();
        let got = Mutex::new(Vec::new());
        let sink = |r: EpisodeRecord| {
            got.lock()
                .map_err(|_| crate::error::EngineError::World("poisoned".into()))?
                .push(r);
            Ok(())
        };
        assert!(run_plan(&plan, &pending, 1, None, &sink).is_ok());
        let got = got.into_inner().unwrap_or_default();
        assert_eq!(got.len(), 2);
        assert!(
            !got[0].acted
                && got[0]
                    .error
                    .as_deref()
                    .is_some_and(|e| e.contains("heroic only"))
        );
        assert!(got[1].acted && got[1].error.is_none());
    }
}
