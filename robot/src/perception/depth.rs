//! A depth image as the robot's RGB-D camera gives it: z-depth per pixel in metres, 0 for
//! no return, with the pose and intrinsics it was taken with.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::camera::{pixel_ray_camera, CameraPose, Intrinsics};

/// A depth image as the robot's sensor gives it.
#[derive(Clone, Debug)]
pub struct DepthImage {
    /// The camera model.
    pub intrinsics: Intrinsics,
    /// Where the camera was.
    pub pose: CameraPose,
    /// z-depth per pixel, metres; 0 = no return.
    pub depth_m: Arc<[f32]>,
    /// The sensor's stated error, sigma_z = k z^2, per metre (0 for an exact sensor): what
    /// the robot's calibration says of its camera, not the error of any one image.
    pub sigma_k_per_m: f32,
}

impl DepthImage {
    /// The stated z-error at z-depth `z_m`, metres.
    pub fn sigma_at_m(&self, z_m: f32) -> f32 {
        self.sigma_k_per_m * z_m * z_m
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.intrinsics.width_px
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.intrinsics.height_px
    }

    /// z-depth at (u, v), or `None` for a hole.
    pub fn depth_at(&self, u: u32, v: u32) -> Option<f32> {
        if u >= self.width() || v >= self.height() {
            return None;
        }
        let z = *self.depth_m.get((v * self.width() + u) as usize)?;
        (z > 0.0 && z.is_finite()).then_some(z)
    }

    /// The world point seen at pixel (u, v), or `None` for a hole.
    pub fn point_at(&self, u: u32, v: u32) -> Option<Vec3> {
        let z = self.depth_at(u, v)?;
        let dir = pixel_ray_camera(&self.intrinsics, Vec2::new(u as f32 + 0.5, v as f32 + 0.5));
        Some(self.pose.world_from_camera.transform_point3(dir * z))
    }
}
