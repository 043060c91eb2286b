//! The detector's calibration (paper, Secs. "Observation Model" and "The Scale Law"):
//! the goal-detection probability eta(px), phantoms on confusable clutter, overlapping
//! confidences, and the vocabulary. Both detectors, rendered and lite, draw from this one
//! model, so they share one calibration.
//!
//! "At chance below 20 px" is read as the paper measured it: the CLIP discriminator's
//! accuracy is 0.51, so it cannot tell a small target from a small confuser. Below 20 px
//! a goal object and a confusable object are reported as the goal at the same low rate
//! ([`CHANCE_RATE`]); by 30 px the goal is found 95% of the time and confusers rarely.

use std::path::Path;

use serde::Deserialize;

use crate::error::{InputError, Result};
use crate::rng::Rng;

const VOCABULARY_TOML: &str = include_str!("../../../assets/detector_vocabulary.toml");

pub use heroic_robot::perception::detection_model::{
    eta, resolvability, CHANCE_RATE, MIN_BOX_PX, RELIABLE_ETA,
};

/// Phantom rate on a confusable object once it is resolvable (the CLIP filter rejects most).
pub const RESOLVED_PHANTOM_RATE: f32 = 0.02;
/// Per frame, the chance of one goal-class phantom on some other visible segment.
pub const BACKGROUND_PHANTOM_RATE: f32 = 0.02;
/// Standard deviation of detector confidences.
pub const CONFIDENCE_SIGMA: f32 = 0.08;

/// One goal class and the labels it is confused with.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Confusion {
    /// The goal class.
    pub goal: String,
    /// Labels mistaken for it.
    pub confusers: Vec<String>,
}

/// The detector's vocabulary.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Vocabulary {
    /// Context classes reported under their own label.
    pub context: Vec<String>,
    /// Confusion groups.
    pub confusion: Vec<Confusion>,
}

impl Vocabulary {
    /// The built-in vocabulary (`assets/detector_vocabulary.toml`).
    pub fn builtin() -> Result<Self> {
        Ok(
            toml::from_str(VOCABULARY_TOML).map_err(|e| InputError::Parse {
                path: Path::new("assets/detector_vocabulary.toml").to_path_buf(),
                message: e.message().to_string(),
            })?,
        )
    }

    /// Labels confused with `goal`.
    pub fn confusers(&self, goal: &str) -> &[String] {
        self.confusion
            .iter()
            .find(|c| c.goal == goal)
            .map_or(&[], |c| c.confusers.as_slice())
    }

    /// Whether `label` is a context class.
    pub fn is_context(&self, label: &str) -> bool {
        self.context.iter().any(|c| c == label)
    }
}

/// The probability that a confusable object `px` tall is reported as the goal: the same
/// as a goal object's when small (the filter cannot tell), rarer once resolvable.
pub fn phantom_rate(px: f32) -> f32 {
    if px < MIN_BOX_PX {
        return 0.0;
    }
    let s = resolvability(px);
    CHANCE_RATE * (1.0 - s) + RESOLVED_PHANTOM_RATE * s
}

/// The discriminator's accuracy between a goal and a confuser of the same size, on a
/// balanced set: 0.5 below 20 px (the paper measured 0.51), about 0.97 by 30 px.
pub fn discriminator_accuracy(px: f32) -> f32 {
    0.5 * (eta(px) + 1.0 - phantom_rate(px))
}

/// The probability a context object `px` tall is reported under its own label.
pub fn context_rate(px: f32) -> f32 {
    if px < MIN_BOX_PX {
        return 0.0;
    }
    0.3 + 0.6 * resolvability(px)
}

/// A confidence for a detection: true goal detections gain confidence as they resolve,
/// phantoms do not, and the two distributions overlap (a permissive open-vocabulary
/// detector's scores do not separate them).
pub fn confidence(rng: &mut Rng, px: f32, true_goal: bool) -> f32 {
    let mean = if true_goal {
        0.30 + 0.25 * resolvability(px)
    } else {
        0.30 + 0.05 * resolvability(px)
    };
    (mean + CONFIDENCE_SIGMA * rng.normal()).clamp(0.05, 0.99)
}

/// Expands a tight box the way an open-vocabulary detector's boxes are loose: each side
/// out by up to 30% of the box plus a pixel of jitter, clipped to the image.
pub fn loosen(
    rng: &mut Rng,
    tight: super::PixelBox,
    width_px: f32,
    height_px: f32,
) -> super::PixelBox {
    let (w, h) = (tight.width_px(), tight.height_px());
    let mut side = |extent: f32| 0.3 * extent * rng.unit() + rng.normal().abs();
    let u0 = (tight.u0 - side(w)).max(0.0);
    let u1 = (tight.u1 + side(w)).min(width_px);
    let v0 = (tight.v0 - side(h)).max(0.0);
    let v1 = (tight.v1 + side(h)).min(height_px);
    super::PixelBox { u0, v0, u1, v1 }
}

/// The calibrated response to one instance in view: what the detector reports for an
/// object of class `label` whose visible part spans `tight` (`px` tall), with goal `goal`.
/// Appends zero, one or two detections.
#[allow(clippy::too_many_arguments)]
pub fn respond(
    vocabulary: &Vocabulary,
    rng: &mut Rng,
    goal: &str,
    label: &str,
    tight: super::PixelBox,
    image: (f32, f32),
    out: &mut Vec<super::Detection>,
) {
    let px = tight.height_px();
    if px < MIN_BOX_PX {
        return;
    }
    let mut emit = |rng: &mut Rng, as_label: &str, true_goal: bool| {
        let bbox = loosen(rng, tight, image.0, image.1);
        let confidence = confidence(rng, px, true_goal);
        if bbox.is_valid() {
            out.push(super::Detection {
                label: as_label.to_string(),
                bbox,
                confidence,
            });
        }
    };
    if label == goal {
        if rng.chance(eta(px)) {
            emit(rng, goal, true);
        }
        return;
    }
    if vocabulary.confusers(goal).iter().any(|c| c == label) && rng.chance(phantom_rate(px)) {
        emit(rng, goal, false);
    }
    if vocabulary.is_context(label) && rng.chance(context_rate(px)) {
        emit(rng, label, false);
    }
}

/// A goal-class phantom on an arbitrary object in view (`tight`, its visible box).
pub fn phantom_on(
    rng: &mut Rng,
    goal: &str,
    tight: super::PixelBox,
    image: (f32, f32),
) -> super::Detection {
    let bbox = loosen(rng, tight, image.0, image.1);
    let confidence = confidence(rng, tight.height_px(), false);
    super::Detection {
        label: goal.to_string(),
        bbox,
        confidence,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta_is_at_chance_below_20_px_and_reliable_by_30() {
        assert_eq!(eta(10.0), phantom_rate(10.0));
        assert!((discriminator_accuracy(15.0) - crate::paper::CHANCE_ACCURACY).abs() < 0.02);
        assert!(discriminator_accuracy(30.0) > 0.95);
        assert!((eta(30.0) - RELIABLE_ETA).abs() < 1e-6);
        assert!(eta(25.0) > eta(22.0));
        assert_eq!(eta(2.0), 0.0);
    }

    #[test]
    fn phantoms_fade_as_targets_resolve() {
        assert!(phantom_rate(40.0) < phantom_rate(10.0));
    }

    #[test]
    fn vocabulary_loads() {
        let v = Vocabulary::builtin().unwrap();
        assert!(v.confusers("person").iter().any(|c| c == "mannequin"));
        assert!(v.is_context("rubble"));
    }
}
