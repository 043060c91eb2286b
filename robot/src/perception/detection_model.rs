//! The detector's measured detection curve eta(px) (paper, Secs. "Observation Model" and
//! "The Scale Law"): at chance below px_chance, reliable from px_min. One calibration feeds
//! both sides of the pipeline: the simulated detectors draw goal detections from it (the
//! engine's `perception::calibration`), and the belief's miss model p_det(r) (paper,
//! Eq. neg) is the same curve read at the pixel extent a goal would have at range r.

use crate::paper;

/// Segments shorter than this many pixels never produce a box.
pub const MIN_BOX_PX: f32 = 4.0;
/// eta(px) once the target is resolvable (px >= px_min).
pub const RELIABLE_ETA: f32 = 0.95;
/// Below px_chance, the rate at which a goal object and a confusable one alike are
/// reported as the goal (equal rates: the discriminator is at chance).
pub const CHANCE_RATE: f32 = 0.05;
/// The bounds of p_det (paper, Eq. neg: clip(..., 0.02, 0.95)).
pub const P_DET_RANGE: (f32, f32) = (0.02, 0.95);

/// 0 below px_chance, 1 from px_min, smooth in between.
pub fn resolvability(px: f32) -> f32 {
    let t = ((px - paper::PX_CHANCE) / (paper::PX_MIN - paper::PX_CHANCE)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// eta(px): the probability of a goal-class detection of a goal object whose box is `px`
/// pixels tall; at chance below px_chance (no better than on a confuser), reliable (0.95)
/// by px_min.
pub fn eta(px: f32) -> f32 {
    if px < MIN_BOX_PX {
        return 0.0;
    }
    CHANCE_RATE + (RELIABLE_ETA - CHANCE_RATE) * resolvability(px)
}

/// p_det(r) (paper, Eq. neg): the probability that a goal of visible height
/// `visible_height_m`, present at range `range_m`, is detected by a camera of vertical
/// focal length `fy_px`: eta at its pixel extent, clipped to [`P_DET_RANGE`].
pub fn p_det(range_m: f32, visible_height_m: f32, fy_px: f32) -> f32 {
    let px = fy_px * visible_height_m / range_m.max(0.1);
    eta(px).clamp(P_DET_RANGE.0, P_DET_RANGE.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The miss model reads the detector's curve: reliable up close, at chance past the
    /// range where the goal shrinks below px_chance (regression: p0 was a constant 0.6
    /// while the simulated detector found 95% of resolvable goals).
    #[test]
    fn p_det_is_the_detection_curve_at_the_goals_pixel_extent() {
        let (h, fy) = (1.7, 600.0);
        assert_eq!(p_det(5.0, h, fy), RELIABLE_ETA);
        let r_min = fy * h / paper::PX_MIN;
        assert!((p_det(r_min, h, fy) - RELIABLE_ETA).abs() < 1e-4);
        let r_chance = fy * h / paper::PX_CHANCE;
        assert!((p_det(r_chance * 1.01, h, fy) - CHANCE_RATE).abs() < 1e-4);
        assert_eq!(p_det(10_000.0, h, fy), P_DET_RANGE.0);
        let mut last = 1.0;
        for r in 1..200 {
            let p = p_det(r as f32, h, fy);
            assert!(p <= last, "monotone in range");
            last = p;
        }
    }
}
