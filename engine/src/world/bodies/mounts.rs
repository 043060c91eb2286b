//! Where each robot's camera is mounted: the pose a frame is rendered from
//! ([`Uav::camera_pose`], [`Ugv::camera_pose`]).

use glam::Vec3;

use super::{Uav, Ugv};
use crate::camera::{CameraPose, UGV_CAMERA_DECLINE_RAD};

impl Uav {
    /// The UAV's gimballed camera: at the body, looking along its heading, tilted by the
    /// gimbal.
    pub fn camera_pose(&self) -> CameraPose {
        CameraPose::from_yaw_decline(self.position_m, self.yaw_rad, self.gimbal_decline_rad)
    }
}

impl Ugv {
    /// The camera's position, world frame, metres.
    pub fn camera_position_m(&self) -> Vec3 {
        self.position_m + Vec3::Z * self.params.camera_height_m
    }

    /// The UGV's body camera at a legged robot's head height, looking ahead and slightly
    /// down.
    pub fn camera_pose(&self) -> CameraPose {
        CameraPose::from_yaw_decline(
            self.camera_position_m(),
            self.heading_rad,
            UGV_CAMERA_DECLINE_RAD,
        )
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use super::*;
    use crate::scene::Tier;
    use crate::world::{UavParams, UgvParams};

    #[test]
    fn a_nadir_gimbal_looks_straight_down_from_the_body() {
        let (_, world) = crate::world::test_world(Tier::Standard, 0);
        let uav = Uav::hovering(
            &world,
            Vec2::new(3.0, -2.0),
            12.0,
            0.4,
            std::f32::consts::FRAC_PI_2,
            UavParams::default(),
        );
        let pose = uav.camera_pose();
        assert_eq!(pose.position_m(), uav.position_m);
        assert!(
            pose.forward().distance(-Vec3::Z) < 1e-5,
            "{}",
            pose.forward()
        );
    }

    #[test]
    fn the_ugv_camera_sits_at_head_height_looking_ahead_and_down() {
        let (_, world) = crate::world::test_world(Tier::Standard, 0);
        let heading_rad = 0.7;
        let ugv = Ugv::new(
            &world,
            Vec2::new(-4.0, 5.0),
            heading_rad,
            UgvParams::default(),
        );
        let pose = ugv.camera_pose();
        let above_m = pose.position_m() - ugv.position_m;
        assert_eq!(above_m.truncate(), Vec2::ZERO);
        assert!(
            (above_m.z - ugv.params.camera_height_m).abs() < 1e-5,
            "{above_m}"
        );
        let forward = pose.forward();
        assert!(forward.z < 0.0, "{forward}");
        let ahead = Vec2::from_angle(heading_rad);
        assert!(
            forward.truncate().normalize().distance(ahead) < 1e-5,
            "{forward}"
        );
        assert!(
            (forward.z + UGV_CAMERA_DECLINE_RAD.sin()).abs() < 1e-5,
            "{forward}"
        );
    }
}
