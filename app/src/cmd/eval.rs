//! `heroic eval`: the paper's paired evaluation (Sec. "Evaluation Protocol"): tiers x
//! seeds x methods and HEROIC's ablations, episodes in parallel into `DIR/episodes.jsonl`
//! (resumed where an interrupted run stopped), then the tables, statistics and plots;
//! `heroic eval merge` joins the directories of a sharded sweep. The work is
//! [`heroic_engine::eval::campaign`]'s; this file parses, reports progress and prints.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};

use super::progress::Progress;
use heroic_engine::agent::{Ablation, Method};
use heroic_engine::eval::campaign::{
    self, parse_seeds, run_plan, Condition, EpisodeKey, EpisodeRecord, EpisodeStore, Plan,
    Provenance, Shard,
};
use heroic_engine::mission::{MissionFile, Mode};
use heroic_engine::render::Gpu;
use heroic_engine::scene::Tier;

/// Arguments of `heroic eval`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct EvalArgs {
    /// `merge`: join sharded sweeps.
    #[command(subcommand)]
    pub merge: Option<EvalWhat>,
    /// A mission file (TOML, docs/MISSION.md): its tier, method, ablations, mode and
    /// faults (the seeds are this command's); flags given as well override it.
    #[arg(long, value_name = "FILE")]
    pub mission: Option<PathBuf>,
    /// Tiers, comma separated, or "all" (the six) or "paper" (standard, forest, disaster;
    /// the default, unless a mission file names a tier).
    #[arg(long)]
    pub tiers: Option<String>,
    /// Methods, comma separated, or "all" (the default, unless a mission file names one).
    #[arg(long)]
    pub methods: Option<String>,
    /// HEROIC's ablations, comma separated, "all" or "none" (the default, unless a
    /// mission file names some).
    #[arg(long)]
    pub ablations: Option<String>,
    /// Seeds of every tier, half-open "a..b" (0..300 is 300 seeds), or one seed.
    #[arg(long, default_value = "0..10")]
    pub seeds: String,
    /// Full mode: rendered frames and the rendered-frame detector (one episode at a time).
    #[arg(long, conflicts_with = "lite")]
    pub full: bool,
    /// Lite mode (the default; overrides a mission file's `mode = "full"`).
    #[arg(long)]
    pub lite: bool,
    /// Worker threads for lite episodes (default: every core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// This machine's share of the sweep, "k/N" (k from 0 to N-1).
    #[arg(long)]
    pub shard: Option<String>,
    /// The output directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Channel faults, the same for every episode.
    #[command(flatten)]
    pub faults: super::faults::FaultArgs,
}

/// `heroic eval merge`.
#[derive(Debug, Subcommand)]
pub enum EvalWhat {
    /// Join the directories of a sharded sweep into one, with its tables.
    Merge(MergeArgs),
}

/// Arguments of `heroic eval merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The merged directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// The commit this binary was built from (app/build.rs).
const COMMIT: &str = env!("HEROIC_GIT_COMMIT");

/// Conditions in table order: the methods in [`Method::ALL`]'s order, then HEROIC's
/// ablations in the paper's (the same order for one run and for merged shards).
fn table_order(conditions: &mut [Condition]) {
    let method = |m: Method| Method::ALL.iter().position(|x| *x == m);
    conditions.sort_by_key(|c| (c.ablation.is_some(), method(c.method), c.ablation));
}

/// Refuses to add to `dir` episodes of another mode or another build than those already
/// in it (a resumed sweep must be one sweep).
fn check_resumable(
    dir: &std::path::Path,
    done: &[&EpisodeRecord],
    mode: &str,
    config: &str,
) -> Result<()> {
    if let Some(r) = done.iter().find(|r| r.mode != mode) {
        bail!(
            "{}: holds {} mode episodes ({} seed {} ...); this run is {mode} mode: use another --out",
            dir.display(),
            r.mode,
            r.tier,
            r.seed
        );
    }
    let runs = std::fs::read_to_string(dir.join("provenance.json")).unwrap_or_default();
    let runs: Vec<Provenance> = serde_json::from_str(&runs).unwrap_or_default();
    let channel_of = |config: &str| {
        config
            .split_once("; channel ")
            .map_or("default".to_string(), |(_, c)| {
                c.split("; ").next().unwrap_or(c).to_string()
            })
    };
    if let Some(p) = runs
        .iter()
        .find(|p| channel_of(&p.config) != channel_of(config))
    {
        if !done.is_empty() {
            bail!(
                "{}: its episodes ran on channel \"{}\", this run's is \"{}\": use another --out",
                dir.display(),
                channel_of(&p.config),
                channel_of(config)
            );
        }
    }
    if let Some(p) = runs
        .iter()
        .find(|p| p.commit != COMMIT && p.commit != "unknown" && COMMIT != "unknown")
    {
        if !done.is_empty() {
            bail!(
                "{}: its episodes were run at commit {}, this build is {COMMIT}: use another --out",
                dir.display(),
                p.commit
            );
        }
    }
    Ok(())
}

