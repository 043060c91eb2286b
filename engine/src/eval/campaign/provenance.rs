//! Where an evaluation's numbers came from: the commit, the command, the plan and the
//! machine. Every output of `heroic eval` carries it (`DIR/provenance.json` keeps one entry
//! per run into the directory, so a resumed or merged sweep lists each).

use serde::{Deserialize, Serialize};

/// One run's provenance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The source commit the binary was built from (or "unknown").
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
    /// The provenance of a run of `config` now, on this machine, from `command`, by a
    /// binary built from `commit`.
    pub fn here(commit: &str, command: String, config: String) -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let host = std::fs::read_to_string("/etc/hostname")
            .map(|h| h.trim().to_string())
            .unwrap_or_else(|_| "unknown-host".into());
        Self {
            commit: commit.to_string(),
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
