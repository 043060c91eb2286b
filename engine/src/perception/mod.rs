//! Perception: all of the robots' sensing. The sensing stage the mission calls
//! ([`SensingStage`]: the detector on rendered frames or, in lite mode, on geometry), the
//! RGB-D camera's depth model, back-projection of boxes to bearing rays, the verifier, and
//! the [`Observation`] each robot is handed ([`observe`]).
//!
//! This is the boundary the paper draws: everything here may look at what the renderer
//! drew (its depth and its segmentation of the frame into labelled instances); what leaves
//! it, an [`Observation`], holds only what the robot's sensors give it: its pose, the
//! detector's boxes, and a noisy depth image. Agents see nothing else.

pub mod calibration;
pub mod depth_sensor;
pub mod lite;
mod observe;
mod rendered;
mod segments;
pub mod stage;
pub mod verifier;
pub mod vlm;

pub use calibration::Vocabulary;
pub use depth_sensor::{sense, DepthNoise, FrameNoise};
pub use heroic_robot::perception::{
    backproject, Bearing, DepthImage, Detection, Observation, PixelBox,
};
pub use lite::{LiteCatalog, LiteDetector, LiteVerifier};
pub use observe::{camera_poses, observe};
pub use rendered::RenderedDetector;
pub use segments::{segments, ClassMap, Segment};
pub use stage::{Mode, Sensed, SensingStage};
pub use verifier::{CalibratedVerifier, Verdict, Verifier};

/// The renderer's device and frames, as the stages after perception name them.
pub use crate::render::{Frame, Gpu};

/// The detector stage: a frame, the goal and the vocabulary in; detections out.
pub trait Detector {
    /// Detects in `frame` for goal class `goal`. A malformed frame yields no detections
    /// and a logged warning, never a panic.
    fn detect(&mut self, frame: &Frame, goal: &str) -> Vec<Detection>;
}

/// Whether a frame is fit to detect in: a valid pose and buffers of the right size.
pub fn frame_is_valid(frame: &Frame) -> Result<(), String> {
    let n = frame.width() as usize * frame.height() as usize;
    if n == 0 {
        return Err("empty frame".into());
    }
    if !frame.pose.is_valid() {
        return Err("camera pose is not a finite rigid transform".into());
    }
    if frame.ids.len() != n || frame.depth_m.len() != n {
        return Err(format!(
            "buffers of {} ids and {} depths for {} pixels",
            frame.ids.len(),
            frame.depth_m.len(),
            n
        ));
    }
    Ok(())
}