/// Parses a comma-separated list, "all" giving `all`.
fn list<T: Copy>(
    text: &str,
    all: &[T],
    parse: impl Fn(&str) -> Result<T, String>,
) -> Result<Vec<T>> {
    if text.trim() == "all" {
        return Ok(all.to_vec());
    }
    text.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| parse(s.trim()).map_err(anyhow::Error::msg))
        .collect()
}

/// The plan the arguments name.
fn plan(args: &EvalArgs, file: Option<&MissionFile>) -> Result<Plan> {
    let tiers = match (
        args.tiers.as_deref().map(str::trim),
        file.and_then(|f| f.tier),
    ) {
        (None, Some(tier)) => vec![tier],
        (None | Some("paper"), _) => heroic_engine::eval::PAPER_TIERS.to_vec(),
        (Some(t), _) => list(t, &Tier::ALL, |s| {
            s.parse::<Tier>().map_err(|e| e.to_string())
        })?,
    };
    let methods = match (&args.methods, file.and_then(|f| f.method)) {
        (None, Some(method)) => vec![method],
        (text, _) => list(text.as_deref().unwrap_or("all"), &Method::ALL, |s| {
            s.parse::<Method>()
        })?,
    };
    let ablations = match (args.ablations.as_deref().map(str::trim), file) {
        (None, Some(f)) => f.ablations.clone(),
        (None | Some("none"), _) => Vec::new(),
        (Some(a), _) => list(a, &Ablation::ALL, |s| s.parse::<Ablation>())?,
    };
    if tiers.is_empty() || methods.is_empty() && ablations.is_empty() {
        bail!("nothing to run: give at least one tier and one method or ablation");
    }
    let mut conditions: Vec<Condition> = methods.into_iter().map(Condition::method).collect();
    if !ablations.is_empty() && !conditions.contains(&Condition::method(Method::Heroic)) {
        // The ablation block is paired against HEROIC: run it too.
        conditions.insert(0, Condition::method(Method::Heroic));
    }
    conditions.extend(ablations.into_iter().map(Condition::ablated));
    table_order(&mut conditions);
    conditions.dedup();
    Ok(Plan {
        tiers,
        seeds: parse_seeds(&args.seeds)?,
        conditions,
        mode: if full(args, file) {
            Mode::Full
        } else {
            Mode::Lite
        },
        shard: match &args.shard {
            Some(s) => Shard::parse(s)?,
            None => Shard::ALL,
        },
        channel: {
            let mut channel = heroic_engine::protocol::ChannelConfig::default();
            if let Some(f) = file {
                f.faults.apply(&mut channel);
            }
            args.faults.apply(&mut channel)?;
            channel
        },
    })
}

/// Full mode: the flag, or the mission file's mode.
fn full(args: &EvalArgs, file: Option<&MissionFile>) -> bool {
    args.full
        || !args.lite
            && file.and_then(|f| f.mode) == Some(heroic_engine::mission::file::ModeName::Full)
}

/// The plan in one line, for the provenance.
fn describe(plan: &Plan) -> String {
    let tiers: Vec<&str> = plan.tiers.iter().map(|t| t.name()).collect();
    let conditions: Vec<String> = plan.conditions.iter().map(Condition::label).collect();
    format!(
        "tiers {}; seeds {}..{}; conditions {}; {} mode; shard {}/{}",
        tiers.join(","),
        plan.seeds.start,
        plan.seeds.end,
        conditions.join(","),
        if plan.mode == Mode::Full {
            "full"
        } else {
            "lite"
        },
        plan.shard.index,
        plan.shard.count
    ) + &format!("; channel {}", channel_label(&plan.channel))
}

/// The channel in one phrase: "default", or its faults.
pub fn channel_label(c: &heroic_engine::protocol::ChannelConfig) -> String {
    if !c.is_impaired() {
        return "default".into();
    }
    let mut parts = vec![
        format!("drop {}", c.drop_prob),
        format!("delay {} s", c.latency_s),
        format!("jitter {} s", c.jitter_s),
        format!("duplicate {}", c.duplicate_prob),
        format!("reorder {}", c.reorder_prob),
    ];
    for o in &c.outages {
        parts.push(format!("outage {}:{}-{}", o.robot.name(), o.from_s, o.to_s));
    }
    parts.join(", ")
}

