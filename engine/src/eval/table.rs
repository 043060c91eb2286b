//! The paper's Lite table workload: tiers x seeds x methods, run as the table is: one
//! queue of (tier, seed) sites over the workers, each site's scene and world built once
//! and every method run on it (the pairing); and one digest of every episode's event log.

use std::time::Instant;

use super::pool::run_queued;
use crate::agent::Method;
use crate::error::Result;
use crate::mission::{log_hash, Fnv1a, Mission, MissionConfig, Mode, Site, StageTimes};
use crate::scene::{Scene, Tier};

/// The Lite table's three tiers (the ones the paper's baselines share).
pub const PAPER_TIERS: [Tier; 3] = [Tier::Standard, Tier::Forest, Tier::Disaster];

/// A Lite-table workload.
#[derive(Clone, Debug, PartialEq)]
pub struct LiteTable {
    /// The tiers, in table order.
    pub tiers: Vec<Tier>,
    /// Seeds `first_seed..first_seed + seeds` per tier: the paired episodes per cell.
    pub seeds: u64,
    /// The first seed (0 for the seeds tuned on; 1000 and up for held-out numbers).
    pub first_seed: u64,
    /// The methods, in table order; each runs on every site.
    pub methods: Vec<Method>,
    /// Hash every episode's event log and digest them ([`Table::digest`]; about 2% of
    /// the table's time).
    pub hash_logs: bool,
}

/// One Lite-table episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Run {
    /// Index into [`LiteTable::tiers`].
    pub tier: usize,
    /// The scene seed.
    pub seed: u64,
    /// Index into [`LiteTable::methods`].
    pub method: usize,
    /// Whether the mission succeeded.
    pub success: bool,
    /// Whether the success was declared: gate (iv) held at a true target, or a [MISSION
    /// COMPLETE] named one, by T*.
    pub declared: bool,
    /// [MISSION COMPLETE] messages naming no true target.
    pub false_declarations: u32,
    /// Every [MISSION COMPLETE] message.
    pub mission_complete_messages: u32,
    /// Whether an arrival gate passed at a true target (by T*, or by the end).
    pub identified: bool,
    /// One thread's wall seconds on it.
    pub thread_s: f64,
    /// Its wall time per stage.
    pub times: StageTimes,
    /// Its event log's hash (0 without [`LiteTable::hash_logs`]).
    pub log_hash: u64,
}

/// A finished Lite table.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Every episode, in (tier, seed, method) order.
    pub runs: Vec<Run>,
    /// [`table_digest`] of the runs' log hashes in that order, with
    /// [`LiteTable::hash_logs`]: the same for any thread count.
    pub digest: Option<u64>,
    /// Wall seconds of the whole table.
    pub wall_s: f64,
    /// Wall seconds building the sites (scene and world), summed over the sites.
    pub site_s: f64,
    /// Sites built: one per (tier, seed).
    pub sites: usize,
}

/// One (tier, method) cell of a [`Table`], summed over its seeds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cell {
    /// Episodes in the cell.
    pub episodes: usize,
    /// Of which succeeded.
    pub successes: usize,
    /// Of which succeeded with a true declaration ([`Run::declared`]).
    pub declared: usize,
    /// [MISSION COMPLETE] messages naming no true target, summed.
    pub false_declarations: u32,
    /// Every [MISSION COMPLETE] message, summed.
    pub mission_complete_messages: u32,
    /// Episodes with an arrival gate passed at a true target ([`Run::identified`]).
    pub identified: usize,
    /// One thread's wall seconds, summed.
    pub thread_s: f64,
    /// Wall time per stage, summed.
    pub times: StageTimes,
}

impl Cell {
    /// Declared successes as a share of the successes (none without a success).
    pub fn declared_share(&self) -> Option<f64> {
        (self.successes > 0).then(|| self.declared as f64 / self.successes as f64)
    }

