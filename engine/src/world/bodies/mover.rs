//! Moving a body among the objects: its character controller with its shape ([`Mover`]),
//! and the shortcut that skips the controller where no collider is within its reach
//! ([`World::move_body`]). The terrain is not among the controller's colliders: the bodies
//! follow it analytically.

use glam::Vec3;
use rapier3d::control::{CharacterAutostep, CharacterLength, KinematicCharacterController};
use rapier3d::parry::shape::Shape as ColliderShape;
use rapier3d::prelude::{ColliderHandle, Pose, SharedShape};

use crate::world::World;

/// How far beyond a body's swept shape its character controller looks, with a margin,
/// metres. Rapier's controller first asks for contacts within its ground prediction (its
/// offset plus 0.05 m: 0.07 m for the UGV, 0.10 m for the UAV) and casts the shape along the
/// motion to within its offset; it probes for steps and snaps to the ground only after one
/// of those found something. With nothing that close, its answer is the commanded motion,
/// not grounded: exactly what [`World::move_body`] returns without asking it.
pub const CONTROLLER_REACH_M: f32 = 0.15;

/// Beyond a body's swept box, the farthest any query of one controller call reaches, with
/// a margin, metres: sideways a step probe (offset and step width, 0.17 m for the UGV), up a
/// step (offset and step height, 0.32 m) and down a snap to the ground (0.37 m), twice over
/// vertically in case one call climbs two steps.
pub const CONTROLLER_QUERY_REACH_M: Vec3 = Vec3::new(0.5, 0.5, 1.0);

/// Rapier's character controller makes no motion of this length or less, metres.
const CONTROLLER_MIN_MOTION_M: f32 = 1.0e-5;

/// A z-up character controller that slides along what it meets: `offset_m` of skin,
/// slopes up to `max_slope_rad` climbed (steeper ones slid down), steps climbed as
/// `autostep` says, and the ground snapped to within `snap_m`.
pub(crate) fn sliding_controller(
    offset_m: f32,
    max_slope_rad: f32,
    autostep: Option<CharacterAutostep>,
    snap_m: Option<f32>,
) -> KinematicCharacterController {
    KinematicCharacterController {
        up: Vec3::Z,
        offset: CharacterLength::Absolute(offset_m),
        slide: true,
        autostep,
        max_slope_climb_angle: max_slope_rad,
        min_slope_slide_angle: max_slope_rad,
        snap_to_ground: snap_m.map(CharacterLength::Absolute),
        ..KinematicCharacterController::default()
    }
}

/// A body's character controller with its shape, and the last question it was asked:
/// the world is static, so the same question (position, motion, step) has the same
/// answer, and a body at rest or pressed still against a wall is not asked again.
#[derive(Clone, Debug)]
pub(crate) struct Mover {
    controller: KinematicCharacterController,
    shape: SharedShape,
    /// The shape's half extents about its centre.
    half_extent_m: Vec3,
    last: Option<(Vec3, Vec3, f32, (Vec3, bool))>,
    /// Memory for the colliders offered to the controller.
    near: Vec<ColliderHandle>,
}

impl Mover {
    /// A mover for `shape`, posed by its centre.
    pub(crate) fn new(controller: KinematicCharacterController, shape: SharedShape) -> Self {
        Self {
            controller,
            half_extent_m: shape.compute_local_aabb().half_extents(),
            shape,
            last: None,
            near: Vec::new(),
        }
    }

    /// [`World::move_body`] for this body, answered from memory when asked again.
    pub(crate) fn move_by(
        &mut self,
        world: &World,
        centre_m: Vec3,
        desired: Vec3,
        dt_s: f32,
    ) -> (Vec3, bool) {
        if let Some((c, d, t, answer)) = self.last {
            if c == centre_m && d == desired && t == dt_s {
                return answer;
            }
        }
        let answer = world.move_body(self, centre_m, desired, dt_s);
        self.last = Some((centre_m, desired, dt_s, answer));
        answer
    }
}

