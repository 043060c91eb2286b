//! Perception: the detector stage on rendered frames (or, in lite mode, on geometry), the
//! RGB-D camera's depth model, back-projection of boxes to bearing rays, and the verifier.
//!
//! This is the boundary the paper draws: everything here may look at what the renderer
//! drew (its depth and its segmentation of the frame into labelled instances); what leaves
//! it, an [`Observation`], holds only what the robot's sensors give it: its pose, the
//! detector's boxes, and a noisy depth image. Agents see nothing else.

pub mod calibration;
pub mod depth_sensor;
mod lite;
mod rendered;
mod segments;
pub mod verifier;

pub use calibration::Vocabulary;
pub use depth_sensor::{sense, DepthNoise};
pub use heroic_robot::perception::{
    backproject, Bearing, DepthImage, Detection, Observation, PixelBox,
};
pub use lite::{LiteCatalog, LiteDetector};
pub use rendered::RenderedDetector;
pub use segments::{ClassMap, Segment};
pub use verifier::{CalibratedVerifier, Verdict, Verifier};

use crate::render::Frame;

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