    /// False declarations as a share of every [MISSION COMPLETE] message (none without a
    /// message).
    pub fn false_share(&self) -> Option<f64> {
        (self.mission_complete_messages > 0)
            .then(|| f64::from(self.false_declarations) / f64::from(self.mission_complete_messages))
    }
}

impl LiteTable {
    /// The digest workload: [`PAPER_TIERS`] x HEROIC, lawnmower, random, `seeds` per cell.
    pub fn paper(seeds: u64, hash_logs: bool) -> Self {
        Self {
            tiers: PAPER_TIERS.to_vec(),
            seeds,
            first_seed: 0,
            methods: vec![Method::Heroic, Method::Lawnmower, Method::Random],
            hash_logs,
        }
    }

    /// The same workload over all six tiers ([`Tier::ALL`]).
    pub fn all_tiers(seeds: u64, hash_logs: bool) -> Self {
        Self {
            tiers: Tier::ALL.to_vec(),
            ..Self::paper(seeds, hash_logs)
        }
    }

    /// Runs the table on `workers` threads (at least one); the first failing site's or
    /// episode's error, if any, in (tier, seed, method) order.
    pub fn run(&self, workers: usize) -> Result<Table> {
        let sites: Vec<(usize, Tier, u64)> = (self.tiers.iter().enumerate())
            .flat_map(|(t, tier)| {
                let seeds = self.first_seed..self.first_seed + self.seeds;
                seeds.map(move |seed| (t, *tier, seed))
            })
            .collect();
        let started = Instant::now();
        let done = run_queued(&sites, workers, |&(t, tier, seed)| {
            self.run_site(t, tier, seed)
        });
        let wall_s = started.elapsed().as_secs_f64();
        let mut site_s = 0.0;
        let mut runs = Vec::with_capacity(sites.len() * self.methods.len());
        for (built_s, site_runs) in done {
            site_s += built_s;
            for run in site_runs? {
                runs.push(run?);
            }
        }
        runs.sort_by_key(|r| (r.tier, r.seed, r.method));
        let digest = self
            .hash_logs
            .then(|| table_digest(runs.iter().map(|r| r.log_hash)));
        Ok(Table {
            runs,
            digest,
            wall_s,
            site_s,
            sites: sites.len(),
        })
    }

    /// Builds the site of `tier` (index `t`) and `seed`, then runs every method on it; the
    /// seconds the site took and each method's run (or why the site failed).
    fn run_site(&self, t: usize, tier: Tier, seed: u64) -> (f64, Result<Vec<Result<Run>>>) {
        let clock = Instant::now();
        let site = Scene::generate(tier, seed).and_then(Site::new);
        let built_s = clock.elapsed().as_secs_f64();
        let site = match site {
            Ok(site) => site,
            Err(e) => return (built_s, Err(e)),
        };
        let runs = self
            .methods
            .iter()
            .enumerate()
            .map(|(m, method)| -> Result<Run> {
                let config = MissionConfig {
                    method: *method,
                    ..MissionConfig::default()
                };
                let clock = Instant::now();
                let mut mission = Mission::on_site(site.clone(), config, Mode::Lite, None)?;
                let (outcome, events) = mission.run()?;
                let thread_s = clock.elapsed().as_secs_f64();
                Ok(Run {
                    tier: t,
                    seed,
                    method: m,
                    success: outcome.success,
                    declared: outcome.declared,
                    false_declarations: outcome.false_declarations,
                    mission_complete_messages: outcome.mission_complete_messages,
                    identified: outcome.identified,
                    thread_s,
                    times: *mission.times(),
                    log_hash: if self.hash_logs { log_hash(&events) } else { 0 },
                })
            });
        (built_s, Ok(runs.collect()))
    }
}

