//! Lite mode's verifier: the calibrated verifier's rates applied to what geometry says is
//! at the asked point (a target in sight and big enough, a confuser, or nothing).

use glam::Vec3;

use heroic_robot::camera::{CameraPose, Intrinsics};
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

    /// The verdict on point `p` (world frame) from a camera at `pose` with intrinsics `k`:
    /// the first target within reach of `p` is unsure when out of sight or too small, else
    /// confirmed at the calibrated rate; a confuser near `p` fools it at its rate.
    pub fn verify(&mut self, world: &World, pose: &CameraPose, k: &Intrinsics, p: Vec3) -> Verdict {
        let rates = VerifierRates::default();
        let eye = pose.position_m();
        for t in &self.targets {
            if t.base_m.truncate().distance(p.truncate()) > t.half_size_m.max(1.5) {
                continue;
            }
            let top = t.base_m + Vec3::Z * (t.height_m - 0.1);
            if !world.line_of_sight_fast(eye, top, Some(t.id)) {
                return Verdict::Unsure;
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
        if self
            .confusers
            .iter()
            .any(|c| c.truncate().distance(p.truncate()) < 1.5)
            && self.rng.chance(rates.fooled)
        {
            return Verdict::Confirmed;
        }
        Verdict::Rejected
    }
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

    /// Nothing at the point: rejected, and no draw is made for it.
    #[test]
    fn an_empty_point_is_rejected_without_a_draw() {
        let (_, world, mut verifier) = standard();
        verifier.targets.clear();
        verifier.confusers.clear();
        let eye = Vec3::new(0.0, 0.0, world.ground_height_m(glam::Vec2::ZERO) + 10.0);
        let pose = CameraPose::from_yaw_decline(eye, 0.0, 1.0);
        let verdict = verifier.verify(&world, &pose, &Intrinsics::PAPER, Vec3::ZERO);
        assert_eq!(verdict, Verdict::Rejected);
        assert_eq!(verifier.rng.unit(), Rng::new(3, "v").unit());
    }

    /// A target the camera cannot see is unsure, whatever the draws would say.
    #[test]
    fn a_target_out_of_sight_is_unsure() {
        let (target_m, world, mut verifier) = standard();
        // From under the ground, no sight line reaches the target's top.
        let pose = CameraPose::from_yaw_decline(target_m - Vec3::Z * 20.0, 0.0, -1.0);
        let verdict = verifier.verify(&world, &pose, &Intrinsics::PAPER, target_m);
        assert_eq!(verdict, Verdict::Unsure);
    }
}
