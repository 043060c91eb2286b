//! Terrain: a smooth analytic height field (a sum of a few long sine waves), so the
//! ground height is a pure function of (x, y), the scene file stays small and hand-editable,
//! and a flat ground is simply `waves = []`.

use glam::Vec2;
use serde::{Deserialize, Serialize};

use crate::error::{EngineError, Result};
use crate::rng::Rng;

/// The largest terrain half side a scene may have, metres: the renderer's terrain chunks,
/// the physics mesh and the robots' maps are all sized by it.
pub const MAX_HALF_EXTENT_M: f32 = 2000.0;

/// One sine component of the terrain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TerrainWave {
    /// Direction of travel of the wave, radians from +x.
    pub direction_rad: f32,
    /// Wavelength, metres.
    pub wavelength_m: f32,
    /// Amplitude, metres.
    pub amplitude_m: f32,
    /// Phase, radians.
    pub phase_rad: f32,
}

/// The ground surface over a square of side `2 * half_extent_m` centred on the origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Terrain {
    /// Half the side of the terrain square, metres.
    pub half_extent_m: f32,
    /// Sine components; empty for flat ground at z = 0.
    pub waves: Vec<TerrainWave>,
}

/// A [`Terrain`] prepared for fast height queries (see [`Terrain::field`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TerrainField {
    /// Per wave: cos and sin of its direction, wavelength, amplitude, phase.
    waves: Vec<[f32; 5]>,
}

impl TerrainField {
    /// Ground height at a planar point, metres: exactly what [`Terrain::height_at`] gives.
    pub fn height_at(&self, p: Vec2) -> f32 {
        self.waves
            .iter()
            .map(|[cos, sin, wavelength_m, amplitude_m, phase_rad]| {
                let along = p.x * cos + p.y * sin;
                amplitude_m * (std::f32::consts::TAU * along / wavelength_m + phase_rad).sin()
            })
            .sum()
    }

    /// Ground gradient (dz/dx, dz/dy), metres per metre: exactly what
    /// [`Terrain::gradient_at`] gives.
    pub fn gradient_at(&self, p: Vec2) -> Vec2 {
        self.waves
            .iter()
            .map(|[cos, sin, wavelength_m, amplitude_m, phase_rad]| {
                let dir = Vec2::new(*cos, *sin);
                let k = std::f32::consts::TAU / wavelength_m;
                dir * (amplitude_m * k * (k * p.dot(dir) + phase_rad).cos())
            })
            .sum()
    }
}

impl Terrain {
    /// Flat ground at z = 0.
    pub fn flat(half_extent_m: f32) -> Self {
        Self {
            half_extent_m,
            waves: Vec::new(),
        }
    }

    /// Gentle random terrain: `count` waves of total amplitude `amplitude_m`.
    pub fn random(
        rng: &mut Rng,
        half_extent_m: f32,
        amplitude_m: f32,
        wavelength_m: [f32; 2],
        count: usize,
    ) -> Self {
        let per_wave = if count == 0 {
            0.0
        } else {
            amplitude_m / count as f32
        };
        let waves = (0..count)
            .map(|_| TerrainWave {
                direction_rad: rng.angle(),
                wavelength_m: rng.range(wavelength_m[0], wavelength_m[1]),
                amplitude_m: per_wave * rng.range(0.6, 1.0),
                phase_rad: rng.angle(),
            })
            .collect();
        Self {
            half_extent_m,
            waves,
        }
    }

    /// Ground height at a planar point, metres.
    pub fn height_at(&self, p: Vec2) -> f32 {
        self.waves
            .iter()
            .map(|w| {
                let along = p.x * w.direction_rad.cos() + p.y * w.direction_rad.sin();
                w.amplitude_m * (std::f32::consts::TAU * along / w.wavelength_m + w.phase_rad).sin()
            })
            .sum()
    }

