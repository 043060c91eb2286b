//! Where an evaluation's numbers came from: the commit, the command, the plan and the
//! machine. Every output of `heroic eval` carries it (`DIR/provenance.json` keeps one entry
//! per run into the directory, so a resumed or merged sweep lists each).

use serde::{Deserialize, Serialize};

/// One run's provenance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The source commit (`git rev-parse HEAD` where the binary ran, or "unknown"), with
    /// "-dirty" for uncommitted changes.
    pub commit: String,
    /// The command line.
    pub command: String,
    /// The plan: tiers, seeds, conditions, mode, shard.
    pub config: String,
    /// The machine: host name, OS, architecture, cores.
    pub machine: String,
    /// Wall-clock start, seconds since the Unix epoch.
    pub started_unix_s: u64,
    /// This build's version.
    pub version: String,
}

impl Provenance {
    /// The provenance of a run of `config` now, on this machine, from `command`.
    pub fn here(command: String, config: String) -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let host = std::fs::read_to_string("/etc/hostname")
            .map(|h| h.trim().to_string())
            .unwrap_or_else(|_| "unknown-host".into());
        Self {
            commit: commit(),
            command,
            config,
            machine: format!(
                "{host}, {} {}, {cores} cores",
                std::env::consts::OS,
                std::env::consts::ARCH
            ),
            started_unix_s: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }
}

/// The git commit of the working directory, "-dirty" if it has changes; "unknown" where
/// git or a repository is missing.
fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "HEAD"]) {
        Some(head) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{head}-dirty")
            } else {
                head
            }
        }
        None => "unknown".into(),
    }
}
