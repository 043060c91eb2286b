//! Lite mode's verifier: the calibrated verifier's rates applied to what the robot's own
//! camera would show at the asked point, as the full-mode verifier reads its frame: a point
//! out of the frame is unsure; a goal object in sight within the verifier's window is
//! confirmed at the calibrated rate when big enough (unsure when too small); an occluded
//! one is not seen; a confuser in sight fools it now and then; anything else is rejected.

use glam::Vec3;

use heroic_robot::camera::{project, CameraPose, Intrinsics};
use heroic_robot::perception::Verdict;

use crate::paper;
use crate::perception::calibration::Vocabulary;
use crate::perception::verifier::VerifierRates;
use crate::rng::Rng;
use crate::scene::Scene;
use crate::world::World;

/// A goal object of the scene as the lite verifier checks it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiteTarget {
    /// The scene entity's id (its own sight lines pass it).
    pub id: u32,
    /// Its base, world frame, metres.
    pub base_m: Vec3,
    /// Its full height, metres.
    pub height_m: f32,
    /// The height of it that can be seen (the unburied part), metres.
    pub visible_height_m: f32,
    /// Half its larger footprint side, metres.
    pub half_size_m: f32,
}

/// The lite verifier of one mission: the scene's targets and the goal's confusers, and the
/// stream its calibrated draws come from (both robots share it, UAV first).
pub struct LiteVerifier {
    /// The scene's goal objects.
    targets: Vec<LiteTarget>,
    /// Where the objects a verifier may mistake for the goal stand, world frame, metres.
    confusers: Vec<Vec3>,
    rng: Rng,
}

impl LiteVerifier {
    /// The verifier for goal `goal` on `scene`, drawing from `rng`.
    pub fn new(scene: &Scene, vocabulary: &Vocabulary, goal: &str, rng: Rng) -> Self {
        let targets = scene
            .targets()
            .map(|e| LiteTarget {
                id: e.id,
                base_m: e.position_m,
                height_m: e.height_m(),
                visible_height_m: e.height_m() * e.visible_fraction.unwrap_or(1.0),
                half_size_m: 0.5 * e.size_m.x.max(e.size_m.y),
            })
            .collect();
        let confusers = scene
            .entities
            .iter()
            .filter(|e| vocabulary.confusers(goal).contains(&e.label))
            .map(|e| e.position_m)
            .collect();
        Self {
            targets,
            confusers,
            rng,
        }
    }

    /// The verdict on point `p` (world frame) from a camera at `pose` with intrinsics `k`,
    /// from what that camera shows (the full-mode verifier's rules, on geometry).
    pub fn verify(&mut self, world: &World, pose: &CameraPose, k: &Intrinsics, p: Vec3) -> Verdict {
        if !in_frame(pose, k, p) {
            return Verdict::Unsure;
        }
        let rates = VerifierRates::default();
        let eye = pose.position_m();
        for t in &self.targets {
            let reach = t.half_size_m + WINDOW_HALF_WIDTH_M;
            if t.base_m.truncate().distance(p.truncate()) > reach {
                continue;
            }
            let top = t.base_m + Vec3::Z * (t.visible_height_m - 0.1).max(0.05);
            if !world.line_of_sight_fast(eye, top, Some(t.id)) {
                continue;
            }
            let px = k.pixel_extent(t.visible_height_m, eye.distance(t.base_m).max(0.1));
            if px < paper::PX_MIN {
                return Verdict::Unsure;
            }
            return if self.rng.chance(rates.true_confirm) {
                Verdict::Confirmed
            } else {
                Verdict::Rejected
            };
        }
        let confuser_in_sight = self.confusers.iter().any(|c| {
            c.truncate().distance(p.truncate()) < WINDOW_HALF_WIDTH_M + 0.5
                && world.line_of_sight_fast(eye, *c + Vec3::Z * 0.3, None)
        });
        if confuser_in_sight && self.rng.chance(rates.fooled) {
            return Verdict::Confirmed;
        }
        Verdict::Rejected
    }
}

