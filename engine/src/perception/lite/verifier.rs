//! Lite mode's verifier: the calibrated verifier's rates applied to what the robot's own
//! camera shows at the asked point, read as the full-mode verifier reads its frame
//! ([`crate::perception::verifier`]) but from the lite detector's visible boxes instead of
//! the instance-id image: a point out of the frame is unsure; a goal object's visible box
//! in the window round the point is confirmed at the calibrated rate when its part in the
//! window is at least px_min tall (unsure when smaller); a confuser's box there fools it
//! now and then; anything else is rejected.

use glam::Vec3;

use heroic_robot::camera::{project, CameraPose, Intrinsics};
use heroic_robot::perception::{PixelBox, Verdict};

use crate::paper;
use crate::perception::calibration::Vocabulary;
use crate::perception::verifier::{VerifierRates, DEPTH_WINDOW_M};
use crate::rng::Rng;
use crate::scene::Scene;

/// The lite verifier of one mission: which instances are the goal and which its confusers,
/// and the stream its calibrated draws come from (both robots share it, UAV first).
pub struct LiteVerifier {
    /// Instance ids of the objects of the goal class.
    targets: Vec<u32>,
    /// Where each goal-class or confuser instance stands and half its larger footprint
    /// side, metres (what the frame's depth would show of it), by instance id.
    placed: Vec<(u32, Vec3, f32)>,
    /// Instance ids of the objects a verifier may mistake for the goal.
    confusers: Vec<u32>,
    rng: Rng,
}

impl LiteVerifier {
    /// The verifier for goal `goal` on `scene`, drawing from `rng`.
    pub fn new(scene: &Scene, vocabulary: &Vocabulary, goal: &str, rng: Rng) -> Self {
        // The goal class by its label, as the full verifier reads the class map (not the
        // scene's target list: a same-label decoy would be confirmed in both modes).
        let targets = scene
            .entities
            .iter()
            .filter(|e| e.label == goal)
            .map(|e| e.id)
            .collect();
        let confusers: Vec<u32> = scene
            .entities
            .iter()
            .filter(|e| vocabulary.confusers(goal).contains(&e.label))
            .map(|e| e.id)
            .collect();
        // Only the objects the verifier judges need placing (others are neither).
        let placed = scene
            .entities
            .iter()
            .filter(|e| e.label == goal || confusers.contains(&e.id))
            .map(|e| (e.id, e.position_m, 0.5 * e.size_m.x.max(e.size_m.y)))
            .collect();
        Self {
            targets,
            placed,
            confusers,
            rng,
        }
    }

    /// Whether instance `id` stands at the asked point's range from `eye` (within the
    /// verifier's depth window and its own half size): the frame shows it there, not
    /// behind or before the point.
    fn at_range(&self, id: u32, eye: Vec3, p: Vec3) -> bool {
        self.placed
            .iter()
            .find(|(i, _, _)| *i == id)
            .is_none_or(|(_, base, half)| {
                let object_m = eye.truncate().distance(base.truncate());
                let point_m = eye.truncate().distance(p.truncate());
                (object_m - point_m).abs() <= DEPTH_WINDOW_M + half
            })
    }

    /// The verdict on point `p` (world frame) from a camera at `pose` with intrinsics `k`,
    /// given the objects in view and their visible boxes (`visible`, from the lite
    /// detector: what this camera's frame shows).
    pub fn verify(
        &mut self,
        pose: &CameraPose,
        k: &Intrinsics,
        p: Vec3,
        visible: &[(u32, PixelBox)],
    ) -> Verdict {
        let Some(window) = window(pose, k, p) else {
            return Verdict::Unsure;
        };
        let rates = VerifierRates::default();
        let mut goal_rows: Option<(f32, f32)> = None;
        let mut confuser = false;
        let eye = pose.position_m();
        for (id, b) in visible {
            let Some(part) = overlap(b, &window) else {
                continue;
            };
            if !self.at_range(*id, eye, p) {
                continue;
            }
            if self.targets.contains(id) {
                goal_rows = Some(goal_rows.map_or((part.v0, part.v1), |(lo, hi)| {
                    (lo.min(part.v0), hi.max(part.v1))
                }));
            } else if self.confusers.contains(id) {
                confuser = true;
            }
        }
        if let Some((lo, hi)) = goal_rows {
            if hi - lo < paper::PX_MIN {
                return Verdict::Unsure;
            }
            return if self.rng.chance(rates.true_confirm) {
                Verdict::Confirmed
            } else {
                Verdict::Rejected
            };
        }
        if confuser && self.rng.chance(rates.fooled) {
            return Verdict::Confirmed;
        }
        Verdict::Rejected
    }
}

