//! The paper's pinhole camera, shared by both robots (Sec. "The Scale Law"), and camera
//! poses with the projection the renderer and perception share.
//!
//! The camera frame is OpenCV's: x right, y down, z forward. A pixel (u, v) in continuous
//! image coordinates (pixel i covers [i, i + 1)) looks along
//! `((u - c_x) / f_x, (v - c_y) / f_y, 1)` in the camera frame.

use glam::{Affine3A, Mat3A, Mat4, Vec2, Vec3, Vec3A, Vec4};
use serde::{Deserialize, Serialize};

/// Pinhole intrinsics in pixels. The paper's runtime camera is 640x480 with
/// f_y = 244.3 px (vertical field of view about 89 deg).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Image width in pixels.
    pub width_px: u32,
    /// Image height in pixels.
    pub height_px: u32,
    /// Horizontal focal length in pixels.
    pub fx_px: f32,
    /// Vertical focal length in pixels.
    pub fy_px: f32,
    /// Principal point, x, in pixels.
    pub cx_px: f32,
    /// Principal point, y, in pixels.
    pub cy_px: f32,
}

impl Intrinsics {
    /// The paper's camera: 640x480, f_y = 244.3 px, square pixels, centred principal point.
    pub const PAPER: Self = Self {
        width_px: 640,
        height_px: 480,
        fx_px: 244.3,
        fy_px: 244.3,
        cx_px: 320.0,
        cy_px: 240.0,
    };

    /// The vertical field of view phi, in radians.
    pub fn vertical_fov_rad(&self) -> f32 {
        2.0 * (0.5 * self.height_px as f32 / self.fy_px).atan()
    }

    /// The horizontal field of view, in radians.
    pub fn horizontal_fov_rad(&self) -> f32 {
        2.0 * (0.5 * self.width_px as f32 / self.fx_px).atan()
    }

    /// The same camera at another resolution, keeping the field of view (for cheaper
    /// renders). Pixel extents scale with the height ratio.
    pub fn at_resolution(&self, width_px: u32, height_px: u32) -> Self {
        let sx = width_px as f32 / self.width_px as f32;
        let sy = height_px as f32 / self.height_px as f32;
        Self {
            width_px,
            height_px,
            fx_px: self.fx_px * sx,
            fy_px: self.fy_px * sy,
            cx_px: self.cx_px * sx,
            cy_px: self.cy_px * sy,
        }
    }

    /// Pixel height subtended by an upright extent `height_m` at slant range `range_m`
    /// (paper Eq. px: px(R) = f_y h_vis / R).
    pub fn pixel_extent(&self, height_m: f32, range_m: f32) -> f32 {
        if range_m <= 0.0 {
            return f32::INFINITY;
        }
        self.fy_px * height_m / range_m
    }
}

impl Default for Intrinsics {
    fn default() -> Self {
        Self::PAPER
    }
}

/// The near clipping distance, metres.
pub const NEAR_M: f32 = 0.05;

/// The UGV body camera's tilt below the horizon, radians (8 deg: sees the ground ahead
/// from about 5 m while keeping the horizon in frame).
pub const UGV_CAMERA_DECLINE_RAD: f32 = 8.0 * std::f32::consts::PI / 180.0;

/// Where a camera is and where it looks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraPose {
    /// The camera-to-world transform.
    pub world_from_camera: Affine3A,
}

impl CameraPose {
    /// A camera at `position_m` with heading `yaw_rad` (about +z from +x) tilted
    /// `decline_rad` below the horizon (pi/2 looks straight down).
    pub fn from_yaw_decline(position_m: Vec3, yaw_rad: f32, decline_rad: f32) -> Self {
        let (sy, cy) = yaw_rad.sin_cos();
        let (sd, cd) = decline_rad.sin_cos();
        let forward = Vec3::new(cy * cd, sy * cd, -sd);
        let right = Vec3::new(sy, -cy, 0.0);
        let down = forward.cross(right);
        Self {
            world_from_camera: Affine3A::from_mat3_translation(
                glam::Mat3::from_cols(right, down, forward),
                position_m,
            ),
        }
    }

    /// The camera's position, world frame, metres.
    pub fn position_m(&self) -> Vec3 {
        self.world_from_camera.translation.into()
    }

    /// The optical axis, world frame.
    pub fn forward(&self) -> Vec3 {
        self.world_from_camera.matrix3.z_axis.into()
    }

    /// The world-to-camera transform.
    pub fn camera_from_world(&self) -> Affine3A {
        self.world_from_camera.inverse()
    }

    /// The unit ray through continuous pixel coordinates `px`, world frame.
    pub fn ray_world(&self, intrinsics: &Intrinsics, px: Vec2) -> Vec3 {
        let d = pixel_ray_camera(intrinsics, px);
        (self.world_from_camera.matrix3 * Vec3A::from(d))
            .normalize()
            .into()
    }

