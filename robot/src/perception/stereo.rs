//! The depth camera's datasheet model: an active stereo pair of the Intel RealSense D455
//! class, whose z-error grows with the square of depth, sigma_z = z^2 sigma_d / (f b).
//! These are the robot's own knowledge of its sensor: the simulation draws its depth noise
//! from the same numbers ([`StereoModel::D455`]) and the height map fuses returns by them.
//!
//! The numbers: baseline b = 95 mm (D455 datasheet); f = 650 px, the focal length of the
//! D455's 1280x720 depth stream (its 58 deg vertical field of view over 720 rows); a
//! subpixel disparity error sigma_d = 0.08 px RMS (Intel's figure for a textured scene, the
//! D400 tuning guide's "typical subpixel RMS"); the error is the stereo pair's, not the
//! rendered camera's raster, so f is the depth stream's, not the 244 px of the RGB camera
//! the depth is aligned to. That gives sigma_z = 1.3 mm z^2 per metre: 2 cm at 4 m (the
//! datasheet's "< 2% at 4 m" is the conservative bound), 13 cm at 10 m, 53 cm at 20 m,
//! 1.2 m at 30 m. The range runs from the D455's min-Z, 0.52 m, to the depth at one pixel
//! of disparity, f b / 1 px = 61.75 m (beyond it the matcher returns nothing useful).
//! Stereo matching errors are correlated over the matching window: a share of the variance
//! is common to the returns of one patch of one frame and averages away only over frames.

/// An active stereo depth camera's error model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoModel {
    /// The stereo baseline b, metres.
    pub baseline_m: f32,
    /// The depth stream's focal length f, pixels.
    pub focal_px: f32,
    /// The subpixel disparity error sigma_d, RMS pixels.
    pub disparity_sigma_px: f32,
    /// No return nearer than this z-depth, metres (the camera's min-Z).
    pub min_range_m: f32,
    /// The smallest disparity the camera reports, pixels: no return beyond f b / this.
    pub min_disparity_px: f32,
    /// The share of a return's error variance common to one patch of one frame (stereo
    /// matching errors are correlated over the matching window), 0-1.
    pub shared_variance_fraction: f32,
    /// Side of the square image patch whose error is shared, in the depth stream's pixels
    /// at the rendered camera's resolution (640 wide).
    pub patch_px: u32,
}

/// The D455's stereo baseline, metres (datasheet).
pub const D455_BASELINE_M: f32 = 0.095;
/// The D455 1280x720 depth stream's focal length, pixels (58 deg over 720 rows).
pub const D455_FOCAL_PX: f32 = 650.0;
/// The D455's subpixel disparity error, RMS pixels (Intel's typical figure).
pub const D455_DISPARITY_SIGMA_PX: f32 = 0.08;
/// The D455's min-Z at full resolution, metres (datasheet).
pub const D455_MIN_RANGE_M: f32 = 0.52;
/// The smallest disparity the model returns, pixels.
pub const D455_MIN_DISPARITY_PX: f32 = 1.0;
/// The share of a return's error variance common to one patch of one frame.
pub const D455_SHARED_VARIANCE_FRACTION: f32 = 0.81;
/// The side of the patch sharing an error, camera pixels (640 wide).
pub const D455_PATCH_PX: u32 = 32;

impl StereoModel {
    /// An Intel RealSense D455-class camera (see the module's doc for each number).
    pub const D455: Self = Self {
        baseline_m: D455_BASELINE_M,
        focal_px: D455_FOCAL_PX,
        disparity_sigma_px: D455_DISPARITY_SIGMA_PX,
        min_range_m: D455_MIN_RANGE_M,
        min_disparity_px: D455_MIN_DISPARITY_PX,
        shared_variance_fraction: D455_SHARED_VARIANCE_FRACTION,
        patch_px: D455_PATCH_PX,
    };

    /// k in sigma_z = k z^2, per metre: sigma_d / (f b).
    pub fn k_per_m(&self) -> f32 {
        self.disparity_sigma_px / (self.focal_px * self.baseline_m).max(f32::MIN_POSITIVE)
    }

    /// The z-error (one sigma) of a return at z-depth `range_m`, metres.
    pub fn sigma_z_m(&self, range_m: f32) -> f32 {
        self.k_per_m() * range_m * range_m
    }

    /// The farthest z-depth the camera returns, metres: f b / the smallest disparity.
    pub fn max_range_m(&self) -> f32 {
        self.focal_px * self.baseline_m / self.min_disparity_px.max(f32::MIN_POSITIVE)
    }

    /// Whether the camera gives a return at z-depth `range_m`.
    pub fn in_range(&self, range_m: f32) -> bool {
        range_m >= self.min_range_m && range_m <= self.max_range_m()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_d455_error_follows_the_stereo_law() {
        let m = StereoModel::D455;
        // sigma_z = z^2 sigma_d / (f b): 0.08 / (650 * 0.095) = 1.296e-3 per metre.
        assert!((m.k_per_m() - 1.2955e-3).abs() < 1e-6, "{}", m.k_per_m());
        // Under the datasheet's 2% at 4 m; 0.52 m at 20 m.
        assert!(m.sigma_z_m(4.0) < 0.02 * 4.0);
        assert!((m.sigma_z_m(20.0) - 0.518).abs() < 0.01);
        // Doubling the range quadruples the error.
        assert!((m.sigma_z_m(30.0) / m.sigma_z_m(15.0) - 4.0).abs() < 1e-4);
        assert!((m.max_range_m() - 61.75).abs() < 1e-3);
        assert!(m.in_range(0.6) && m.in_range(61.0));
        assert!(!m.in_range(0.4) && !m.in_range(62.0));
    }
}