impl Table {
    /// The cell of tier index `tier` and method index `method`.
    pub fn cell(&self, tier: usize, method: usize) -> Cell {
        let mut cell = Cell::default();
        for r in self
            .runs
            .iter()
            .filter(|r| r.tier == tier && r.method == method)
        {
            cell.episodes += 1;
            cell.successes += usize::from(r.success);
            cell.declared += usize::from(r.declared);
            cell.false_declarations += r.false_declarations;
            cell.mission_complete_messages += r.mission_complete_messages;
            cell.identified += usize::from(r.identified);
            cell.thread_s += r.thread_s;
            cell.times += r.times;
        }
        cell
    }

    /// Mean wall seconds to build one site.
    pub fn mean_site_s(&self) -> f64 {
        self.site_s / self.sites.max(1) as f64
    }
}

/// One hash of many event-log hashes, in the order given (FNV-1a over their bytes).
pub fn table_digest(hashes: impl Iterator<Item = u64>) -> u64 {
    let mut h = Fnv1a::default();
    for hash in hashes {
        h.write(&hash.to_le_bytes());
    }
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_digest_depends_on_every_hash_and_their_order() {
        let a = table_digest([1u64, 2, 3].into_iter());
        assert_eq!(a, table_digest([1u64, 2, 3].into_iter()));
        assert_ne!(a, table_digest([3u64, 2, 1].into_iter()));
        assert_ne!(a, table_digest([1u64, 2].into_iter()));
        assert_eq!(table_digest(std::iter::empty()), Fnv1a::default().finish());
    }

    /// The table's runs and digest are the same on one thread and on three.
    #[test]
    fn the_table_does_not_depend_on_the_thread_count() {
        let workload = LiteTable {
            tiers: vec![Tier::Standard, Tier::Disaster],
            seeds: 2,
            first_seed: 1000,
            methods: vec![Method::Heroic, Method::Random],
            hash_logs: true,
        };
        let one = workload.run(1).unwrap();
        let three = workload.run(3).unwrap();
        assert_eq!(one.runs.len(), 8);
        assert_eq!(one.sites, 4);
        assert!(one.digest.is_some());
        assert_eq!(one.digest, three.digest);
        let key = |t: &Table| -> Vec<_> {
            t.runs
                .iter()
                .map(|r| (r.tier, r.seed, r.method, r.success, r.log_hash))
                .collect()
        };
        assert_eq!(key(&one), key(&three));
        let cell = one.cell(1, 0);
        assert_eq!(cell.episodes, 2);
        assert!(cell.successes <= 2);
        assert!(cell.declared <= cell.successes);
        assert!(cell.false_declarations <= cell.mission_complete_messages);
    }

    /// A cell sums its runs' claims, and its shares are of the successes and of the
    /// [MISSION COMPLETE] messages.
    #[test]
    fn a_cell_sums_the_claims_of_its_runs() {
        let run = |seed, success, declared, false_declarations, messages, identified| Run {
            tier: 0,
            seed,
            method: 0,
            success,
            declared,
            false_declarations,
            mission_complete_messages: messages,
            identified,
            thread_s: 0.0,
            times: StageTimes::default(),
            log_hash: 0,
        };
        let table = Table {
            runs: vec![
                run(0, true, true, 1, 3, true),
                run(1, true, false, 0, 0, false),
                run(2, false, false, 2, 2, true),
                run(3, true, false, 1, 1, false),
            ],
            digest: None,
            wall_s: 0.0,
            site_s: 0.0,
            sites: 4,
        };
        let cell = table.cell(0, 0);
        assert_eq!((cell.successes, cell.declared, cell.identified), (3, 1, 2));
        assert_eq!(
            (cell.false_declarations, cell.mission_complete_messages),
            (4, 6)
        );
        assert_eq!(cell.declared_share(), Some(1.0 / 3.0));
        assert_eq!(cell.false_share(), Some(4.0 / 6.0));
        assert_eq!(Cell::default().declared_share(), None);
        assert_eq!(Cell::default().false_share(), None);
    }
}