    /// Whether the pose is finite and its rotation orthonormal.
    pub fn is_valid(&self) -> bool {
        let m: Mat3A = self.world_from_camera.matrix3;
        self.world_from_camera.is_finite() && (m.determinant() - 1.0).abs() < 1e-3
    }
}

/// The (unnormalized) camera-frame direction through continuous pixel coordinates `px`;
/// its z component is 1, so `depth * dir` is the camera-frame point at that z-depth.
pub fn pixel_ray_camera(intrinsics: &Intrinsics, px: Vec2) -> Vec3 {
    Vec3::new(
        (px.x - intrinsics.cx_px) / intrinsics.fx_px,
        (px.y - intrinsics.cy_px) / intrinsics.fy_px,
        1.0,
    )
}

/// clip_from_camera for wgpu: reverse-Z with an infinite far plane (depth = near / z), and
/// image y down mapped to clip y up.
pub fn clip_from_camera(intrinsics: &Intrinsics) -> Mat4 {
    let w = intrinsics.width_px as f32;
    let h = intrinsics.height_px as f32;
    Mat4::from_cols(
        Vec4::new(2.0 * intrinsics.fx_px / w, 0.0, 0.0, 0.0),
        Vec4::new(0.0, -2.0 * intrinsics.fy_px / h, 0.0, 0.0),
        Vec4::new(
            2.0 * intrinsics.cx_px / w - 1.0,
            1.0 - 2.0 * intrinsics.cy_px / h,
            0.0,
            1.0,
        ),
        Vec4::new(0.0, 0.0, NEAR_M, 0.0),
    )
}

/// Projects a world point to continuous pixel coordinates and its z-depth, if in front.
pub fn project(
    pose: &CameraPose,
    intrinsics: &Intrinsics,
    point_world: Vec3,
) -> Option<(Vec2, f32)> {
    project_camera(
        intrinsics,
        pose.camera_from_world().transform_point3(point_world),
    )
}

/// [`project`] for a point already in the camera frame (when many points share a pose,
/// its `camera_from_world` is inverted once).
pub fn project_camera(intrinsics: &Intrinsics, p: Vec3) -> Option<(Vec2, f32)> {
    if p.z <= NEAR_M {
        return None;
    }
    let u = intrinsics.fx_px * p.x / p.z + intrinsics.cx_px;
    let v = intrinsics.fy_px * p.y / p.z + intrinsics.cy_px;
    Some((Vec2::new(u, v), p.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_fov_is_about_89_degrees() {
        let fov_deg = Intrinsics::PAPER.vertical_fov_rad().to_degrees();
        assert!((fov_deg - 88.98).abs() < 0.05, "{fov_deg}");
    }

    #[test]
    fn rescale_keeps_fov() {
        let half = Intrinsics::PAPER.at_resolution(320, 240);
        assert!((half.vertical_fov_rad() - Intrinsics::PAPER.vertical_fov_rad()).abs() < 1e-6);
    }
}

#[cfg(test)]
mod pose_tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn nadir_camera_looks_down() {
        let pose = CameraPose::from_yaw_decline(
            Vec3::new(0.0, 0.0, 10.0),
            0.3,
            std::f32::consts::FRAC_PI_2,
        );
        assert!((pose.forward() - Vec3::NEG_Z).length() < 1e-6);
        assert!(pose.is_valid());
    }

    #[test]
    fn projection_round_trips_through_the_pixel_ray() {
        let k = Intrinsics::PAPER;
        let pose = CameraPose::from_yaw_decline(Vec3::new(1.0, 2.0, 3.0), 0.7, 0.4);
        let p = Vec3::new(12.0, 9.0, 0.5);
        let (px, depth) = project(&pose, &k, p).unwrap();
        let ray = pose.ray_world(&k, px);
        let along = (p - pose.position_m()).dot(ray);
        assert!((pose.position_m() + ray * along - p).length() < 1e-3);
        let dir = pixel_ray_camera(&k, px);
        assert!((depth * dir.length() - along).abs() < 1e-3);
    }

    #[test]
    fn clip_matrix_matches_projection() {
        let k = Intrinsics::PAPER;
        let m = clip_from_camera(&k);
        let p = Vec3::new(0.3, -0.2, 4.0);
        let c = m * p.extend(1.0);
        let ndc = c.truncate() / c.w;
        let u = (ndc.x + 1.0) * 0.5 * k.width_px as f32;
        let v = (1.0 - ndc.y) * 0.5 * k.height_px as f32;
        assert!((u - (k.fx_px * p.x / p.z + k.cx_px)).abs() < 1e-3);
        assert!((v - (k.fy_px * p.y / p.z + k.cy_px)).abs() < 1e-3);
        assert!((ndc.z - NEAR_M / p.z).abs() < 1e-6);
    }
}
