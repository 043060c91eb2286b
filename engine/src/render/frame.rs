//! A rendered frame on the CPU: colour, linear depth in metres and instance ids, with the
//! pose and intrinsics it was taken with; and pictures of it for a person to look at.

use std::path::Path;

use glam::Vec2;
use serde::{Deserialize, Serialize};

use super::camera::CameraPose;
use super::instances::{SKY_ID, TERRAIN_ID};
use crate::camera::Intrinsics;
use crate::draw::{Canvas, Rgba};
use crate::error::Result;

/// One camera's frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// The camera model.
    pub intrinsics: Intrinsics,
    /// Where the camera was.
    pub pose: CameraPose,
    /// sRGB colour, RGBA8, row-major from the top-left.
    pub colour_rgba8: Vec<u8>,
    /// z-depth along the optical axis, metres; 0 where nothing was hit.
    pub depth_m: Vec<f32>,
    /// Instance id per pixel: the entity id, [`SKY_ID`] or [`TERRAIN_ID`].
    pub ids: Vec<u32>,
}

/// The farthest depth a 16-bit millimetre image holds, metres.
pub const DEPTH_MM_MAX_M: f32 = 65.535;

/// One depth sample as 16-bit millimetres (0: no return, not finite, or beyond
/// [`DEPTH_MM_MAX_M`]).
pub fn depth_to_mm(z_m: f32) -> u16 {
    if z_m.is_finite() && z_m > 0.0 && z_m <= DEPTH_MM_MAX_M {
        round_half_up(z_m * 1000.0).min(u32::from(u16::MAX)) as u16
    } else {
        0
    }
}

/// `x.round()` for `0 <= x < 2^24`, without the libm call `round` is on x86-64 and without
/// a branch (a recording converts a frame's every pixel). Exact: below 1 the fraction is `x` itself,
/// and from 1 on `x - floor(x)` is exact (Sterbenz), so a half rounds up as `round` does.
fn round_half_up(x: f32) -> u32 {
    let floor = x as u32;
    // Branch-free: the fraction is as likely below a half as above.
    floor + u32::from(x - floor as f32 >= 0.5)
}

impl Frame {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.intrinsics.width_px
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.intrinsics.height_px
    }

    fn index(&self, u: u32, v: u32) -> Option<usize> {
        (u < self.width() && v < self.height()).then(|| (v * self.width() + u) as usize)
    }

    /// Depth at pixel (u, v), metres (0 = no return).
    pub fn depth_at(&self, u: u32, v: u32) -> Option<f32> {
        self.index(u, v).and_then(|i| self.depth_m.get(i).copied())
    }

    /// Depth as 16-bit millimetres, ROS's `16UC1` convention: 0 for no return and for
    /// anything beyond [`DEPTH_MM_MAX_M`] (65.535 m), rounded to the nearest millimetre.
    pub fn depth_mm(&self) -> Vec<u16> {
        self.depth_m.iter().map(|z| depth_to_mm(*z)).collect()
    }

    /// Instance id at pixel (u, v).
    pub fn id_at(&self, u: u32, v: u32) -> Option<u32> {
        self.index(u, v).and_then(|i| self.ids.get(i).copied())
    }

    /// The distance along pixel (u, v)'s ray to what it shows (the depth converted from
    /// z-depth to range), metres.
    pub fn range_at(&self, u: u32, v: u32) -> Option<f32> {
        let z = self.depth_at(u, v)?;
        let dir = super::camera::pixel_ray_camera(
            &self.intrinsics,
            Vec2::new(u as f32 + 0.5, v as f32 + 0.5),
        );
        Some(z * dir.length())
    }

    /// Writes `color.png`, `depth.png` (colour-mapped, with its metre scale) and `ids.png`
    /// into `dir`.
    pub fn save_pictures(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|source| crate::error::InputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        self.colour_picture()?.save_png(&dir.join("color.png"))?;
        self.depth_picture()?.save_png(&dir.join("depth.png"))?;
        self.ids_picture()?.save_png(&dir.join("ids.png"))
    }

    /// The colour image.
    pub fn colour_picture(&self) -> Result<Canvas> {
        let mut c = Canvas::new(self.width(), self.height(), Rgba::rgb(0, 0, 0))?;
        for (i, px) in self.colour_rgba8.chunks_exact(4).enumerate() {
            let (u, v) = (i as u32 % self.width(), i as u32 / self.width());
            c.put(u, v, Rgba([px[0], px[1], px[2], 255]));
        }
        Ok(c)
    }

    /// Depth as a colour map (turbo-like, near = red, far = blue; black = no return), with
    /// a metre scale bar along the bottom.
    pub fn depth_picture(&self) -> Result<Canvas> {
        let bar = 40;
        let (w, h) = (self.width(), self.height());
        let mut c = Canvas::new(w, h + bar, Rgba::rgb(20, 20, 24))?;
        let max = self
            .depth_m
            .iter()
            .copied()
            .filter(|d| *d > 0.0 && d.is_finite())
            .fold(0.0_f32, f32::max)
            .max(1.0);
        let scale_max = nice_ceiling(max);
        for (i, d) in self.depth_m.iter().enumerate() {
            let (u, v) = (i as u32 % w, i as u32 / w);
            let colour = if *d > 0.0 && d.is_finite() {
                depth_colour(d / scale_max)
            } else {
                Rgba::rgb(0, 0, 0)
            };
            c.put(u, v, colour);
        }
        let x0 = 10.0;
        let width = w as f32 - 20.0;
        let steps = 64;
        for k in 0..steps {
            let t = k as f32 / steps as f32;
            c.rect(
                x0 + t * width,
                h as f32 + 6.0,
                width / steps as f32 + 1.0,
                10.0,
                depth_colour(t),
            );
        }
        for k in 0..=4 {
            let t = k as f32 / 4.0;
            let label = format!("{:.0} m", t * scale_max);
            c.text(
                x0 + t * (width - 30.0),
                h as f32 + 22.0,
                &label,
                1,
                Rgba::rgb(230, 230, 230),
            );
        }
        Ok(c)
    }

    /// The id buffer with one colour per instance (terrain dark green, sky black).
    pub fn ids_picture(&self) -> Result<Canvas> {
        let mut c = Canvas::new(self.width(), self.height(), Rgba::rgb(0, 0, 0))?;
        for (i, id) in self.ids.iter().enumerate() {
            let (u, v) = (i as u32 % self.width(), i as u32 / self.width());
            c.put(u, v, id_colour(*id));
        }
        Ok(c)
    }
}

