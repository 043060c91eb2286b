//! The recording flags of `run` and `replay` (`gui` has its own `--record`): `--record PATH` (by extension: `.rrd`
//! Rerun, `.mcap` MCAP, `.events` the mission's own event log; a `.rrd` or `.mcap` gets its
//! `.events` beside it, so the mission can be replayed) and `--connect URL` (stream to a
//! running Rerun viewer); and `run`'s `--frames DIR` (raw frames, full mode).
//! docs/RECORDING.md has what each holds.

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
    /// Record camera frames at the renderer's resolution divided by N: 2 (the default,
    /// 320x240) or 1 (the renderer's 640x480; about ten times the cost in full mode).
    #[arg(long, value_name = "N")]
    pub record_camera_decimation: Option<u32>,
}

impl RecordArgs {
    /// Checks the paths before the mission starts (known extensions).
    pub fn validate(&self) -> Result<()> {
        for path in &self.record {
            if let Err(e) = record::check_path(path) {
                bail!("--record {e}");
            }
        }
        if self.connect.is_some() && !cfg!(feature = "rerun") {
            bail!("--connect: this heroic was built without the rerun feature");
        }
        if let Some(n) = self.record_camera_decimation {
            if !(1..=16).contains(&n) {
                bail!("--record-camera-decimation {n}: 1 (full resolution) to 16");
            }
        }
        Ok(())
    }

    /// The rates the sinks record at: the defaults, with the camera decimation given.
    pub fn rates(&self) -> Rates {
        let d = Rates::default();
        Rates {
            camera_decimation: self.record_camera_decimation.unwrap_or(d.camera_decimation),
            ..d
        }
    }

    /// Opens every sink on `mission` (before its first step).
    pub fn open(&self, mission: &Mission) -> Result<Recorders> {
        self.validate()?;
        record::open_all(&self.record, self.connect.as_deref(), mission, self.rates())
            .context("--record")
    }
}

/// `--frames dir --frames-every period_s`: each robot's raw frames (full mode only).
pub fn open_frames(
    dir: &std::path::Path,
    period_s: f32,
    mission: &Mission,
) -> Result<Box<dyn heroic_engine::record::Recorder>> {
    if mission.mode() != heroic_engine::mission::Mode::Full {
        bail!(
            "--frames {}: raw frames need full mode (lite mode renders nothing; drop --lite)",
            dir.display()
        );
    }
    if !(period_s.is_finite() && period_s > 0.0) {
        bail!("--frames-every {period_s}: a positive number of sim seconds");
    }
    let recorder = heroic_engine::record::frames::FramesRecorder::create(dir, mission, period_s)
        .with_context(|| format!("--frames {}", dir.display()))?;
    Ok(Box::new(recorder))
}