impl World {
    /// The rapier query pipeline over the objects' colliders, terrain left out: the
    /// bodies' character controllers collide with objects there and follow the terrain
    /// analytically (a smooth height field needs no contact search).
    pub(crate) fn object_queries(&self) -> rapier3d::prelude::QueryPipeline<'_> {
        self.physics.query_pipeline()
    }

    /// Whether any object's collider meets the box `[min_m, max_m]` (its shape, tested
    /// exactly, not just its bounds: a rotated slab of rubble has bounds far wider than
    /// itself): where none does, a character controller has nothing to collide with and a
    /// body's motion is its commanded motion.
    pub(crate) fn objects_near(&self, min_m: Vec3, max_m: Vec3) -> bool {
        let (pose, probe) = box_probe(min_m, max_m);
        let queries = self.object_queries();
        let near = queries.intersect_shape(pose, &probe).next().is_some();
        near
    }

    /// Moves a body under `controller` by `desired` among the objects: the motion it
    /// makes and whether it ends standing on an object. Where no collider comes within
    /// reach of the swept box (the body's half extents plus [`CONTROLLER_REACH_M`]) the
    /// controller is not asked: the motion is the commanded one. (Without the mover's
    /// memory of its last answer: [`Mover::move_by`] adds that.)
    pub(crate) fn move_body(
        &self,
        mover: &mut Mover,
        centre_m: Vec3,
        desired: Vec3,
        dt_s: f32,
    ) -> (Vec3, bool) {
        let half_extent_m = mover.half_extent_m;
        let reach = half_extent_m + Vec3::splat(CONTROLLER_REACH_M);
        let (lo, hi) = (
            centre_m.min(centre_m + desired),
            centre_m.max(centre_m + desired),
        );
        if !self.objects_near(lo - reach, hi + reach) {
            // As the controller answers in free space: motions it deems too short to
            // make are not made.
            let made = if desired.length() > CONTROLLER_MIN_MOTION_M {
                desired
            } else {
                Vec3::ZERO
            };
            return (made, false);
        }
        // Only the colliders whose shapes come within reach of any query this call can
        // make are offered to the controller: the others it would find nothing against,
        // after a shape cast each (a slab of rubble's bounds are far wider than it).
        let (lo, hi) = (
            lo - half_extent_m - CONTROLLER_QUERY_REACH_M,
            hi + half_extent_m + CONTROLLER_QUERY_REACH_M,
        );
        let (pose, probe) = box_probe(lo, hi);
        let everything = self.object_queries();
        mover.near.clear();
        mover
            .near
            .extend(everything.intersect_shape(pose, &probe).map(|(h, _)| h));
        let near = &mover.near;
        let keep = |h: ColliderHandle, _: &rapier3d::prelude::Collider| near.contains(&h);
        let nearby = self
            .physics
            .query_pipeline_with_filter(rapier3d::prelude::QueryFilter {
                predicate: Some(&keep),
                ..rapier3d::prelude::QueryFilter::default()
            });
        Self::ask_controller(
            &nearby,
            &mover.controller,
            &*mover.shape,
            centre_m,
            desired,
            dt_s,
        )
    }

    /// The character controller's own answer among `queries`' colliders, with no shortcut.
    fn ask_controller(
        queries: &rapier3d::prelude::QueryPipeline<'_>,
        controller: &KinematicCharacterController,
        shape: &dyn ColliderShape,
        centre_m: Vec3,
        desired: Vec3,
        dt_s: f32,
    ) -> (Vec3, bool) {
        let movement = controller.move_shape(
            dt_s,
            queries,
            shape,
            &Pose::from_translation(centre_m),
            desired,
            |_| {},
        );
        if movement.translation.is_finite() {
            (movement.translation, movement.grounded)
        } else {
            (Vec3::ZERO, movement.grounded)
        }
    }
}

