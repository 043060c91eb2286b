//! The arrival gate's VLM check (paper, Sec. "Arrival Gate", condition iii): run on the
//! robot's own close-range frame, it confirms or rejects that the goal is at a location.
//!
//! The default is a calibrated model of Qwen3-VL-8B as verifier, which cannot be
//! downloaded here: it looks at what the frame shows around the location (the renderer's
//! segmentation), confirms a resolvable goal-class object most of the time, is fooled by
//! confusable clutter now and then, and rejects empty ground. An OpenAI-compatible VLM
//! backend would implement the same trait by sending the frame's colour image.

use glam::Vec3;
pub use heroic_robot::perception::Verdict;

use super::calibration::Vocabulary;
use super::frame_is_valid;
use super::segments::ClassMap;
use crate::paper;
use crate::render::camera::project;
use crate::render::Frame;
use crate::rng::Rng;

/// How far in front of or behind the asked location (camera z-depth) a pixel may lie and
/// still show it, metres: the verifier judges what is at the location, not a goal standing
/// far behind it in the same direction.
pub const DEPTH_WINDOW_M: f32 = 3.0;

/// A verifier of "is the goal at this location?" on the robot's own frame.
pub trait Verifier {
    /// Judges whether `frame` shows goal class `goal` at `location_m`.
    fn verify(&mut self, frame: &Frame, location_m: Vec3, goal: &str) -> Verdict;
}

/// Rates of the calibrated verifier.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerifierRates {
    /// P(confirm | a resolvable goal object is there).
    pub true_confirm: f32,
    /// P(confirm | a confusable object is there instead).
    pub fooled: f32,
}

impl Default for VerifierRates {
    fn default() -> Self {
        Self {
            true_confirm: 0.95,
            fooled: 0.12,
        }
    }
}

/// The calibrated default verifier.
pub struct CalibratedVerifier {
    classes: ClassMap,
    vocabulary: Vocabulary,
    rates: VerifierRates,
    rng: Rng,
}

impl CalibratedVerifier {
    /// A verifier over the renderer's class map.
    pub fn new(classes: ClassMap, vocabulary: Vocabulary, rates: VerifierRates, rng: Rng) -> Self {
        Self {
            classes,
            vocabulary,
            rates,
            rng,
        }
    }
}

impl Verifier for CalibratedVerifier {
    fn verify(&mut self, frame: &Frame, location_m: Vec3, goal: &str) -> Verdict {
        if frame_is_valid(frame).is_err() || !location_m.is_finite() {
            log::warn!("verifier: bad frame or location");
            return Verdict::Unsure;
        }
        let k = frame.intrinsics;
        let Some((px, z)) = project(&frame.pose, &k, location_m) else {
            return Verdict::Unsure;
        };
        if px.x < 0.0 || px.y < 0.0 || px.x >= k.width_px as f32 || px.y >= k.height_px as f32 {
            return Verdict::Unsure;
        }
        // What the frame shows within about a metre of the location.
        let r = (k.fy_px * 1.0 / z).clamp(4.0, 120.0);
        let (u0, u1) = (
            (px.x - r).max(0.0) as u32,
            ((px.x + r) as u32).min(k.width_px - 1),
        );
        let (v0, v1) = (
            (px.y - 2.0 * r).max(0.0) as u32,
            ((px.y + r) as u32).min(k.height_px - 1),
        );
        let mut goal_rows = (u32::MAX, 0u32);
        let mut confuser = false;
        for v in v0..=v1 {
            for u in u0..=u1 {
                let Some(id) = frame.id_at(u, v) else {
                    continue;
                };
                // What the location shows, not what stands behind or before it.
                let at_location = frame
                    .depth_at(u, v)
                    .is_some_and(|d| (d - z).abs() <= DEPTH_WINDOW_M);
                if !at_location {
                    continue;
                }
                match self.classes.label(id) {
                    Some(l) if l == goal => {
                        goal_rows = (goal_rows.0.min(v), goal_rows.1.max(v));
                    }
                    Some(l) if self.vocabulary.confusers(goal).iter().any(|c| c == l) => {
                        confuser = true
                    }
                    _ => {}
                }
            }
        }
        if goal_rows.0 <= goal_rows.1 {
            let height = (goal_rows.1 - goal_rows.0 + 1) as f32;
            if height < paper::PX_MIN {
                return Verdict::Unsure;
            }
            return if self.rng.chance(self.rates.true_confirm) {
                Verdict::Confirmed
            } else {
                Verdict::Rejected
            };
        }
        if confuser && self.rng.chance(self.rates.fooled) {
            return Verdict::Confirmed;
        }
        Verdict::Rejected
    }
}