/// How far either side of the asked point the verifier looks, metres (the full-mode
/// verifier reads a window about a metre either side of the point's pixel).
const WINDOW_HALF_WIDTH_M: f32 = 1.0;

/// Whether `p` projects inside the image of a camera at `pose` (in front of it).
fn in_frame(pose: &CameraPose, k: &Intrinsics, p: Vec3) -> bool {
    if !p.is_finite() {
        return false;
    }
    project(pose, k, p).is_some_and(|(px, _)| {
        px.x >= 0.0 && px.y >= 0.0 && px.x < k.width_px as f32 && px.y < k.height_px as f32
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;

    /// The primary target of a standard scene, its world and a verifier for it.
    fn standard() -> (Vec3, World, LiteVerifier) {
        let (scene, world) = crate::world::test_world(Tier::Standard, 1);
        let (Ok(vocabulary), Some(target)) = (Vocabulary::builtin(), scene.primary_target()) else {
            panic!("vocabulary or target");
        };
        let verifier = LiteVerifier::new(&scene, &vocabulary, "person", Rng::new(3, "v"));
        (target.position_m, world, verifier)
    }

    /// A camera straight above `p`, `height_m` up, looking down.
    fn above(world: &World, p: Vec3, height_m: f32) -> CameraPose {
        let eye = Vec3::new(p.x, p.y, world.ground_height_m(p.truncate()) + height_m);
        CameraPose::from_yaw_decline(eye, 0.0, std::f32::consts::FRAC_PI_2 - 0.01)
    }

    /// Nothing at a point in view: rejected, and no draw is made for it.
    #[test]
    fn an_empty_point_in_view_is_rejected_without_a_draw() {
        let (_, world, mut verifier) = standard();
        verifier.targets.clear();
        verifier.confusers.clear();
        let pose = above(&world, Vec3::ZERO, 10.0);
        let verdict = verifier.verify(&world, &pose, &Intrinsics::PAPER, Vec3::ZERO);
        assert_eq!(verdict, Verdict::Rejected);
        assert_eq!(verifier.rng.unit(), Rng::new(3, "v").unit());
    }

    /// A point the camera does not show is unsure whatever is there: the answer comes from
    /// the frame, not from where the targets are (regression: empty ground out of view was
    /// "rejected" and only points near a victim were "unsure").
    #[test]
    fn a_point_out_of_view_is_unsure_whatever_is_there() {
        let (target_m, world, mut verifier) = standard();
        let behind = CameraPose::from_yaw_decline(target_m + Vec3::new(10.0, 0.0, 2.0), 0.0, 0.0);
        let empty = target_m + Vec3::new(-20.0, 5.0, 0.0);
        for p in [target_m, empty] {
            let verdict = verifier.verify(&world, &behind, &Intrinsics::PAPER, p);
            assert_eq!(verdict, Verdict::Unsure, "at {p}");
        }
        let mut none = verifier;
        none.targets.clear();
        let verdict = none.verify(&world, &behind, &Intrinsics::PAPER, empty);
        assert_eq!(verdict, Verdict::Unsure);
    }

    /// A resolvable target in view is confirmed at the calibrated rate; the same target
    /// from far above (too few pixels) is unsure.
    #[test]
    fn a_target_in_view_is_confirmed_when_resolvable_and_unsure_when_small() {
        let (target_m, world, mut verifier) = standard();
        let near = above(&world, target_m, 6.0);
        let confirmed = (0..200)
            .filter(|_| {
                verifier.verify(&world, &near, &Intrinsics::PAPER, target_m) == Verdict::Confirmed
            })
            .count();
        assert!((170..=200).contains(&confirmed), "{confirmed} of 200");
        let far = above(&world, target_m, 200.0);
        let verdict = verifier.verify(&world, &far, &Intrinsics::PAPER, target_m);
        assert_eq!(verdict, Verdict::Unsure);
    }
}
