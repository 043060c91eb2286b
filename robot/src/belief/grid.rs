//! The log-odds grid over the search disk (paper, Sec. "Evidential Belief"): negative
//! evidence L += log(1 - p_det(r)) on the cells the depth image actually observed, the
//! capped ridge of each goal ray (Eq. ridge), and the normalized posterior P(c) ~ sigma(L).

use glam::{Vec2, Vec3};

use crate::paper;
use crate::perception::{detection_model, DepthImage, PixelBox};

/// Belief grid cell size, metres (the paper leaves it open; 1 m resolves a person's
/// footprint and keeps a 70 m disk at 19,600 cells).
pub const CELL_M: f32 = 1.0;
/// Log-odds bounds, so that no cell saturates.
pub const LOG_ODDS_RANGE: (f32, f32) = (-10.0, 4.0);
/// Ridges never lift a cell above this log-odds (the cap of Eq. ridge).
pub const RIDGE_CAP: f32 = 1.5;

/// The miss model of Eq. neg: ln(1 - p_det(r)) tabulated on [`MissModel::BIN_M`] range
/// bins, p_det read from the detector's own curve ([`detection_model::p_det`]) for a goal
/// of the given visible height and camera focal length.
#[derive(Clone, Debug, PartialEq)]
pub struct MissModel {
    /// The goal's visible height, metres.
    pub visible_height_m: f32,
    /// The camera's vertical focal length, pixels.
    pub fy_px: f32,
    log_miss: Vec<f32>,
}

impl MissModel {
    /// Range bin of the table, metres.
    pub const BIN_M: f32 = 0.1;
    /// The table's reach: farther ranges read its last bin, metres.
    pub const MAX_RANGE_M: f32 = 200.0;

    /// The model for a goal `visible_height_m` tall seen with focal length `fy_px`.
    pub fn new(visible_height_m: f32, fy_px: f32) -> Self {
        let bins = (Self::MAX_RANGE_M / Self::BIN_M) as usize + 1;
        let log_miss = (0..bins)
            .map(|k| {
                let r = (k as f32 + 0.5) * Self::BIN_M;
                (1.0 - detection_model::p_det(r, visible_height_m, fy_px)).ln()
            })
            .collect();
        Self {
            visible_height_m,
            fy_px,
            log_miss,
        }
    }

    /// ln(1 - p_det(r)): what one miss at `range_m` adds to a cell's log-odds.
    pub fn log_miss(&self, range_m: f32) -> f32 {
        let k = ((range_m / Self::BIN_M) as usize).min(self.log_miss.len() - 1);
        self.log_miss[k]
    }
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
    /// The miss model last used (rebuilt when the goal's visible height or the camera
    /// changes).
    miss: Option<MissModel>,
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
            miss: None,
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

    /// Marks cell `k` observed (tests build explored grids by hand).
    #[cfg(test)]
    pub(crate) fn set_observed(&mut self, k: usize) {
        if let Some(o) = self.observed.get_mut(k) {
            *o = true;
        }
    }

    /// Cell updates applied so far (negative evidence and ridges).
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Negative evidence from one depth image: every cell that a sampled pixel's surface
    /// point falls in, within `sensing_radius_m` of the camera, gets ln(1 - p_det(r)) once
    /// per frame, p_det for a goal `visible_height_m` tall seen with focal length `fy_px`.
    /// Only cells the depth actually shows are touched: what is behind a wall stays
    /// unobserved; pixels inside `goal_boxes` (depth-image pixels) are no miss, as the
    /// goal was detected there. Returns the number of cells updated.
    pub fn observe(
        &mut self,
        depth: &DepthImage,
        sensing_radius_m: f32,
        stride: u32,
        (visible_height_m, fy_px): (f32, f32),
        goal_boxes: &[PixelBox],
    ) -> usize {
        if !depth.pose.is_valid() || !sensing_radius_m.is_finite() || sensing_radius_m <= 0.0 {
            log::warn!("belief: depth image rejected (bad pose or sensing radius)");
            return 0;
        }
        let stale = self
            .miss
            .as_ref()
            .is_none_or(|m| m.visible_height_m != visible_height_m || m.fy_px != fy_px);
        if stale {
            self.miss = Some(MissModel::new(visible_height_m, fy_px));
        }
        let Some(miss) = self.miss.take() else {
            return 0;
        };
        self.frame = self.frame.wrapping_add(1).max(1);
        let eye = depth.pose.position_m();
        let stride = stride.max(1);
        let mut updated = 0;
        let mut v = stride / 2;
        while v < depth.height() {
            let mut u = stride / 2;
            while u < depth.width() {
                // A pixel whose footprint meets a goal box (a coarse image's pixel may be
                // wider than the box) is no miss.
                let (uf, vf) = (u as f32, v as f32);
                let in_box = goal_boxes
                    .iter()
                    .any(|b| uf < b.u1 && uf + 1.0 > b.u0 && vf < b.v1 && vf + 1.0 > b.v0);
                if let Some(p) = depth.point_at(u, v).filter(|_| !in_box) {
                    updated += self.observe_point(eye, p, sensing_radius_m, &miss);
                }
                u += stride;
            }
            v += stride;
        }
        self.miss = Some(miss);
        self.updates += updated as u64;
        updated
    }

