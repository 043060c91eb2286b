//! Camera poses and the projection (from `heroic_robot::camera`). Where each robot's camera
//! is mounted is the body's (`Uav::camera_pose` and `Ugv::camera_pose`, in `world`).

pub use heroic_robot::camera::{
    clip_from_camera, pixel_ray_camera, project, CameraPose, NEAR_M, UGV_CAMERA_DECLINE_RAD,
};