    /// The same height field with each wave's direction worked out once, for hot loops
    /// (ray marching): [`TerrainField::height_at`] equals [`Terrain::height_at`] bit for bit.
    pub fn field(&self) -> TerrainField {
        TerrainField {
            waves: self
                .waves
                .iter()
                .map(|w| {
                    [
                        w.direction_rad.cos(),
                        w.direction_rad.sin(),
                        w.wavelength_m,
                        w.amplitude_m,
                        w.phase_rad,
                    ]
                })
                .collect(),
        }
    }

    /// Ground gradient (dz/dx, dz/dy) at a planar point.
    pub fn gradient_at(&self, p: Vec2) -> Vec2 {
        self.waves
            .iter()
            .map(|w| {
                let dir = Vec2::new(w.direction_rad.cos(), w.direction_rad.sin());
                let k = std::f32::consts::TAU / w.wavelength_m;
                dir * (w.amplitude_m * k * (k * p.dot(dir) + w.phase_rad).cos())
            })
            .sum()
    }

    /// Checks sizes and numbers.
    pub fn validate(&self, context: &str) -> Result<()> {
        if !(self.half_extent_m.is_finite() && self.half_extent_m > 0.0) {
            return Err(EngineError::invalid(
                context,
                "terrain.half_extent_m",
                self.half_extent_m,
                "must be a positive number",
            ));
        }
        if self.half_extent_m > MAX_HALF_EXTENT_M {
            return Err(EngineError::invalid(
                context,
                "terrain.half_extent_m",
                self.half_extent_m,
                format!(
                    "must be at most {MAX_HALF_EXTENT_M} m (a {:.0} km square)",
                    MAX_HALF_EXTENT_M / 500.0
                ),
            ));
        }
        for (i, w) in self.waves.iter().enumerate() {
            let finite = w.direction_rad.is_finite()
                && w.amplitude_m.is_finite()
                && w.phase_rad.is_finite()
                && w.wavelength_m.is_finite();
            if !finite || w.wavelength_m <= 1.0 {
                return Err(EngineError::invalid(
                    context,
                    format!("terrain.waves[{i}].wavelength_m"),
                    w.wavelength_m,
                    "waves need finite values and a wavelength above 1 m",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prepared_field_gives_the_same_heights_and_slopes_bit_for_bit() {
        for seed in 0..8 {
            let mut rng = Rng::new(seed, "t");
            let t = Terrain::random(&mut rng, 100.0, 1.5, [20.0, 80.0], 4);
            let field = t.field();
            for i in -40..=40 {
                for j in -40..=40 {
                    let p = Vec2::new(i as f32 * 2.37, j as f32 * 2.41);
                    assert_eq!(
                        field.height_at(p).to_bits(),
                        t.height_at(p).to_bits(),
                        "{p}"
                    );
                    let (a, b) = (field.gradient_at(p), t.gradient_at(p));
                    assert_eq!(
                        (a.x.to_bits(), a.y.to_bits()),
                        (b.x.to_bits(), b.y.to_bits())
                    );
                }
            }
        }
        assert_eq!(Terrain::flat(10.0).field().height_at(Vec2::ONE), 0.0);
    }

    #[test]
    fn a_bad_or_oversized_extent_is_rejected_by_name() {
        for half in [0.0, -3.0, f32::NAN, 2500.0] {
            let err = Terrain::flat(half).validate("scene.json");
            let text = err.map_or_else(|e| e.to_string(), |()| String::new());
            assert!(text.contains("terrain.half_extent_m"), "{half}: {text}");
        }
        assert!(Terrain::flat(MAX_HALF_EXTENT_M)
            .validate("scene.json")
            .is_ok());
    }

    #[test]
    fn gradient_matches_finite_difference() {
        let mut rng = Rng::new(3, "t");
        let t = Terrain::random(&mut rng, 100.0, 0.8, [30.0, 60.0], 3);
        let p = Vec2::new(12.3, -7.1);
        let h = 1e-2;
        let fd = Vec2::new(
            (t.height_at(p + Vec2::X * h) - t.height_at(p - Vec2::X * h)) / (2.0 * h),
            (t.height_at(p + Vec2::Y * h) - t.height_at(p - Vec2::Y * h)) / (2.0 * h),
        );
        assert!((fd - t.gradient_at(p)).length() < 1e-3);
    }
}