    #[inline]
    fn observe_point(
        &mut self,
        eye: Vec3,
        p: Vec3,
        sensing_radius_m: f32,
        miss: &MissModel,
    ) -> usize {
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
        *l = (*l + miss.log_miss(range)).clamp(LOG_ODDS_RANGE.0, LOG_ODDS_RANGE.1);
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
        let (i0, i1) = (g0.x as usize, g1.x as usize);
        for j in g0.y as usize..g1.y as usize {
            // The strip is convex: along this row its cells form one run of columns, found
            // from the two linear constraints (a cell wider each side for rounding); the
            // exact tests below still decide each cell.
            let Some((a, b)) = ridge_columns(self.origin_m, o, d, j, (near, far), reach) else {
                continue;
            };
            for i in i0.max(a)..i1.min(b) {
                let idx = j * self.side + i;
                if !self.inside.get(idx).copied().unwrap_or(false) {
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

/// The columns `[a, b)` of row `j` whose cell centres can lie in a ridge's strip: `along`
/// (the projection on the unit planar direction `d` from `o`) within `along_m` and the
/// perpendicular offset within `reach_m`, widened by a cell each side. `None` when none can.
fn ridge_columns(
    origin_m: Vec2,
    o: Vec2,
    d: Vec2,
    j: usize,
    along_m: (f32, f32),
    reach_m: f32,
) -> Option<(usize, usize)> {
    // A centre at column i: x = x0 + i * CELL_M, y fixed for the row.
    let x0 = origin_m.x + 0.5 * CELL_M - o.x;
    let y = origin_m.y + (j as f32 + 0.5) * CELL_M - o.y;
    // along = x d.x + y d.y, perp = x d.y - y d.x: each an interval of x.
    let mut lo = f32::NEG_INFINITY;
    let mut hi = f32::INFINITY;
    for (k, c, range) in [
        (d.x, y * d.y, along_m),
        (d.y, -y * d.x, (-reach_m, reach_m)),
    ] {
        if k.abs() < 1e-6 {
            if !(range.0 - 1.0..=range.1 + 1.0).contains(&c) {
                return None;
            }
            continue;
        }
        let (p, q) = ((range.0 - c) / k, (range.1 - c) / k);
        lo = lo.max(p.min(q));
        hi = hi.min(p.max(q));
    }
    if lo > hi {
        return None;
    }
    let a = ((lo - x0) / CELL_M).floor() - 1.0;
    let b = ((hi - x0) / CELL_M).ceil() + 2.0;
    Some((a.max(0.0) as usize, b.max(0.0) as usize))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The ridge over every cell of its bounds, as first written: the reference the strip
    /// scan must match cell for cell.
    fn ridge_by_bounds(g: &mut LogOddsGrid, origin_m: Vec3, direction: Vec3, confidence: f32) {
        let d = direction.truncate().normalize();
        let o = origin_m.truncate();
        let k = kappa(confidence);
        let (near, far) = paper::RIDGE_ALONG_M;
        let sigma = paper::RIDGE_SIGMA_PERP_M;
        let reach = 3.0 * sigma;
        let (a, b) = (o + d * near, o + d * far);
        let lo = a.min(b) - Vec2::splat(reach);
        let hi = a.max(b) + Vec2::splat(reach);
        let g0 = ((lo - g.origin_m) / CELL_M).floor().max(Vec2::ZERO);
        let g1 = ((hi - g.origin_m) / CELL_M)
            .ceil()
            .min(Vec2::splat(g.side as f32));
        for j in g0.y as usize..g1.y as usize {
            for i in g0.x as usize..g1.x as usize {
                let idx = j * g.side + i;
                if !g.inside[idx] {
                    continue;
                }
                let c = g.cell_centre(idx) - o;
                let along = c.dot(d);
                let perp = c.perp_dot(d);
                if !(near..=far).contains(&along) || perp.abs() > reach {
                    continue;
                }
                let l = &mut g.log_odds[idx];
                if *l < RIDGE_CAP {
                    *l = (*l + k * (-perp * perp / (2.0 * sigma * sigma)).exp()).min(RIDGE_CAP);
                }
            }
        }
    }

    #[test]
    fn the_ridge_strip_scan_matches_the_ridge_over_its_bounds() {
        let mut rng = Rng::new(5, "ridge");
        let mut fast = LogOddsGrid::new(Vec2::new(3.0, -2.0), 60.0);
        let mut slow = fast.clone();
        let axes = [Vec2::X, -Vec2::X, Vec2::Y, -Vec2::Y, Vec2::new(1.0, 1e-7)];
        for n in 0..300 {
            let o = Vec2::new(rng.range(-70.0, 70.0), rng.range(-70.0, 70.0)).extend(3.0);
            let flat = match axes.get(n % 20) {
                Some(a) => *a,
                None => Vec2::from_angle(rng.range(0.0, std::f32::consts::TAU)),
            };
            let dir = flat.extend(rng.range(-0.5, 0.0));
            let conf = rng.range(0.2, 0.9);
            fast.ridge(o, dir, conf);
            ridge_by_bounds(&mut slow, o, dir, conf);
        }
        assert!(fast.log_odds().iter().any(|l| *l > 0.0));
        assert_eq!(fast.log_odds(), slow.log_odds());
    }
}
