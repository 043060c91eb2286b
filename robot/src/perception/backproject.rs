//! Back-projection of a detection box: a bearing ray through the box centre (reliable) and
//! a 3D point from the depth inside the box (unreliable far away: loose boxes take in the
//! background and stereo error grows with z^2). Sec. "Observation Model".

use glam::{Vec2, Vec3};

use super::{DepthImage, Detection};
use crate::camera::{pixel_ray_camera, Intrinsics};

/// What one detection says about where its object is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bearing {
    /// Camera position, world frame.
    pub origin_m: Vec3,
    /// Unit direction through the box centre, world frame.
    pub direction: Vec3,
    /// The depth-at-box point, if the box had valid depth.
    pub point_m: Option<Vec3>,
    /// Range to that point along the ray, metres.
    pub range_m: Option<f32>,
}

/// The bearing ray and depth point of `detection`, whose box is in the pixels of a camera
/// with `intrinsics`, using `depth` (taken from the same pose, at any resolution); `None`
/// for a box that is malformed or outside the image.
pub fn backproject(
    detection: &Detection,
    intrinsics: &Intrinsics,
    depth: &DepthImage,
) -> Option<Bearing> {
    let b = detection.bbox;
    if !b.is_valid()
        || !depth.pose.is_valid()
        || intrinsics.width_px == 0
        || intrinsics.height_px == 0
    {
        return None;
    }
    let centre = b.centre();
    let (w, h) = (intrinsics.width_px as f32, intrinsics.height_px as f32);
    if centre.x < 0.0 || centre.y < 0.0 || centre.x > w || centre.y > h {
        return None;
    }
    let origin_m = depth.pose.position_m();
    let direction = depth.pose.ray_world(intrinsics, centre);
    // The box in the depth image's pixels.
    let sx = depth.width() as f32 / w;
    let sy = depth.height() as f32 / h;
    let b = super::PixelBox {
        u0: b.u0 * sx,
        v0: b.v0 * sy,
        u1: b.u1 * sx,
        v1: b.v1 * sy,
    };
    let centre = b.centre();
    // Median depth over the whole box, as a detector's box is read: where the object
    // fills less than half its loose box (a far person, a post) the median is the
    // background's, the far-range error the paper measured (Sec. "Observation Model").
    let (u0, u1) = (b.u0, b.u1);
    let (v0, v1) = (b.v0, b.v1);
    let mut zs: Vec<f32> = Vec::new();
    let step_u = ((u1 - u0) / 8.0).max(0.5);
    let step_v = ((v1 - v0) / 8.0).max(0.5);
    let mut v = v0;
    while v <= v1 {
        let mut u = u0;
        while u <= u1 {
            if let Some(z) = depth.depth_at(u.max(0.0) as u32, v.max(0.0) as u32) {
                zs.push(z);
            }
            u += step_u;
        }
        v += step_v;
    }
    let (point_m, range_m) = if zs.is_empty() {
        (None, None)
    } else {
        zs.sort_by(f32::total_cmp);
        let z = zs[zs.len() / 2];
        let cam_dir = pixel_ray_camera(&depth.intrinsics, Vec2::new(centre.x, centre.y));
        let p = depth.pose.world_from_camera.transform_point3(cam_dir * z);
        (Some(p), Some(z * cam_dir.length()))
    };
    Some(Bearing {
        origin_m,
        direction,
        point_m,
        range_m,
    })
}
