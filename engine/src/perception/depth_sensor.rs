//! The RGB-D camera's depth model: the renderer's exact depth with a stereo sensor's error,
//! sigma_z = k z^2, and no return beyond its range. k = 0.02 /m (f = 244 px, a 5 cm
//! baseline and 0.24 px disparity noise, correlated over 32 px tiles as stereo matching
//! errors are) gives 0.5 m at 5 m, 2 m at 10 m and 18 m at 30 m: with loose boxes this
//! reproduces the paper's pattern of far back-projections (bearing good, range bad) while
//! close range stays accurate. The noise is a pure function of (seed, pixel).

use std::sync::Arc;

use heroic_robot::perception::DepthImage;

use crate::render::Frame;

/// The depth sensor's error model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthNoise {
    /// sigma_z = k z^2, per metre.
    pub k_per_m: f32,
    /// Beyond this z-depth the sensor returns nothing, metres.
    pub max_range_m: f32,
    /// Side of the square tiles whose stereo error is shared, pixels: matching errors
    /// are correlated over a patch, so a box's median depth does not average them away.
    pub tile_px: u32,
}

impl Default for DepthNoise {
    fn default() -> Self {
        Self {
            k_per_m: 0.02,
            max_range_m: 80.0,
            tile_px: 32,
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

/// The sensor's reading of a rendered frame; `seed` identifies the frame.
pub fn sense(frame: &Frame, noise: &DepthNoise, seed: u64) -> DepthImage {
    let w = frame.width().max(1);
    let tile = noise.tile_px.max(1);
    let tiles_per_row = w.div_ceil(tile);
    let tiles_per_col = frame.height().max(1).div_ceil(tile);
    let tile_noise: Vec<f32> = (0..u64::from(tiles_per_row * tiles_per_col))
        .map(|t| pixel_normal(seed ^ 0x7469_6c65, t))
        .collect();
    let depth_m: Arc<[f32]> = frame
        .depth_m
        .iter()
        .enumerate()
        .map(|(i, &z)| {
            if !(z > 0.0 && z.is_finite()) || z > noise.max_range_m {
                return 0.0;
            }
            let (u, v) = (i as u32 % w, i as u32 / w);
            let t = ((v / tile) * tiles_per_row + u / tile) as usize;
            let shared = tile_noise.get(t).copied().unwrap_or(0.0);
            let n = 0.9 * shared + 0.44 * pixel_normal_fast(seed, i as u64);
            let noisy = z + noise.k_per_m * z * z * n;
            if noisy > 0.05 {
                noisy
            } else {
                0.0
            }
        })
        .collect();
    DepthImage {
        intrinsics: frame.intrinsics,
        pose: frame.pose,
        depth_m,
        sigma_k_per_m: noise.k_per_m,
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
}