/// Runs `heroic eval`.
pub fn run(args: &EvalArgs) -> Result<()> {
    if let Some(EvalWhat::Merge(m)) = &args.merge {
        return merge(m);
    }
    let Some(out) = &args.out else {
        bail!("give --out DIR (where the episodes and tables go)");
    };
    let file = super::mission_file(args.mission.as_deref())?;
    let file = file.as_ref();
    let plan = plan(args, file)?;
    let (store, done) = EpisodeStore::open(out)?;
    let mode = if plan.mode == Mode::Full {
        "full"
    } else {
        "lite"
    };
    let mut config = describe(&plan);
    if let Some(f) = file {
        config.push_str(&format!("; mission file {}", f.path.display()));
    }
    check_resumable(out, &done.values().collect::<Vec<_>>(), mode, &config)?;
    let episodes = plan.episodes();
    let pending: BTreeSet<EpisodeKey> = episodes
        .iter()
        .filter(|k| !done.get(k).is_some_and(|r| r.acted))
        .copied()
        .collect();
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let here = Provenance::here(COMMIT, command, config);
    let provenance = campaign::record_provenance(out, here)?;
    eprintln!(
        "{} episodes in the plan, {} already in {}, {} to run",
        episodes.len(),
        episodes.len() - pending.len(),
        store.path().display(),
        pending.len()
    );
    let gpu = if plan.mode == Mode::Full {
        Some(Gpu::headless().context("full mode needs a GPU (or Mesa lavapipe)")?)
    } else {
        None
    };
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let progress = Progress::new(pending.len());
    let clock = Instant::now();
    let sink = |record: EpisodeRecord| {
        store.append(&record)?;
        progress.tick();
        Ok(())
    };
    run_plan(&plan, &pending, jobs, gpu.as_ref(), &sink)?;
    progress.finish();
    let wall_s = clock.elapsed().as_secs_f64();
    let records: Vec<EpisodeRecord> = campaign::read_records(store.path())?
        .into_values()
        .filter(|r| episodes.contains(&r.key()))
        .collect();
    let summary = campaign::write_outputs(
        out,
        &records,
        &plan.tiers,
        &plan.conditions,
        &provenance,
        plan.mode == Mode::Full,
    )?;
    println!(
        "{}",
        campaign::output::tables_markdown(&summary, &provenance, plan.mode == Mode::Full)
    );
    println!(
        "ran {} episodes in {wall_s:.1} s on {jobs} thread(s); wrote {}",
        pending.len(),
        out.display()
    );
    Ok(())
}

/// Runs `heroic eval merge`: every record of the shards (an episode in two shards must
/// agree, else the merge fails naming it), written with the tables into `--out`.
fn merge(args: &MergeArgs) -> Result<()> {
    let mut all = std::collections::BTreeMap::<EpisodeKey, EpisodeRecord>::new();
    let mut provenance = Vec::new();
    for dir in &args.dirs {
        let path = dir.join(campaign::EPISODES_FILE);
        if !path.exists() {
            bail!(
                "{}: no {} (not an eval directory)",
                dir.display(),
                campaign::EPISODES_FILE
            );
        }
        for (key, record) in campaign::read_records(&path)? {
            if let Some(old) = all.get(&key) {
                if old.log_hash != record.log_hash || old.success != record.success {
                    bail!(
                        "{}: episode {key:?} differs from another shard's",
                        dir.display()
                    );
                }
            }
            all.insert(key, record);
        }
        if let Ok(text) = std::fs::read_to_string(dir.join("provenance.json")) {
            let p: Vec<Provenance> = serde_json::from_str(&text)
                .with_context(|| format!("{}: provenance.json", dir.display()))?;
            provenance.extend(p);
        }
    }
    let (store, _) = EpisodeStore::open(&args.out)?;
    if store.path().metadata().is_ok_and(|m| m.len() > 0) {
        bail!(
            "{}: already holds episodes; merge into an empty directory",
            args.out.display()
        );
    }
    for record in all.values() {
        store.append(record)?;
    }
    let records: Vec<EpisodeRecord> = all.into_values().collect();
    let mut tiers: Vec<Tier> = records.iter().map(|r| r.tier).collect();
    tiers.sort();
    tiers.dedup();
    let mut conditions: Vec<Condition> = records.iter().map(|r| r.key().condition).collect();
    table_order(&mut conditions);
    conditions.dedup();
    let full = records.iter().any(|r| r.mode == "full");
    if full && records.iter().any(|r| r.mode != "full") {
        bail!("the shards mix lite and full mode episodes: merge each mode on its own");
    }
    let mut commits: Vec<&str> = provenance
        .iter()
        .map(|p| p.commit.as_str())
        .filter(|c| *c != "unknown")
        .collect();
    commits.sort();
    commits.dedup();
    if commits.len() > 1 {
        bail!(
            "the shards were run by different builds ({}): merge runs of one commit",
            commits.join(", ")
        );
    }
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let config = format!("merge of {} shard(s)", args.dirs.len());
    provenance.push(Provenance::here(COMMIT, command, config));
    let provenance = {
        let mut merged = Vec::new();
        for p in provenance {
            merged = campaign::record_provenance(&args.out, p)?;
        }
        merged
    };
    let summary =
        campaign::write_outputs(&args.out, &records, &tiers, &conditions, &provenance, full)?;
    println!(
        "{}",
        campaign::output::tables_markdown(&summary, &provenance, full)
    );
    println!(
        "merged {} episodes into {}",
        summary.episodes,
        args.out.display()
    );
    Ok(())
}