/// A round number at or above `x` for scale bars.
fn nice_ceiling(x: f32) -> f32 {
    let p = 10f32.powf(x.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * p >= x {
            return m * p;
        }
    }
    10.0 * p
}

/// A perceptual-ish rainbow from red (t = 0) to blue (t = 1).
pub fn depth_colour(t: f32) -> Rgba {
    let t = t.clamp(0.0, 1.0);
    let stops: [(f32, [f32; 3]); 5] = [
        (0.0, [0.85, 0.10, 0.10]),
        (0.25, [0.98, 0.60, 0.10]),
        (0.5, [0.90, 0.90, 0.20]),
        (0.75, [0.20, 0.75, 0.60]),
        (1.0, [0.15, 0.25, 0.80]),
    ];
    let mut out = stops[4].1;
    for w in stops.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let k = (t - t0) / (t1 - t0);
            out = [0, 1, 2].map(|i| c0[i] + (c1[i] - c0[i]) * k);
            break;
        }
    }
    Rgba::rgb(
        (out[0] * 255.0) as u8,
        (out[1] * 255.0) as u8,
        (out[2] * 255.0) as u8,
    )
}

/// A stable colour per instance id.
pub fn id_colour(id: u32) -> Rgba {
    match id {
        SKY_ID => Rgba::rgb(0, 0, 0),
        TERRAIN_ID => Rgba::rgb(30, 60, 30),
        _ => {
            let h = id.wrapping_mul(0x9E37_79B1).rotate_left(13) ^ 0x5bd1_e995;
            Rgba::rgb(
                64 + (h & 0xBF) as u8,
                64 + ((h >> 8) & 0xBF) as u8,
                64 + ((h >> 16) & 0xBF) as u8,
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast rounding is `round` exactly, halves and the float just below them included.
    #[test]
    fn depth_to_mm_rounds_as_round_does() {
        for k in 0..2_000_000u32 {
            let z = k as f32 * 3.3e-5;
            let want = if z > 0.0 && z <= DEPTH_MM_MAX_M {
                (z * 1000.0).round() as u16
            } else {
                0
            };
            assert_eq!(depth_to_mm(z), want, "{z}");
        }
        for x in [0.5_f32, 1.5, 2.5, 1234.5, 65534.5] {
            assert_eq!(round_half_up(x), x.round() as u32);
            let below = f32::from_bits(x.to_bits() - 1);
            assert_eq!(round_half_up(below), below.round() as u32);
        }
        assert_eq!(depth_to_mm(DEPTH_MM_MAX_M), 65535);
        assert_eq!(depth_to_mm(65.6), 0);
        assert_eq!(depth_to_mm(f32::NAN), 0);
    }
}
