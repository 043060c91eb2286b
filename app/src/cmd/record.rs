//! The recording sinks of `heroic run`: `--record PATH` (may repeat) picks the format by
//! extension (`.mcap`: MCAP with Foxglove's schemas), and `--frames DIR` writes raw frames
//! (full mode). docs/RECORDING.md says what each holds.

use std::path::Path;

use anyhow::{bail, Context, Result};
use heroic_engine::mission::{Mission, Mode};
use heroic_engine::record::frames::FramesRecorder;
use heroic_engine::record::mcap::McapRecorder;
use heroic_engine::record::{Rates, Recorder};

/// An MCAP recording of `mission` at `path`, at the default rates.
pub fn open_mcap(path: &Path, mission: &Mission) -> Result<Box<dyn Recorder>> {
    let recorder = McapRecorder::create(path, mission, Rates::default())
        .with_context(|| format!("--record {}", path.display()))?;
    Ok(Box::new(recorder))
}

/// The sink for `--record path`, by its extension.
pub fn open_recording(path: &Path, mission: &Mission) -> Result<Box<dyn Recorder>> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("mcap") => open_mcap(path, mission),
        _ => bail!(
            "--record {}: unknown recording format (expected a .mcap file)",
            path.display()
        ),
    }
}

/// `--frames dir --frames-every period_s`: each robot's raw frames (full mode only).
pub fn open_frames(dir: &Path, period_s: f32, mission: &Mission) -> Result<Box<dyn Recorder>> {
    if mission.mode() != Mode::Full {
        bail!(
            "--frames {}: raw frames need full mode (lite mode renders nothing; drop --lite)",
            dir.display()
        );
    }
    if !(period_s.is_finite() && period_s > 0.0) {
        bail!("--frames-every {period_s}: a positive number of sim seconds");
    }
    let recorder = FramesRecorder::create(dir, mission, period_s)
        .with_context(|| format!("--frames {}", dir.display()))?;
    Ok(Box::new(recorder))
}

/// Every sink `heroic run` was asked for: each `--record` path, then `--frames`.
pub fn sinks(
    record: &[std::path::PathBuf],
    frames: Option<(&Path, f32)>,
    mission: &Mission,
) -> Result<heroic_engine::record::Recorders> {
    let mut sinks = Vec::new();
    for path in record {
        sinks.push(open_recording(path, mission)?);
    }
    if let Some((dir, period_s)) = frames {
        sinks.push(open_frames(dir, period_s, mission)?);
    }
    Ok(heroic_engine::record::Recorders(sinks))
}
