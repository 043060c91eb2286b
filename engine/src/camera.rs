//! The paper's pinhole camera, shared by both robots (Sec. "The Scale Law").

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
