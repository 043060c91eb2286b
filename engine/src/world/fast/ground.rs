//! The terrain sampled on a 1 m raster with bilinear interpolation, for ray marching in
//! batch sensing: a lookup and a blend per step instead of a sine per wave. On the
//! scenes' long, gentle waves the raster is within millimetres of the analytic surface
//! (the bilinear error is about `amplitude * (2 pi / wavelength)^2 / 8` per square metre).

use glam::{Vec2, Vec3};

use crate::scene::terrain::TerrainField;

/// Raster spacing, metres (coarser only for terrains wider than [`MAX_SAMPLES`] metres).
const SPACING_M: f32 = 1.0;
/// Samples along a side at most (16 MB of heights).
const MAX_SAMPLES: usize = 2048;

/// The terrain's heights on a square raster.
#[derive(Clone, Debug)]
pub(crate) struct GroundRaster {
    half_m: f32,
    spacing_m: f32,
    n: usize,
    heights_m: Vec<f32>,
    /// The highest sample, metres.
    pub top_m: f32,
    /// The lowest sample, metres.
    pub bottom_m: f32,
}

impl GroundRaster {
    /// Samples `field` over the square of half side `half_m`.
    pub(crate) fn new(field: &TerrainField, half_m: f32) -> Self {
        let spacing_m = SPACING_M.max(2.0 * half_m / MAX_SAMPLES as f32);
        let n = ((2.0 * half_m / spacing_m).ceil() as usize).clamp(1, MAX_SAMPLES) + 1;
        let mut heights_m = Vec::with_capacity(n * n);
        for j in 0..n {
            for i in 0..n {
                let p = Vec2::new(i as f32, j as f32) * spacing_m - Vec2::splat(half_m);
                heights_m.push(field.height_at(p));
            }
        }
        let top_m = heights_m.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let bottom_m = heights_m.iter().copied().fold(f32::INFINITY, f32::min);
        Self {
            half_m,
            spacing_m,
            n,
            heights_m,
            top_m,
            bottom_m,
        }
    }

    /// The cell of `p` and the position inside it, in [0, 1]^2.
    fn locate(&self, p: Vec2) -> (usize, usize, Vec2) {
        let last = (self.n - 2) as f32;
        // Clamped to the raster first, so truncation is the floor (no libm call).
        let g = ((p + Vec2::splat(self.half_m)) / self.spacing_m)
            .clamp(Vec2::ZERO, Vec2::splat(last + 1.0));
        let (i, j) = (
            (g.x as usize).min(self.n - 2),
            (g.y as usize).min(self.n - 2),
        );
        let f = (g - Vec2::new(i as f32, j as f32)).min(Vec2::ONE);
        (i, j, f)
    }

    fn corners(&self, i: usize, j: usize) -> [f32; 4] {
        // Two rows of two: one bounds check each (`locate` keeps i <= n - 2, j <= n - 2).
        let base = j * self.n + i;
        match (
            self.heights_m.get(base..base + 2),
            self.heights_m.get(base + self.n..base + self.n + 2),
        ) {
            (Some(&[h00, h10]), Some(&[h01, h11])) => [h00, h10, h01, h11],
            _ => [0.0; 4],
        }
    }

    /// Bilinear height at a planar point, metres.
    pub(crate) fn height_at(&self, p: Vec2) -> f32 {
        if self.n < 2 {
            return self.heights_m.first().copied().unwrap_or(0.0);
        }
        let (i, j, f) = self.locate(p);
        let [h00, h10, h01, h11] = self.corners(i, j);
        let low = h00 + (h10 - h00) * f.x;
        let high = h01 + (h11 - h01) * f.x;
        low + (high - low) * f.y
    }

    /// The bilinear surface's upward normal at a planar point.
    pub(crate) fn normal_at(&self, p: Vec2) -> Vec3 {
        if self.n < 2 {
            return Vec3::Z;
        }
        let (i, j, f) = self.locate(p);
        let [h00, h10, h01, h11] = self.corners(i, j);
        let dx = ((h10 - h00) * (1.0 - f.y) + (h11 - h01) * f.y) / self.spacing_m;
        let dy = ((h01 - h00) * (1.0 - f.x) + (h11 - h10) * f.x) / self.spacing_m;
        Vec3::new(-dx, -dy, 1.0).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::scene::Terrain;

    #[test]
    fn the_raster_stays_within_millimetres_of_the_waves() {
        let terrain = Terrain::random(&mut Rng::new(3, "terrain"), 60.0, 1.0, [30.0, 80.0], 3);
        let field = terrain.field();
        let raster = GroundRaster::new(&field, 60.0);
        let mut rng = Rng::new(4, "points");
        let mut worst = 0.0f32;
        for _ in 0..2000 {
            let p = Vec2::new(rng.range(-59.0, 59.0), rng.range(-59.0, 59.0));
            worst = worst.max((raster.height_at(p) - field.height_at(p)).abs());
        }
        assert!(worst < 0.01, "worst {worst} m");
        assert!(worst > 0.0, "the raster should interpolate, not copy");
    }

    #[test]
    fn a_huge_terrain_gets_a_coarser_raster_that_still_covers_it() {
        let terrain = Terrain::random(&mut Rng::new(3, "terrain"), 5000.0, 1.0, [300.0, 800.0], 3);
        let field = terrain.field();
        let raster = GroundRaster::new(&field, 5000.0);
        assert!(raster.heights_m.len() <= (MAX_SAMPLES + 1) * (MAX_SAMPLES + 1));
        for p in [
            Vec2::new(4900.0, -4900.0),
            Vec2::new(-4999.0, 4999.0),
            Vec2::ZERO,
        ] {
            let err = (raster.height_at(p) - field.height_at(p)).abs();
            assert!(err < 0.05, "{p}: {err} m");
        }
    }
}
