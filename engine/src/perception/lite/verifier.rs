//! Lite mode's verifier: the calibrated verifier's rates applied to what the robot's own
//! camera shows at the asked point, read as the full-mode verifier reads its frame
//! ([`crate::perception::verifier`]) but from the lite detector's visible boxes instead of
//! the instance-id image: a point out of the frame is unsure; a goal object's visible box
//! in the window round the point is confirmed at the calibrated rate when its part in the
//! window is at least px_min tall (unsure when smaller); a confuser's box there fools it
//! now and then; anything else is rejected.

use glam::{Vec2, Vec3};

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
    /// Each goal-class or confuser instance's footprint (what the frame's depth would
    /// show of it).
    placed: Vec<Footprint>,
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
            .map(|e| Footprint {
                id: e.id,
                centre_m: e.position_m.truncate(),
                yaw_rad: e.yaw_rad,
                half_m: 0.5 * e.size_m.truncate(),
            })
            .collect();
        Self {
            targets,
            placed,
            confusers,
            rng,
        }
    }

    /// Whether instance `id` shows at the asked point's range from `eye`: its near face
    /// along the sight line through the point lies within the verifier's depth window of
    /// the point, as the frame's depth would show it (not a building whose wall stands
    /// metres behind or before the point).
    fn at_range(&self, id: u32, eye: Vec3, p: Vec3) -> bool {
        self.placed
            .iter()
            .find(|f| f.id == id)
            .is_none_or(|f| f.shows_at(eye.truncate(), p.truncate()))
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

/// How far either side of the asked point the verifier's window reaches, metres (about a
/// metre, as [`window`] sizes it).
const WINDOW_HALF_WIDTH_M: f32 = 1.0;

/// An object's footprint in plan view: where the frame's depth would show its faces.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Footprint {
    id: u32,
    centre_m: Vec2,
    yaw_rad: f32,
    /// Half its size along its own axes, metres.
    half_m: Vec2,
}

impl Footprint {
    /// The range from `eye` of the footprint's near face along the sight line through `p`
    /// (plan view), metres; where the line passes beside it within the window's half
    /// width, the near face of the footprint grown by that much, plus that much. `None`:
    /// the line passes wide of it.
    fn near_face_m(&self, eye: Vec2, p: Vec2) -> Option<f32> {
        let dir = (p - eye).normalize_or_zero();
        if dir == Vec2::ZERO {
            return None;
        }
        let object_from_world = Vec2::from_angle(-self.yaw_rad);
        let origin = object_from_world.rotate(eye - self.centre_m);
        let dir = object_from_world.rotate(dir);
        let entry = |half: Vec2| -> Option<f32> {
            let (mut t0, mut t1) = (f32::NEG_INFINITY, f32::INFINITY);
            for (o, d, h) in [(origin.x, dir.x, half.x), (origin.y, dir.y, half.y)] {
                if d.abs() < 1e-9 {
                    if o.abs() > h {
                        return None;
                    }
                } else {
                    let (a, b) = ((-h - o) / d, (h - o) / d);
                    t0 = t0.max(a.min(b));
                    t1 = t1.min(a.max(b));
                }
            }
            (t1 >= t0.max(0.0)).then_some(t0.max(0.0))
        };
        entry(self.half_m).or_else(|| {
            entry(self.half_m + Vec2::splat(WINDOW_HALF_WIDTH_M)).map(|t| t + WINDOW_HALF_WIDTH_M)
        })
    }

    /// Whether the frame from `eye` would show it at the range of `p` (plan view). An
    /// object no longer than the depth window either side shows within it give or take
    /// half its size about its centre; a building longer than that shows at its near face
    /// (a point 6 m before a 24 m church's wall is not at the church, as the full
    /// verifier's depth says).
    fn shows_at(&self, eye: Vec2, p: Vec2) -> bool {
        let point_m = eye.distance(p);
        let half = self.half_m.max_element();
        if half <= DEPTH_WINDOW_M {
            let object_m = eye.distance(self.centre_m);
            return (object_m - point_m).abs() <= DEPTH_WINDOW_M + half;
        }
        self.near_face_m(eye, p)
            .is_some_and(|face_m| (face_m - point_m).abs() <= DEPTH_WINDOW_M)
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
        let at = |y: f32, half: f32| Footprint {
            id: 1,
            centre_m: Vec2::new(0.0, y),
            yaw_rad: 0.0,
            half_m: Vec2::splat(half),
        };
        v.placed = vec![at(15.0, 2.0)];
        assert_eq!(v.verify(&camera(), &k, Vec3::Z, &big), Verdict::Rejected);
        v.placed = vec![at(1.0, 2.0)];
        let near = (0..100)
            .filter(|_| v.verify(&camera(), &k, Vec3::Z, &big) == Verdict::Confirmed)
            .count();
        assert!(near >= 85, "{near} of 100");
    }

    /// Regression (lite standard, "find the church"): a point 6 m before a 20 m church was
    /// confirmed, its centre lying within the depth window plus its half length; the full
    /// verifier reads the wall's depth, 6 m behind the point, and does not.
    #[test]
    fn a_building_shows_at_its_near_face_not_its_centre() {
        let church = Footprint {
            id: 1,
            centre_m: Vec2::new(0.0, 20.0),
            yaw_rad: 0.3,
            half_m: Vec2::new(12.0, 4.0),
        };
        let eye = Vec2::new(0.0, -10.0);
        let ahead = |range_m: f32| Vec2::new(0.0, eye.y + range_m);
        let face = church.near_face_m(eye, ahead(10.0)).unwrap_or(f32::NAN);
        assert!((20.0..30.0).contains(&face), "near face at {face} m");
        assert!(
            !church.shows_at(eye, ahead(face - 6.0)),
            "6 m before the wall"
        );
        assert!(church.shows_at(eye, ahead(face - 2.0)) && church.shows_at(eye, ahead(face + 1.0)));
        assert!(
            !church.shows_at(eye, ahead(face + 8.0)),
            "deep inside: the wall hides it"
        );
        // A line wide of it by more than the window's reach misses it.
        assert_eq!(church.near_face_m(eye, Vec2::new(-60.0, -10.0)), None);
        // A hut no longer than the window either side is read about its centre, as before.
        let hut = Footprint {
            half_m: Vec2::new(2.8, 2.3),
            ..church
        };
        assert!(hut.shows_at(eye, ahead(30.0 - 5.0)));
    }
}
