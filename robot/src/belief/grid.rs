//! The log-odds grid over the search disk (paper, Sec. "Evidential Belief"): negative
//! evidence L += log(1 - p_det(r)) on the cells the depth image actually observed, the
//! capped ridge of each goal ray (Eq. ridge), and the normalized posterior P(c) ~ sigma(L).

use glam::{Vec2, Vec3};

use crate::paper;
use crate::perception::DepthImage;

/// Belief grid cell size, metres (the paper leaves it open; 1 m resolves a person's
/// footprint and keeps a 70 m disk at 19,600 cells).
pub const CELL_M: f32 = 1.0;
/// Log-odds bounds, so that no cell saturates.
pub const LOG_ODDS_RANGE: (f32, f32) = (-10.0, 4.0);
/// Ridges never lift a cell above this log-odds (the cap of Eq. ridge).
pub const RIDGE_CAP: f32 = 1.5;

/// p_det(r) = clip(p0 clip(1.5 - r / 30, 0.15, 1), 0.02, 0.95) (Eq. neg).
pub fn p_det(range_m: f32) -> f32 {
    (paper::P_DET_0 * (1.5 - range_m / 30.0).clamp(0.15, 1.0)).clamp(0.02, 0.95)
}

/// kappa(conf) = 0.30 clip(conf / 0.4, 0.2, 1) (Eq. ridge).
pub fn kappa(confidence: f32) -> f32 {
    paper::RIDGE_KAPPA * (confidence / 0.4).clamp(0.2, 1.0)
}

/// A square grid of log-odds cells covering the search disk.
#[derive(Clone, Debug)]
pub struct LogOddsGrid {
    centre_m: Vec2,
    radius_m: f32,
    side: usize,
    origin_m: Vec2,
    log_odds: Vec<f32>,
    inside: Vec<bool>,
    observed: Vec<bool>,
    stamp: Vec<u32>,
    frame: u32,
    updates: u64,
}

impl LogOddsGrid {
    /// A grid over the disk of `radius_m` around `centre_m`, every cell at prior log-odds 0.
    pub fn new(centre_m: Vec2, radius_m: f32) -> Self {
        let radius_m = if radius_m.is_finite() {
            radius_m.clamp(1.0, 2000.0)
        } else {
            50.0
        };
        let side = (2.0 * radius_m / CELL_M).ceil() as usize;
        let origin_m = centre_m - Vec2::splat(0.5 * side as f32 * CELL_M);
        let inside = (0..side * side)
            .map(|k| {
                let c = origin_m + (Vec2::new((k % side) as f32, (k / side) as f32) + 0.5) * CELL_M;
                c.distance(centre_m) <= radius_m
            })
            .collect();
        Self {
            centre_m,
            radius_m,
            side,
            origin_m,
            log_odds: vec![0.0; side * side],
            inside,
            observed: vec![false; side * side],
            stamp: vec![0; side * side],
            frame: 0,
            updates: 0,
        }
    }

    /// Cells per side.
    pub fn side(&self) -> usize {
        self.side
    }

    /// The cell index of a planar point, if it lies in the disk.
    pub fn cell_of(&self, p: Vec2) -> Option<usize> {
        let g = (p - self.origin_m) / CELL_M;
        if !(g.x >= 0.0 && g.y >= 0.0) {
            return None;
        }
        let (i, j) = (g.x as usize, g.y as usize);
        if i >= self.side || j >= self.side {
            return None;
        }
        let k = j * self.side + i;
        self.inside.get(k).copied().unwrap_or(false).then_some(k)
    }

    /// The centre of cell `k`.
    pub fn cell_centre(&self, k: usize) -> Vec2 {
        self.origin_m + (Vec2::new((k % self.side) as f32, (k / self.side) as f32) + 0.5) * CELL_M
    }

    /// Log-odds of every cell (row-major from the south-west corner; outside the disk 0).
    pub fn log_odds(&self) -> &[f32] {
        &self.log_odds
    }

    /// Whether each cell lies in the disk.
    pub fn inside(&self) -> &[bool] {
        &self.inside
    }

    /// Whether each cell has been observed at least once.
    pub fn observed(&self) -> &[bool] {
        &self.observed
    }

