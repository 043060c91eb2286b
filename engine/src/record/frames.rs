//! Raw sensor frames as files (`heroic run --frames DIR`): each robot's rendered frame every
//! so many sim seconds, at the reflex ticks that render them (full mode, 1 Hz), into
//! `DIR/uav/t0012.0/` and `DIR/ugv/t0012.0/`: `color.png`, `ids.png`, `depth_mm.png` (16-bit
//! millimetres), `depth_m.pfm` (f32 metres) and `frame.json` (sim time, pose, intrinsics,
//! the files and their units).

use std::path::{Path, PathBuf};

use crate::error::{EngineError, InputError, Result};
use crate::mission::{Event, Mission, Mode};
use crate::record::sample::{reflex_ticked, ROBOTS};
use crate::record::{Every, Recorder};
use crate::render::depth_export::{save_sensor_files, sensor_files_json};
use crate::render::Frame;

/// Writes each robot's frame every period of sim time (a [`Recorder`]).
pub struct FramesRecorder {
    dir: PathBuf,
    every: Every,
    period_s: f32,
    /// The last step written (`finish` after the last `record` must not write it twice).
    last_step: Option<u64>,
    written: usize,
}

/// The folder of a frame taken at sim time `t_s`: `t0012.0` (tenths of a second).
pub fn frame_folder(t_s: f32) -> String {
    format!("t{t_s:06.1}")
}

impl FramesRecorder {
    /// Writes `mission`'s frames under `dir` every `period_s` sim seconds (at the first
    /// reflex tick on or after each multiple; 1 s = every tick). Full mode only: a lite
    /// mission renders nothing.
    pub fn create(dir: &Path, mission: &Mission, period_s: f32) -> Result<Self> {
        if mission.mode() != Mode::Full {
            return Err(EngineError::invalid(
                "frames",
                "mode",
                "lite",
                "raw frames need full mode (lite mode renders nothing)",
            ));
        }
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(EngineError::invalid(
                "frames",
                "period_s",
                period_s,
                "must be a positive number of sim seconds",
            ));
        }
        std::fs::create_dir_all(dir).map_err(|source| InputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            every: Every::new(period_s),
            period_s,
            last_step: None,
            written: 0,
        })
    }

    /// Frames written so far (one per robot per sample).
    pub fn written(&self) -> usize {
        self.written
    }

    fn write(&self, robot: &str, t_s: f32, frame: &Frame) -> Result<()> {
        let dir = self.dir.join(robot).join(frame_folder(t_s));
        save_sensor_files(frame, &dir)?;
        let meta = serde_json::json!({
            "robot": robot,
            "t_s": t_s,
            "every_s": self.period_s,
            "intrinsics": frame.intrinsics,
            "world_from_camera": frame.pose.world_from_camera,
            "camera_position_m": frame.pose.position_m(),
            "camera_forward": frame.pose.forward(),
            "camera_frame": "x right, y down, z forward (OpenCV); world z-up, x east, y north",
            "files": sensor_files_json(),
        });
        let path = dir.join("frame.json");
        let text = serde_json::to_string_pretty(&meta)
            .map_err(|e| EngineError::invalid("frame.json", "meta", e, "cannot serialize"))?;
        std::fs::write(&path, text).map_err(|source| InputError::Io { path, source })?;
        Ok(())
    }
}

impl Recorder for FramesRecorder {
    fn record(&mut self, mission: &Mission, _events: &[Event]) -> Result<()> {
        let step = mission.step_index();
        if self.last_step == Some(step) || !reflex_ticked(mission) {
            return Ok(());
        }
        self.last_step = Some(step);
        let t_s = mission.t_s();
        if !self.every.due(t_s) {
            return Ok(());
        }
        for (robot, frame) in ROBOTS.iter().zip(mission.last_frames()) {
            self.write(robot, t_s, frame)?;
            self.written += 1;
        }
        Ok(())
    }

    fn finish(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        self.record(mission, events)
    }

    fn path(&self) -> &Path {
        &self.dir
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use crate::mission::MissionConfig;
    use crate::scene::{Scene, Tier};

    #[test]
    fn folders_are_named_by_tenths_of_a_second() {
        assert_eq!(frame_folder(12.0), "t0012.0");
        assert_eq!(frame_folder(1.0), "t0001.0");
        assert_eq!(frame_folder(900.0), "t0900.0");
    }

    #[test]
    fn a_lite_mission_is_refused() {
        let scene = Scene::generate(Tier::Farm, 1).unwrap();
        let mission = Mission::new(scene, MissionConfig::default(), Mode::Lite, None).unwrap();
        let dir = std::env::temp_dir().join("heroic-frames-lite");
        let e = FramesRecorder::create(&dir, &mission, 1.0).err().unwrap();
        assert!(e.to_string().contains("need full mode"), "{e}");
    }
}
