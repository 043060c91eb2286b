//! The legged UGV: a capsule under rapier's kinematic character controller, with a step
//! height and slope limit, that stalls (and reports it) when driven into geometry. The
//! controller collides with the objects' colliders; the terrain, a smooth sum of waves, is
//! followed analytically (height and slope), which costs a few sines instead of a contact
//! search against its triangles.
//!
//! Speeds are ours to choose (the paper leaves them open): 1.2 m/s cruise, about a
//! Spot-class legged robot's comfortable walking pace on rubble-free ground.

use glam::{Vec2, Vec3};
use rapier3d::control::{CharacterAutostep, CharacterLength};
use rapier3d::prelude::SharedShape;

use super::mover::{sliding_controller, Mover};
use super::{wrap_angle, GroundMemo};
use crate::world::World;

/// The UGV's body and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UgvParams {
    /// Capsule radius, metres (0.3 m: a 0.6 m wide body fits the 1.2 m crack).
    pub radius_m: f32,
    /// Half length of the capsule's straight segment, metres.
    pub half_segment_m: f32,
    /// Top speed, metres per second.
    pub max_speed_mps: f32,
    /// Top turn rate, radians per second.
    pub max_turn_rate_rps: f32,
    /// Highest step the legs climb, metres.
    pub step_height_m: f32,
    /// Steepest slope it climbs, radians.
    pub max_slope_rad: f32,
    /// Camera height above the ground (a legged robot's head), metres.
    pub camera_height_m: f32,
    /// Progress below this share of the commanded motion counts toward a stall.
    pub stall_progress_ratio: f32,
    /// Time of poor progress after which the UGV reports a stall, seconds.
    pub stall_after_s: f32,
}

impl Default for UgvParams {
    fn default() -> Self {
        Self {
            radius_m: 0.3,
            half_segment_m: 0.15,
            max_speed_mps: 1.2,
            max_turn_rate_rps: 1.5,
            step_height_m: 0.3,
            max_slope_rad: 35f32.to_radians(),
            camera_height_m: 0.7,
            stall_progress_ratio: 0.25,
            stall_after_s: 1.5,
        }
    }
}

/// What one drive step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveReport {
    /// Planar distance commanded this step, metres.
    pub commanded_m: f32,
    /// Planar distance actually moved, metres.
    pub moved_m: f32,
    /// Whether the UGV stands on something.
    pub grounded: bool,
    /// Whether poor progress has lasted [`UgvParams::stall_after_s`].
    pub stalled: bool,
}

/// The foot's height above the terrain while standing on it (the controller's skin on
/// objects), metres.
pub(super) const GROUND_CLEARANCE_M: f32 = 0.02;

/// Objects closer below the foot than this are stepped down onto, metres.
const SNAP_M: f32 = 0.35;

/// A foot this close above the terrain stands on it, metres.
const ON_TERRAIN_M: f32 = 0.05;

/// The ground robot's state.
#[derive(Clone, Debug)]
pub struct Ugv {
    /// Parameters.
    pub params: UgvParams,
    /// Foot position (bottom of the capsule), world frame, metres.
    pub position_m: Vec3,
    /// Heading about +z, radians.
    pub heading_rad: f32,
    /// Accumulated time of poor progress, seconds.
    pub stall_time_s: f32,
    /// Whether the last step ended on the ground.
    pub grounded: bool,
    pub(super) mover: Mover,
    ground: GroundMemo,
}

impl Ugv {
    /// A UGV standing on the ground at `xy`.
    pub fn new(world: &World, xy: Vec2, heading_rad: f32, params: UgvParams) -> Self {
        let steps = CharacterAutostep {
            max_height: CharacterLength::Absolute(params.step_height_m),
            min_width: CharacterLength::Absolute(0.15),
            include_dynamic_bodies: false,
        };
        let controller = sliding_controller(0.02, params.max_slope_rad, Some(steps), Some(SNAP_M));
        Self {
            params,
            position_m: xy.extend(world.ground_height_m(xy) + GROUND_CLEARANCE_M),
            heading_rad,
            stall_time_s: 0.0,
            grounded: false,
            mover: Mover::new(
                controller,
                SharedShape::capsule_z(params.half_segment_m, params.radius_m),
            ),
            ground: GroundMemo::default(),
        }
    }

