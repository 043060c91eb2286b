//! The measured canopy (paper, Sec. "The Scale Law": the altitude is "lifted to the
//! measured canopy height plus a 4 m clearance"): over a canopy brief the UAV reads the
//! canopy top from its own depth images, and the law is re-derived with the measured
//! height in place of the goal table's.
//!
//! The top is read from returns above [`CANOPY_MIN_HEIGHT_M`] (crowns, not ground) within
//! [`CANOPY_GAUGE_RADIUS_M`] of the UAV, as the [`CANOPY_TOP_QUANTILE`] quantile of their
//! heights above the ground under the UAV (its camera's height less its altimeter's), per
//! frame, and over [`CANOPY_GAUGE_FRAMES`] frames as the median of the per-frame values. The blind bit is
//! kept (the role is set once per mission); the altitude and what follows from it move.

use super::me::Me;
use super::tuning::{
    CANOPY_GAUGE_FRAMES, CANOPY_GAUGE_RADIUS_M, CANOPY_MIN_HEIGHT_M, CANOPY_REMEASURE_M,
    CANOPY_TOP_QUANTILE,
};
use crate::camera::Intrinsics;
use crate::perception::Observation;
use crate::scale_law::ScaleLaw;

/// Depth pixels sampled per frame across the image's width (a coarse image is read whole).
const SAMPLES_ACROSS: u32 = 64;

/// The canopy gauge of a UAV on a canopy brief.
#[derive(Clone, Debug, Default)]
pub(crate) struct CanopyGauge {
    /// Per-frame canopy tops, metres above the ground, newest last.
    tops_m: Vec<f32>,
}

impl CanopyGauge {
    /// Folds in one observation from `me` (its altimeter height is `me.position_m.z`).
    pub fn observe(&mut self, obs: &Observation, me: &Me<'_>) {
        let ground_z = obs.pose.position_m().z - me.position_m.z;
        let mut heights = Vec::new();
        let depth = &obs.depth;
        let stride = (depth.width() / SAMPLES_ACROSS).max(1);
        for v in (stride / 2..depth.height()).step_by(stride as usize) {
            for u in (stride / 2..depth.width()).step_by(stride as usize) {
                let Some(p) = depth.point_at(u, v) else {
                    continue;
                };
                let h = p.z - ground_z;
                if h > CANOPY_MIN_HEIGHT_M && p.truncate().distance(me.at_m) < CANOPY_GAUGE_RADIUS_M
                {
                    heights.push(h);
                }
            }
        }
        if let Some(top) = quantile(&mut heights, CANOPY_TOP_QUANTILE) {
            self.tops_m.push(top);
            let excess = self.tops_m.len().saturating_sub(CANOPY_GAUGE_FRAMES);
            self.tops_m.drain(..excess);
        }
    }

    /// The measured canopy top, metres above the ground, once enough frames are in.
    pub fn measured_m(&self) -> Option<f32> {
        if self.tops_m.len() < CANOPY_GAUGE_FRAMES {
            return None;
        }
        quantile(&mut self.tops_m.clone(), 0.5)
    }

    /// `law` re-derived with the measured canopy when it differs from the law's by more
    /// than [`CANOPY_REMEASURE_M`] (the blind bit kept), else `None`.
    pub fn re_derived(&self, law: &ScaleLaw) -> Option<ScaleLaw> {
        let measured = self.measured_m()?;
        let current = law.inputs.overhead_m?;
        if !law.inputs.canopy || (measured - current).abs() <= CANOPY_REMEASURE_M {
            return None;
        }
        let mut new = law.with_measured_overhead(measured, &Intrinsics::PAPER);
        new.blind = law.blind;
        Some(new)
    }
}

/// The `q` quantile of `xs` (reordered), if any.
fn quantile(xs: &mut [f32], q: f32) -> Option<f32> {
    if xs.is_empty() {
        return None;
    }
    let k = ((xs.len() - 1) as f32 * q.clamp(0.0, 1.0)).round() as usize;
    let (_, m, _) = xs.select_nth_unstable_by(k, f32::total_cmp);
    Some(*m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The law follows the measured canopy (regression: the table's canopy height was
    /// used, `with_measured_overhead` had no caller); the blind bit is kept.
    #[test]
    fn a_measured_canopy_re_derives_the_altitude_and_keeps_the_role() {
        let (_, law) = ScaleLaw::from_text("Find the hut in the forest.").expect("brief");
        assert_eq!(law.inputs.overhead_m, Some(24.0));
        let mut gauge = CanopyGauge::default();
        assert!(gauge.re_derived(&law).is_none(), "nothing measured yet");
        gauge.tops_m = vec![29.0; CANOPY_GAUGE_FRAMES];
        let new = gauge
            .re_derived(&law)
            .expect("5 m above the table's canopy");
        assert_eq!(new.altitude_m, 33.0);
        assert_eq!(new.blind, law.blind);
        gauge.tops_m = vec![24.5; CANOPY_GAUGE_FRAMES];
        assert!(
            gauge.re_derived(&law).is_none(),
            "within the re-measure margin"
        );
    }
}
