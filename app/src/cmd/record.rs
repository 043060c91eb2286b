//! The recording sinks of `heroic run`: `--frames DIR` writes raw frames (full mode).

use std::path::Path;

use anyhow::{bail, Context, Result};
use heroic_engine::mission::{Mission, Mode};
use heroic_engine::record::frames::FramesRecorder;
use heroic_engine::record::Recorder;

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

/// Every sink `heroic run` was asked for: `--frames`.
pub fn sinks(
    frames: Option<(&Path, f32)>,
    mission: &Mission,
) -> Result<heroic_engine::record::Recorders> {
    let mut sinks = Vec::new();
    if let Some((dir, period_s)) = frames {
        sinks.push(open_frames(dir, period_s, mission)?);
    }
    Ok(heroic_engine::record::Recorders(sinks))
}
