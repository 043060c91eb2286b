//! Perception: the detector stage on rendered frames (or, in lite mode, on geometry), the
//! RGB-D camera's depth model, back-projection of boxes to bearing rays, and the verifier.
//!
//! This is the boundary the paper draws: everything here may look at what the renderer
//! drew (its depth and its segmentation of the frame into labelled instances); what leaves
//! it, an [`Observation`], holds only what the robot's sensors give it: its pose, the
//! detector's boxes, and a noisy depth image. Agents see nothing else.

pub mod backproject;
pub mod calibration;
pub mod depth;
mod lite;
mod rendered;
mod segments;
pub mod verifier;

use serde::{Deserialize, Serialize};

pub use backproject::{backproject, Bearing};
pub use calibration::Vocabulary;
pub use depth::{DepthImage, DepthNoise};
pub use lite::{LiteCatalog, LiteDetector};
pub use rendered::RenderedDetector;
pub use segments::{ClassMap, Segment};
pub use verifier::{CalibratedVerifier, Verdict, Verifier};

use crate::camera::Intrinsics;
use crate::render::{CameraPose, Frame};

/// A box in continuous pixel coordinates: u to the right, v down, `min` inclusive.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PixelBox {
    /// Left edge.
    pub u0: f32,
    /// Top edge.
    pub v0: f32,
    /// Right edge.
    pub u1: f32,
    /// Bottom edge.
    pub v1: f32,
}

impl PixelBox {
    /// Box height in pixels.
    pub fn height_px(&self) -> f32 {
        self.v1 - self.v0
    }

    /// Box width in pixels.
    pub fn width_px(&self) -> f32 {
        self.u1 - self.u0
    }

    /// The box centre.
    pub fn centre(&self) -> glam::Vec2 {
        glam::Vec2::new(0.5 * (self.u0 + self.u1), 0.5 * (self.v0 + self.v1))
    }

    /// Whether the box is finite and has positive size.
    pub fn is_valid(&self) -> bool {
        [self.u0, self.v0, self.u1, self.v1]
            .iter()
            .all(|x| x.is_finite())
            && self.u1 > self.u0
            && self.v1 > self.v0
    }
}

/// One detection: label, box and confidence (the paper's (l_k, b_k, c_k)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// Open-vocabulary label.
    pub label: String,
    /// Bounding box.
    pub bbox: PixelBox,
    /// Confidence in [0, 1].
    pub confidence: f32,
}

/// What a robot perceives in one frame (the paper's o_t minus the messages).
#[derive(Clone, Debug)]
pub struct Observation {
    /// The robot's own camera pose.
    pub pose: CameraPose,
    /// The camera model.
    pub intrinsics: Intrinsics,
    /// The detector's output.
    pub detections: Vec<Detection>,
    /// The RGB-D camera's depth image (with sensor noise and holes).
    pub depth: DepthImage,
}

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