    /// Planar position, metres.
    pub fn position_xy(&self) -> Vec2 {
        self.position_m.truncate()
    }

    fn centre_offset(&self) -> Vec3 {
        Vec3::Z * (self.params.radius_m + self.params.half_segment_m)
    }

    /// Drives with a planar velocity for `dt_s` (clamped to the top speed); the heading
    /// turns toward the direction of travel at the turn-rate limit.
    pub fn drive(&mut self, world: &World, velocity_xy_mps: Vec2, dt_s: f32) -> DriveReport {
        let velocity = if velocity_xy_mps.is_finite() {
            velocity_xy_mps.clamp_length_max(self.params.max_speed_mps)
        } else {
            Vec2::ZERO
        };
        let dt = if dt_s.is_finite() {
            dt_s.clamp(0.0, 1.0)
        } else {
            0.0
        };
        if velocity.length_squared() > 1e-8 {
            let want = velocity.y.atan2(velocity.x);
            let err = wrap_angle(want - self.heading_rad);
            let max = self.params.max_turn_rate_rps * dt;
            self.heading_rad = wrap_angle(self.heading_rad + err.clamp(-max, max));
        }
        let mut step = velocity * dt;
        // The terrain's slope limit, analytically: no climbing a face steeper than it.
        let here = self.position_m.truncate();
        let rise = world
            .ground_gradient(here + 0.5 * step)
            .dot(step.normalize_or_zero());
        if rise > self.params.max_slope_rad.tan() {
            step = Vec2::ZERO;
        }
        // Vertically: on the terrain, follow it (the controller still stops the body on
        // any object in the way); on an object, the controller's own snapping keeps it
        // there; airborne, fall.
        let ground_next = self.ground.height_m(world, here + step) + GROUND_CLEARANCE_M;
        let on_terrain = self.position_m.z
            - (self.ground.height_m(world, here) + GROUND_CLEARANCE_M)
            <= ON_TERRAIN_M;
        let dz = if on_terrain {
            ground_next - self.position_m.z
        } else if self.grounded {
            0.0
        } else {
            -2.0 * dt
        };
        let desired = step.extend(dz);
        let centre = self.position_m + self.centre_offset();
        let (mut moved, on_object) = self.mover.move_by(world, centre, desired, dt);
        // Never below the terrain (a lift of millimetres on a rise).
        let next = self.position_m + moved;
        let ground = self.ground.height_m(world, next.truncate()) + GROUND_CLEARANCE_M;
        if next.z < ground {
            moved.z += ground - next.z;
        }
        self.grounded = on_object || next.z.max(ground) - ground <= ON_TERRAIN_M;
        self.position_m += moved;
        let commanded_m = velocity.length() * dt;
        let moved_m = moved.truncate().length();
        if commanded_m > 1e-4 {
            if moved_m < self.params.stall_progress_ratio * commanded_m {
                self.stall_time_s += dt;
            } else if moved_m > 0.5 * commanded_m {
                self.stall_time_s = 0.0;
            }
        } else {
            self.stall_time_s = 0.0;
        }
        DriveReport {
            commanded_m,
            moved_m,
            grounded: self.grounded,
            stalled: self.stall_time_s >= self.params.stall_after_s,
        }
    }

    /// Turns on the spot toward `yaw_rad` for `dt_s` at the turn-rate limit; the caller turns
    /// only a body at rest (a moving one keeps the heading of travel).
    pub fn turn_toward(&mut self, yaw_rad: f32, dt_s: f32) {
        if !(yaw_rad.is_finite() && dt_s.is_finite()) {
            return;
        }
        let err = wrap_angle(yaw_rad - self.heading_rad);
        let max = self.params.max_turn_rate_rps * dt_s.clamp(0.0, 1.0);
        self.heading_rad = wrap_angle(self.heading_rad + err.clamp(-max, max));
    }

    /// Drives toward a planar waypoint at up to `speed_mps` for `dt_s`.
    pub fn drive_toward(
        &mut self,
        world: &World,
        waypoint_xy: Vec2,
        speed_mps: f32,
        dt_s: f32,
    ) -> DriveReport {
        let to = waypoint_xy - self.position_xy();
        let dist = to.length();
        let dt = dt_s.max(1e-6);
        let speed = speed_mps.min(self.params.max_speed_mps).min(dist / dt);
        self.drive(world, to.normalize_or_zero() * speed, dt_s)
    }
}
