//! The recording flags of `run`, `gui` and `replay`: `--record PATH` (by extension: `.rrd`
//! Rerun, `.mcap` MCAP, `.events` the mission's own event log; a `.rrd` or `.mcap` gets its
//! `.events` beside it, so the mission can be replayed) and `--connect URL` (stream to a
//! running Rerun viewer). docs/RECORDING.md has what each holds.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use heroic_engine::mission::Mission;
use heroic_engine::record::{self, Rates, Recorders};

/// Where to record a mission.
#[derive(Debug, Default, Clone, Args)]
pub struct RecordArgs {
    /// Record to PATH: .rrd (Rerun), .mcap (MCAP, Foxglove schemas) or .events (the event
    /// log `heroic replay` reads; written beside every .rrd and .mcap). May repeat.
    #[arg(long = "record", value_name = "PATH")]
    pub record: Vec<PathBuf>,
    /// Stream the recording live to a Rerun viewer at URL (for example
    /// rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL")]
    pub connect: Option<String>,
}

impl RecordArgs {
    /// Checks the paths before the mission starts (known extensions).
    pub fn validate(&self) -> Result<()> {
        for path in &self.record {
            record::check_path(path).with_context(|| "--record".to_string())?;
        }
        if self.connect.is_some() && !cfg!(feature = "rerun") {
            bail!("--connect: this heroic was built without the rerun feature");
        }
        Ok(())
    }

    /// Opens every sink on `mission` (before its first step).
    pub fn open(&self, mission: &Mission) -> Result<Recorders> {
        self.validate()?;
        record::open_all(
            &self.record,
            self.connect.as_deref(),
            mission,
            Rates::default(),
        )
        .context("--record")
    }
}
