//! The RGB-D camera's depth model: the renderer's exact depth with the error of the
//! robot's stereo camera ([`StereoModel::D455`], a D455-class active stereo pair:
//! sigma_z = z^2 sigma_d / (f b) = 1.3 mm z^2 per metre), no return outside its range
//! (0.52-61.75 m). The error is correlated as stereo matching errors are: 81% of its
//! variance is shared over 32x32-pixel patches of a frame, so a box's median depth does not
//! average it away, and each frame draws afresh. The noise is a pure function of (seed,
//! pixel). Lite mode's ray-cast depth takes the same noise ([`FrameNoise`]).
//!
//! The paper's large far-range back-projection error is not this sensor noise: it comes
//! from where a loose box's depth is read (the background behind a far object), which the
//! robot's back-projection keeps.

use std::sync::Arc;

use heroic_robot::camera::Intrinsics;
use heroic_robot::perception::{DepthImage, StereoModel};

use crate::render::Frame;

/// The depth sensor's error model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthNoise {
    /// The stereo camera: its error law, range and error correlation.
    pub stereo: StereoModel,
}

impl Default for DepthNoise {
    fn default() -> Self {
        Self {
            stereo: StereoModel::D455,
        }
    }
}

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A standard normal for (seed, pixel), by hashing.
fn pixel_normal(seed: u64, pixel: u64) -> f32 {
    let h1 = mix(seed ^ pixel.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let h2 = mix(h1 ^ 0xD1B5_4A32_D192_ED03);
    let u1 = ((h1 >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let u2 = (h2 >> 11) as f64 / (1u64 << 53) as f64;
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}

/// A cheap approximately normal draw for (seed, pixel): the Irwin-Hall sum of four 16-bit
/// uniforms from one hash, scaled to unit variance.
fn pixel_normal_fast(seed: u64, pixel: u64) -> f32 {
    let h = mix(seed ^ pixel.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let sum: u32 = (0..4).map(|k| ((h >> (16 * k)) & 0xFFFF) as u32).sum();
    (sum as f32 / 65535.0 - 2.0) * 1.732_050_8
}

/// One frame's stereo noise over a depth image of any resolution: the shared draw of each
/// patch (the model's patch, in the camera's pixels, scaled to the image's) and a fresh
/// draw per pixel.
pub struct FrameNoise {
    stereo: StereoModel,
    seed: u64,
    width_px: u32,
    /// A patch's size in the image's pixels, (u, v).
    patch_px: (f32, f32),
    patches_per_row: u32,
    patch_noise: Vec<f32>,
}

impl FrameNoise {
    /// The noise of frame `seed` for a `width_px` x `height_px` image of a camera of
    /// `camera` intrinsics (the same field of view).
    pub fn new(
        stereo: &StereoModel,
        seed: u64,
        width_px: u32,
        height_px: u32,
        camera: &Intrinsics,
    ) -> Self {
        let patch = stereo.patch_px.max(1) as f32;
        let patch_px = (
            (patch * width_px as f32 / camera.width_px.max(1) as f32).max(1.0),
            (patch * height_px as f32 / camera.height_px.max(1) as f32).max(1.0),
        );
        let patches_per_row = (width_px as f32 / patch_px.0).ceil() as u32;
        let patches_per_col = (height_px as f32 / patch_px.1).ceil() as u32;
        let patch_noise = (0..u64::from(patches_per_row * patches_per_col))
            .map(|t| pixel_normal(seed ^ 0x7469_6c65, t))
            .collect();
        Self {
            stereo: *stereo,
            seed,
            width_px: width_px.max(1),
            patch_px,
            patches_per_row,
            patch_noise,
        }
    }

    /// The sensor's reading of exact z-depth `z_m` at pixel index `i` (row-major): the
    /// noisy depth, or 0 for no return (none there, or out of the camera's range).
    pub fn read(&self, i: usize, z_m: f32) -> f32 {
        // Out of range covers no return (0), NaN and infinity.
        if !self.stereo.in_range(z_m) {
            return 0.0;
        }
        let (u, v) = (i as u32 % self.width_px, i as u32 / self.width_px);
        let t = (v as f32 / self.patch_px.1) as u32 * self.patches_per_row
            + (u as f32 / self.patch_px.0) as u32;
        let shared = self.patch_noise.get(t as usize).copied().unwrap_or(0.0);
        let rho = self.stereo.shared_variance_fraction.clamp(0.0, 1.0);
        let n = rho.sqrt() * shared + (1.0 - rho).sqrt() * pixel_normal_fast(self.seed, i as u64);
        let noisy = z_m + self.stereo.sigma_z_m(z_m) * n;
        if noisy > 0.05 {
            noisy
        } else {
            0.0
        }
    }
}

/// The sensor's reading of a rendered frame; `seed` identifies the frame.
pub fn sense(frame: &Frame, noise: &DepthNoise, seed: u64) -> DepthImage {
    let k = frame.intrinsics;
    let field = FrameNoise::new(&noise.stereo, seed, frame.width(), frame.height(), &k);
    let depth_m: Arc<[f32]> = frame
        .depth_m
        .iter()
        .enumerate()
        .map(|(i, &z)| field.read(i, z))
        .collect();
    DepthImage {
        intrinsics: k,
        pose: frame.pose,
        depth_m,
        sigma_k_per_m: noise.stereo.k_per_m(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_noise_is_standard_normal_and_repeatable() {
        let n = 20_000;
        let xs: Vec<f32> = (0..n).map(|i| pixel_normal(7, i)).collect();
        let mean = xs.iter().sum::<f32>() / n as f32;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / n as f32;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
        assert_eq!(pixel_normal(7, 5), pixel_normal(7, 5));
        assert_ne!(pixel_normal(7, 5), pixel_normal(8, 5));
        let ys: Vec<f32> = (0..n).map(|i| pixel_normal_fast(7, i)).collect();
        let mean = ys.iter().sum::<f32>() / n as f32;
        let var = ys.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / n as f32;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    /// Over many frames a return's error has the model's sigma at its depth, the share the
    /// model states is common to a patch, and nothing comes back out of range.
    #[test]
    fn frame_noise_has_the_stereo_models_sigma_and_correlation() {
        let m = StereoModel::D455;
        let k = Intrinsics::PAPER;
        let z = 20.0;
        let (mut sum_a, mut sum_aa, mut sum_ab, mut sum_cc) = (0.0f64, 0.0, 0.0, 0.0);
        let frames = 4000;
        for f in 0..frames {
            let noise = FrameNoise::new(&m, f, 640, 480, &k);
            // Pixels 0 and 5 share a patch; pixel 100 is in another.
            let a = f64::from(noise.read(0, z) - z);
            let b = f64::from(noise.read(5, z) - z);
            let c = f64::from(noise.read(100, z) - z);
            sum_a += a;
            sum_aa += a * a;
            sum_ab += a * b;
            sum_cc += a * c;
        }
        let n = f64::from(frames as u32);
        let sigma = f64::from(m.sigma_z_m(z));
        let sd = (sum_aa / n).sqrt();
        assert!((sum_a / n).abs() < 0.05 * sigma, "bias {}", sum_a / n);
        assert!((sd / sigma - 1.0).abs() < 0.05, "sd {sd} vs {sigma}");
        let shared = sum_ab / n / (sigma * sigma);
        assert!((shared - 0.81).abs() < 0.06, "shared {shared}");
        assert!((sum_cc / n / (sigma * sigma)).abs() < 0.06);
        let noise = FrameNoise::new(&m, 1, 640, 480, &k);
        assert_eq!(noise.read(0, 0.3), 0.0);
        assert_eq!(noise.read(0, 70.0), 0.0);
        assert!(noise.read(0, 0.6) > 0.0);
        // A coarse image's patch covers the same share of the field of view.
        let coarse = FrameNoise::new(&m, 1, 64, 48, &k);
        assert_eq!(coarse.patch_px, (3.2, 3.2));
    }
}