/// The window the verifier reads round `p`'s pixel, as the full-mode verifier does: about
/// a metre either side, two above and one below; `None` when `p` is out of the frame.
fn window(pose: &CameraPose, k: &Intrinsics, p: Vec3) -> Option<PixelBox> {
    if !p.is_finite() {
        return None;
    }
    let (px, z) = project(pose, k, p)?;
    let (w, h) = (k.width_px as f32, k.height_px as f32);
    if px.x < 0.0 || px.y < 0.0 || px.x >= w || px.y >= h {
        return None;
    }
    let r = (k.fy_px * 1.0 / z).clamp(4.0, 120.0);
    Some(PixelBox {
        u0: (px.x - r).max(0.0),
        v0: (px.y - 2.0 * r).max(0.0),
        u1: (px.x + r).min(w),
        v1: (px.y + r).min(h),
    })
}

/// The part of `b` inside `window`, if they overlap.
fn overlap(b: &PixelBox, window: &PixelBox) -> Option<PixelBox> {
    let part = PixelBox {
        u0: b.u0.max(window.u0),
        v0: b.v0.max(window.v0),
        u1: b.u1.min(window.u1),
        v1: b.v1.min(window.v1),
    };
    (part.u1 > part.u0 && part.v1 > part.v0).then_some(part)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A verifier with goal id 1 and confuser id 2.
    fn verifier() -> LiteVerifier {
        LiteVerifier {
            targets: vec![1],
            placed: Vec::new(),
            confusers: vec![2],
            rng: Rng::new(3, "v"),
        }
    }

    /// A camera 10 m south of the origin, 1.5 m up, looking north.
    fn camera() -> CameraPose {
        CameraPose::from_yaw_decline(Vec3::new(0.0, -10.0, 1.5), std::f32::consts::FRAC_PI_2, 0.0)
    }

    /// The pixel box round the projection of the origin, `half_px` either side.
    fn box_at_origin(half_px: f32) -> PixelBox {
        let (px, _) = project(&camera(), &Intrinsics::PAPER, Vec3::new(0.0, 0.0, 1.0))
            .expect("the origin is in front");
        PixelBox {
            u0: px.x - half_px,
            v0: px.y - half_px,
            u1: px.x + half_px,
            v1: px.y + half_px,
        }
    }

    /// Nothing at a point in view: rejected, and no draw is made for it.
    #[test]
    fn an_empty_point_in_view_is_rejected_without_a_draw() {
        let mut v = verifier();
        let verdict = v.verify(&camera(), &Intrinsics::PAPER, Vec3::Z, &[]);
        assert_eq!(verdict, Verdict::Rejected);
        assert_eq!(v.rng.unit(), Rng::new(3, "v").unit());
    }

    /// A point the camera does not show is unsure whatever is there: the answer comes from
    /// the frame, not from where the targets are (regression: the lite verifier answered
    /// from the true target list, "rejected" for empty ground out of view and "unsure"
    /// only near a victim).
    #[test]
    fn a_point_out_of_view_is_unsure_whatever_is_there() {
        let mut v = verifier();
        let behind = Vec3::new(0.0, -20.0, 1.0);
        for visible in [vec![], vec![(1, box_at_origin(40.0))]] {
            let verdict = v.verify(&camera(), &Intrinsics::PAPER, behind, &visible);
            assert_eq!(verdict, Verdict::Unsure);
        }
    }

    /// A goal box in the window is confirmed at the calibrated rate when tall enough, and
    /// unsure when too small; a confuser's box fools it at its rate.
    #[test]
    fn a_goal_in_the_window_is_confirmed_when_resolvable_and_unsure_when_small() {
        let mut v = verifier();
        let k = Intrinsics::PAPER;
        let big = [(1, box_at_origin(40.0))];
        let confirmed = (0..400)
            .filter(|_| v.verify(&camera(), &k, Vec3::Z, &big) == Verdict::Confirmed)
            .count();
        assert!((360..=396).contains(&confirmed), "{confirmed} of 400");
        let small = [(1, box_at_origin(5.0))];
        assert_eq!(v.verify(&camera(), &k, Vec3::Z, &small), Verdict::Unsure);
        let fake = [(2, box_at_origin(40.0))];
        let fooled = (0..400)
            .filter(|_| v.verify(&camera(), &k, Vec3::Z, &fake) == Verdict::Confirmed)
            .count();
        assert!((25..=80).contains(&fooled), "{fooled} of 400");
        // An object in view but far from the asked point is not in the window.
        let aside = Vec3::new(8.0, 0.0, 1.0);
        assert_eq!(v.verify(&camera(), &k, aside, &big), Verdict::Rejected);
        // A goal far behind the asked point, in the same direction, is not at it
        // (regression: trees 15 m before a hut were confirmed as the hut).
        v.placed = vec![(1, Vec3::new(0.0, 15.0, 0.0), 2.0)];
        assert_eq!(v.verify(&camera(), &k, Vec3::Z, &big), Verdict::Rejected);
        v.placed = vec![(1, Vec3::new(0.0, 1.0, 0.0), 2.0)];
        let near = (0..100)
            .filter(|_| v.verify(&camera(), &k, Vec3::Z, &big) == Verdict::Confirmed)
            .count();
        assert!(near >= 85, "{near} of 100");
    }
}