    /// Cell updates applied so far (negative evidence and ridges).
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Negative evidence from one depth image: every cell that a sampled pixel's surface
    /// point falls in, within `sensing_radius_m` of the camera, gets log(1 - p_det(r)) once
    /// per frame. Only cells the depth actually shows are touched: what is behind a wall
    /// stays unobserved. Returns the number of cells updated.
    pub fn observe(&mut self, depth: &DepthImage, sensing_radius_m: f32, stride: u32) -> usize {
        if !depth.pose.is_valid() || !sensing_radius_m.is_finite() || sensing_radius_m <= 0.0 {
            log::warn!("belief: depth image rejected (bad pose or sensing radius)");
            return 0;
        }
        self.frame = self.frame.wrapping_add(1).max(1);
        let eye = depth.pose.position_m();
        let stride = stride.max(1);
        let mut updated = 0;
        let mut v = stride / 2;
        while v < depth.height() {
            let mut u = stride / 2;
            while u < depth.width() {
                if let Some(p) = depth.point_at(u, v) {
                    updated += self.observe_point(eye, p, sensing_radius_m);
                }
                u += stride;
            }
            v += stride;
        }
        self.updates += updated as u64;
        updated
    }

    #[inline]
    fn observe_point(&mut self, eye: Vec3, p: Vec3, sensing_radius_m: f32) -> usize {
        let range = eye.distance(p);
        if range.is_nan() || range > sensing_radius_m {
            return 0;
        }
        let Some(k) = self.cell_of(p.truncate()) else {
            return 0;
        };
        if self.stamp[k] == self.frame {
            return 0;
        }
        self.stamp[k] = self.frame;
        self.observed[k] = true;
        let l = &mut self.log_odds[k];
        *l = (*l + (1.0 - p_det(range)).ln()).clamp(LOG_ODDS_RANGE.0, LOG_ODDS_RANGE.1);
        1
    }

    /// The capped ridge of one goal ray along its ground projection (Eq. ridge): cells
    /// 3-45 m along it gain kappa(conf) exp(-rho_perp^2 / 2 sigma_perp^2), never above
    /// [`RIDGE_CAP`]. Near-vertical rays have no ground projection and add nothing.
    pub fn ridge(&mut self, origin_m: Vec3, direction: Vec3, confidence: f32) -> usize {
        let flat = direction.truncate();
        if !origin_m.is_finite()
            || !flat.is_finite()
            || flat.length() < 0.2
            || !confidence.is_finite()
        {
            return 0;
        }
        let d = flat.normalize();
        let o = origin_m.truncate();
        let k = kappa(confidence);
        let (near, far) = paper::RIDGE_ALONG_M;
        let sigma = paper::RIDGE_SIGMA_PERP_M;
        let reach = 3.0 * sigma;
        let a = o + d * near;
        let b = o + d * far;
        let lo = a.min(b) - Vec2::splat(reach);
        let hi = a.max(b) + Vec2::splat(reach);
        let g0 = ((lo - self.origin_m) / CELL_M).floor().max(Vec2::ZERO);
        let g1 = ((hi - self.origin_m) / CELL_M)
            .ceil()
            .min(Vec2::splat(self.side as f32));
        let mut updated = 0;
        for j in g0.y as usize..g1.y as usize {
            for i in g0.x as usize..g1.x as usize {
                let idx = j * self.side + i;
                if !self.inside[idx] {
                    continue;
                }
                let c = self.cell_centre(idx) - o;
                let along = c.dot(d);
                if !(near..=far).contains(&along) {
                    continue;
                }
                let perp = c.perp_dot(d);
                if perp.abs() > reach {
                    continue;
                }
                let l = &mut self.log_odds[idx];
                if *l < RIDGE_CAP {
                    *l = (*l + k * (-perp * perp / (2.0 * sigma * sigma)).exp()).min(RIDGE_CAP);
                    updated += 1;
                }
            }
        }
        self.updates += updated as u64;
        updated
    }

    /// The normalized posterior P(c) ~ sigma(L(c)) over the disk (0 outside).
    pub fn posterior(&self) -> Vec<f32> {
        let mut p: Vec<f32> = self
            .log_odds
            .iter()
            .zip(&self.inside)
            .map(|(l, inside)| {
                if *inside {
                    1.0 / (1.0 + (-l).exp())
                } else {
                    0.0
                }
            })
            .collect();
        let total: f32 = p.iter().sum();
        if total > 0.0 {
            p.iter_mut().for_each(|x| *x /= total);
        }
        p
    }

    /// The posterior mass in cells never observed.
    pub fn unobserved_share(&self) -> f32 {
        let p = self.posterior();
        p.iter()
            .zip(&self.observed)
            .filter(|(_, o)| !**o)
            .map(|(x, _)| x)
            .sum()
    }

    /// The disk's centre and radius.
    pub fn disk(&self) -> (Vec2, f32) {
        (self.centre_m, self.radius_m)
    }
}
