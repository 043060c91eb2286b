//! The default detector: reads the robot's own rendered frame (its segmentation and box
//! extents; occlusion by rubble, walls and canopy comes from the rendering) and applies the
//! paper's calibration.

use super::calibration::{self, Vocabulary, BACKGROUND_PHANTOM_RATE};
use super::segments::{segments, ClassMap};
use super::{frame_is_valid, Detection, Detector, PixelBox};
use crate::render::Frame;
use crate::rng::Rng;

/// A segment covering fewer pixels than this gets no response from the calibration.
pub(crate) const MIN_SEGMENT_PIXELS: f32 = 6.0;
/// A background phantom lands only on a segment at least this tall, pixels.
pub(crate) const BACKGROUND_MIN_PX: f32 = 8.0;

/// A calibrated model of GroundingDINO + CLIP running on rendered frames.
pub struct RenderedDetector {
    classes: ClassMap,
    vocabulary: Vocabulary,
    rng: Rng,
}

impl RenderedDetector {
    /// A detector over the renderer's class map, drawing its randomness from `rng`.
    pub fn new(classes: ClassMap, vocabulary: Vocabulary, rng: Rng) -> Self {
        Self {
            classes,
            vocabulary,
            rng,
        }
    }
}

impl Detector for RenderedDetector {
    fn detect(&mut self, frame: &Frame, goal: &str) -> Vec<Detection> {
        if let Err(why) = frame_is_valid(frame) {
            log::warn!("detector: frame rejected: {why}");
            return Vec::new();
        }
        let image = (frame.width() as f32, frame.height() as f32);
        let mut out = Vec::new();
        let segs = segments(frame, self.classes.len());
        for s in &segs {
            let Some(label) = self.classes.label(s.id) else {
                continue;
            };
            if (s.pixels as f32) < MIN_SEGMENT_PIXELS {
                continue;
            }
            let tight = PixelBox {
                u0: s.u0 as f32,
                v0: s.v0 as f32,
                u1: s.u1 as f32,
                v1: s.v1 as f32,
            };
            calibration::respond(
                &self.vocabulary,
                &mut self.rng,
                goal,
                label,
                tight,
                image,
                &mut out,
            );
        }
        // Now and then a goal-class phantom on anything else in view.
        if self.rng.chance(BACKGROUND_PHANTOM_RATE) {
            let others: Vec<_> = segs
                .iter()
                .filter(|s| {
                    s.height_px() as f32 >= BACKGROUND_MIN_PX
                        && self.classes.label(s.id) != Some(goal)
                })
                .collect();
            if let Some(s) = self.rng.pick(&others) {
                let tight = PixelBox {
                    u0: s.u0 as f32,
                    v0: s.v0 as f32,
                    u1: s.u1 as f32,
                    v1: s.v1 as f32,
                };
                out.push(calibration::phantom_on(&mut self.rng, goal, tight, image));
            }
        }
        out
    }
}
