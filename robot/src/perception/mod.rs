//! What a robot perceives: detections (label, box, confidence), the depth image, and the
//! back-projection of a box to a bearing ray. The detectors that produce these run in the
//! simulation (`heroic_engine::perception`); a robot only ever holds their output.

pub mod backproject;
pub mod depth;
pub mod detection_model;
pub mod stereo;

use serde::{Deserialize, Serialize};

pub use backproject::{backproject, Bearing};
pub use depth::DepthImage;
pub use stereo::StereoModel;

use crate::camera::{CameraPose, Intrinsics};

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

/// The verifier's answer about a location (the arrival gate's VLM check).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The goal is there.
    Confirmed,
    /// It is not.
    Rejected,
    /// The frame does not show enough (too far, too small, out of view).
    Unsure,
}
