//! The UAV: a kinematic ball with speed and altitude limits and a gimballed camera. It
//! slides along what it would otherwise fly into.
//!
//! Speeds are ours to choose: 5 m/s cruise and 2 m/s climb, typical of a small
//! multirotor flying a survey.

use glam::{Vec2, Vec3};
use rapier3d::prelude::SharedShape;

use super::mover::{sliding_controller, Mover};
use super::{wrap_angle, GroundMemo};
use crate::world::World;

/// The UAV's body and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UavParams {
    /// Collision radius, metres.
    pub radius_m: f32,
    /// Top horizontal speed, metres per second.
    pub max_speed_mps: f32,
    /// Top climb or descent rate, metres per second.
    pub max_climb_mps: f32,
    /// Top yaw rate, radians per second.
    pub max_yaw_rate_rps: f32,
    /// Lowest height above ground it flies at (while airborne), metres.
    pub min_height_agl_m: f32,
    /// Ceiling above the ground, metres.
    pub max_altitude_m: f32,
}

impl Default for UavParams {
    fn default() -> Self {
        Self {
            radius_m: 0.4,
            max_speed_mps: 5.0,
            max_climb_mps: 2.0,
            max_yaw_rate_rps: 1.0,
            min_height_agl_m: 1.0,
            max_altitude_m: 40.0,
        }
    }
}

/// What one flight step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlyReport {
    /// Distance commanded this step, metres.
    pub commanded_m: f32,
    /// Distance moved, metres.
    pub moved_m: f32,
}

/// The aerial robot's state.
#[derive(Clone, Debug)]
pub struct Uav {
    /// Parameters.
    pub params: UavParams,
    /// Body position, world frame, metres.
    pub position_m: Vec3,
    /// Heading about +z, radians.
    pub yaw_rad: f32,
    /// Gimbal pitch below the horizon, radians (pi/2 = nadir).
    pub gimbal_decline_rad: f32,
    pub(super) mover: Mover,
    ground: GroundMemo,
}

impl Uav {
    /// A UAV resting `min_height_agl_m` above the ground at `xy`.
    pub fn new(world: &World, xy: Vec2, yaw_rad: f32, params: UavParams) -> Self {
        // Any slope is flown up: there is no ground to stand on.
        let controller = sliding_controller(0.05, std::f32::consts::FRAC_PI_2, None, None);
        Self {
            params,
            position_m: xy.extend(world.ground_height_m(xy) + params.min_height_agl_m),
            yaw_rad,
            gimbal_decline_rad: std::f32::consts::FRAC_PI_2,
            mover: Mover::new(controller, SharedShape::ball(params.radius_m)),
            ground: GroundMemo::default(),
        }
    }

    /// A UAV already airborne: hovering `altitude_agl_m` above the ground at `xy` (clamped
    /// to its ceiling), its gimbal `decline_rad` below the horizon.
    pub fn hovering(
        world: &World,
        xy: Vec2,
        altitude_agl_m: f32,
        yaw_rad: f32,
        decline_rad: f32,
        params: UavParams,
    ) -> Self {
        let mut uav = Self::new(world, xy, yaw_rad, params);
        let agl = altitude_agl_m.clamp(params.min_height_agl_m, params.max_altitude_m);
        uav.position_m.z = world.ground_height_m(xy) + agl;
        uav.gimbal_decline_rad = decline_rad;
        uav
    }

    /// Height above the ground below it, metres.
    pub fn height_agl_m(&self, world: &World) -> f32 {
        self.position_m.z - world.ground_height_m(self.position_m.truncate())
    }

    /// Yaws toward `yaw_rad` for `dt_s` at the yaw-rate limit; the caller turns only
    /// a hovering UAV (a moving one keeps the heading of travel).
    pub fn yaw_toward(&mut self, yaw_rad: f32, dt_s: f32) {
        if !(yaw_rad.is_finite() && dt_s.is_finite()) {
            return;
        }
        let err = wrap_angle(yaw_rad - self.yaw_rad);
        let max = self.params.max_yaw_rate_rps * dt_s.clamp(0.0, 1.0);
        self.yaw_rad = wrap_angle(self.yaw_rad + err.clamp(-max, max));
    }

    /// Flies toward `target_m` for `dt_s` within the speed limits; the target's height is
    /// clamped to [ground + min_height_agl_m, max_altitude_m above ground].
    pub fn fly_toward(&mut self, world: &World, target_m: Vec3, dt_s: f32) -> FlyReport {
        let dt = if dt_s.is_finite() {
            dt_s.clamp(0.0, 1.0)
        } else {
            0.0
        };
        if !target_m.is_finite() {
            return FlyReport {
                commanded_m: 0.0,
                moved_m: 0.0,
            };
        }
        let ground = self.ground.height_m(world, target_m.truncate());
        let z = target_m.z.clamp(
            ground + self.params.min_height_agl_m,
            ground + self.params.max_altitude_m,
        );
        let to = target_m.with_z(z) - self.position_m;
        let horizontal: Vec2 = to
            .truncate()
            .clamp_length_max(self.params.max_speed_mps * dt);
        let vertical = to.z.clamp(
            -self.params.max_climb_mps * dt,
            self.params.max_climb_mps * dt,
        );
        if horizontal.length_squared() > 1e-6 {
            let want = horizontal.y.atan2(horizontal.x);
            let err = wrap_angle(want - self.yaw_rad);
            let max = self.params.max_yaw_rate_rps * dt;
            self.yaw_rad = wrap_angle(self.yaw_rad + err.clamp(-max, max));
        }
        let desired = horizontal.extend(vertical);
        let (moved, _) = self.mover.move_by(world, self.position_m, desired, dt);
        self.position_m += moved;
        // The terrain is not among the controller's colliders: keep the body above it.
        let floor = self.ground.height_m(world, self.position_m.truncate()) + self.params.radius_m;
        self.position_m.z = self.position_m.z.max(floor);
        FlyReport {
            commanded_m: desired.length(),
            moved_m: moved.length(),
        }
    }
}
