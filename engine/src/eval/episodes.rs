//! One method's lite episodes on one tier, seeds `0..n`, over worker threads (the mission
//! benchmark's per-tier rows).

use super::pool::run_queued;
use crate::agent::Method;
use crate::error::Result;
use crate::mission::{Mission, MissionConfig, Mode, StageTimes};
use crate::scene::{Scene, Tier};

/// What a run of lite episodes gave.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Episodes {
    /// Each seed's success, in seed order.
    pub successes: Vec<bool>,
    /// Wall time per stage, summed over the episodes in seed order.
    pub times: StageTimes,
}

/// Runs lite episodes of `method` on `tier`, seeds `0..seeds`, on `workers` threads; an
/// episode is a pure function of its inputs, so the thread count changes the time, not
/// the results. The first failing seed's error, if any.
pub fn lite_episodes(tier: Tier, method: Method, seeds: u64, workers: usize) -> Result<Episodes> {
    let config = MissionConfig {
        method,
        ..MissionConfig::default()
    };
    let seed_list: Vec<u64> = (0..seeds).collect();
    let results = run_queued(&seed_list, workers, |&seed| {
        Scene::generate(tier, seed)
            .and_then(|scene| Mission::new(scene, config.clone(), Mode::Lite, None))
            .and_then(|mut m| m.run().map(|(o, _)| (o.success, *m.times())))
    });
    let mut episodes = Episodes {
        successes: Vec::with_capacity(results.len()),
        times: StageTimes::default(),
    };
    for result in results {
        let (success, times) = result?;
        episodes.times += times;
        episodes.successes.push(success);
    }
    Ok(episodes)
}