/// The box `[min_m, max_m]` as a shape to test colliders against: its pose and cuboid.
fn box_probe(min_m: Vec3, max_m: Vec3) -> (Pose, rapier3d::parry::shape::Cuboid) {
    (
        Pose::from_translation(0.5 * (min_m + max_m)),
        rapier3d::parry::shape::Cuboid::new(0.5 * (max_m - min_m)),
    )
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::{Mover, CONTROLLER_MIN_MOTION_M, CONTROLLER_REACH_M};
    use crate::scene::{Scene, Tier};
    use crate::world::{test_world, Uav, UavParams, Ugv, UgvParams, World};

    /// How to probe a body's controller.
    struct SkipProbe {
        /// The body's half extents about its centre, metres.
        half_extent_m: Vec3,
        /// Range of heights of the body's bottom above the terrain, metres.
        lift_m: (f32, f32),
        /// Longest step tried, metres.
        max_step_m: f32,
        /// Moves tried.
        samples: usize,
    }

    impl SkipProbe {
        fn new(half_extent_m: Vec3, lift_m: (f32, f32), max_step_m: f32) -> Self {
            Self {
                half_extent_m,
                lift_m,
                max_step_m,
                samples: 3000,
            }
        }
    }

    /// For the UAV's ball beside the standard tier's walls and stems and the UGV's capsule
    /// beside the disaster tier's rubble: the mover's bounds are the body's, and wherever
    /// [`World::move_body`] skips the controller the controller itself would have answered
    /// the same ([`skipped_and_asked`]), with both branches exercised.
    #[test]
    fn skipping_the_controller_far_from_objects_changes_nothing() {
        let (standard, standard_world) = test_world(Tier::Standard, 0);
        let (disaster, disaster_world) = test_world(Tier::Disaster, 0);
        let uav = Uav::new(&standard_world, Vec2::ZERO, 0.0, UavParams::default());
        let ugv = Ugv::new(&disaster_world, Vec2::ZERO, 0.0, UgvParams::default());
        let ball_m = Vec3::splat(uav.params.radius_m);
        let r = ugv.params.radius_m;
        let capsule_m = Vec3::new(r, r, r + ugv.params.half_segment_m);
        let foot_m = super::super::ugv::GROUND_CLEARANCE_M;
        let uav_step_m = uav.params.max_speed_mps * 0.1;
        let bodies = [
            (
                &standard,
                &standard_world,
                &uav.mover,
                SkipProbe::new(ball_m, (0.5, 8.0), uav_step_m),
            ),
            (
                &disaster,
                &disaster_world,
                &ugv.mover,
                SkipProbe::new(capsule_m, (foot_m, foot_m), 0.15),
            ),
        ];
        for (scene, world, mover, probe) in bodies {
            assert_eq!(
                mover.half_extent_m, probe.half_extent_m,
                "the body's bounds"
            );
            let (skipped, asked) = skipped_and_asked(world, scene, mover, &probe);
            assert!(
                skipped > 300 && asked > 300,
                "skipped {skipped}, asked {asked}"
            );
        }
    }

    /// Moves bodies from random points beside the scene's solid parts by random steps,
    /// and checks that wherever [`World::move_body`] skips the controller the controller
    /// itself would have answered the same, bit for bit. Returns how many moves were
    /// skipped and how many were asked.
    fn skipped_and_asked(
        world: &World,
        scene: &Scene,
        mover: &Mover,
        probe: &SkipProbe,
    ) -> (usize, usize) {
        let mut rng = crate::rng::Rng::new(11, "controller skip");
        let mut mover = mover.clone();
        let parts: Vec<Vec3> = scene
            .entities
            .iter()
            .flat_map(|e| e.parts.iter().filter(|p| p.solid).map(|p| p.centre_m))
            .collect();
        let half = probe.half_extent_m;
        let (mut skipped, mut asked) = (0, 0);
        for _ in 0..probe.samples {
            let Some(&part) = parts.get(rng.range_usize(0, parts.len().saturating_sub(1))) else {
                break;
            };
            let offset =
                Vec2::from_angle(rng.range(0.0, std::f32::consts::TAU)) * rng.range(0.3, 3.0);
            let xy = part.truncate() + offset;
            let lift = rng.range(probe.lift_m.0, probe.lift_m.1);
            let centre = xy.extend(world.ground_height_m(xy) + lift + half.z);
            // One move in ten is tiny, about the controller's shortest.
            let scale = if rng.chance(0.1) {
                2.0 * CONTROLLER_MIN_MOTION_M
            } else {
                probe.max_step_m
            };
            let step =
                Vec2::from_angle(rng.range(0.0, std::f32::consts::TAU)) * rng.range(0.0, scale);
            let desired = step.extend(rng.range(-0.3, 0.3) * scale);
            let shortcut = world.move_body(&mut mover, centre, desired, 0.1);
            let answer = World::ask_controller(
                &world.object_queries(),
                &mover.controller,
                &*mover.shape,
                centre,
                desired,
                0.1,
            );
            let reach = half + Vec3::splat(CONTROLLER_REACH_M);
            let (lo, hi) = (centre.min(centre + desired), centre.max(centre + desired));
            if world.objects_near(lo - reach, hi + reach) {
                asked += 1;
                // Asked, among the nearby colliders only: the answer among all of them.
                assert_eq!(shortcut, answer, "near {centre} moving {desired}");
            } else {
                skipped += 1;
                assert_eq!(shortcut, answer, "at {centre} moving {desired}");
            }
        }
        (skipped, asked)
    }
}
