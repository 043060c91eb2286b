//! Camera poses and the projection (from `heroic_robot::camera`), and where each robot's
//! camera is mounted.

pub use heroic_robot::camera::{
    clip_from_camera, pixel_ray_camera, project, CameraPose, NEAR_M, UGV_CAMERA_DECLINE_RAD,
};

/// The UAV's gimballed camera: at the body, looking along its heading, tilted by the gimbal.
pub fn uav_camera(uav: &crate::world::Uav) -> CameraPose {
    CameraPose::from_yaw_decline(uav.position_m, uav.yaw_rad, uav.gimbal_decline_rad)
}

/// The UGV's body camera at a legged robot's head height, looking ahead and slightly down.
pub fn ugv_camera(ugv: &crate::world::Ugv) -> CameraPose {
    CameraPose::from_yaw_decline(
        ugv.camera_position_m(),
        ugv.heading_rad,
        UGV_CAMERA_DECLINE_RAD,
    )
}
