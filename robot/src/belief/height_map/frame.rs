//! Integrating one depth frame into the height map: its returns gathered by cell, each
//! cell's merged into one measurement, fused into the map, and the local ground refreshed
//! around the cells that changed.

use glam::Vec2;

use super::{height_var_m2, shared_fraction, Estimate, Fusion, HeightMap, TILE};
use crate::perception::DepthImage;

impl HeightMap {
    /// Adds the surface points of a depth image within `max_range_m` of the camera,
    /// sampling every `stride` pixels: each cell's returns of the frame make one
    /// measurement, fused into the cell's estimate. The same image again is skipped.
    pub fn integrate(&mut self, depth: &DepthImage, max_range_m: f32, stride: u32) {
        if !depth.pose.is_valid() {
            return;
        }
        let stride = stride.max(1);
        if self.last.as_ref().is_some_and(|(d, range, s)| {
            *range == max_range_m
                && *s == stride
                && d.pose == depth.pose
                && d.intrinsics == depth.intrinsics
                && d.sigma_k_per_m == depth.sigma_k_per_m
                && d.depth_m[..] == depth.depth_m[..]
        }) {
            return;
        }
        self.last = Some((depth.clone(), max_range_m, stride));
        let eye = depth.pose.position_m();
        let mut returns = std::mem::take(&mut self.returns);
        returns.clear();
        for v in (0..depth.height()).step_by(stride as usize) {
            for u in (0..depth.width()).step_by(stride as usize) {
                let (Some(z), Some(p)) = (depth.depth_at(u, v), depth.point_at(u, v)) else {
                    continue;
                };
                if eye.distance(p) > max_range_m {
                    continue;
                }
                let Some(cell) = self.key(p.truncate()) else {
                    continue;
                };
                returns.push((cell, p.z, height_var_m2(depth, z, (p.z - eye.z) / z)));
            }
        }
        // Stable: a cell's returns keep the image's order.
        returns.sort_by_key(|r| r.0);
        for group in returns.chunk_by(|a, b| a.0 == b.0) {
            self.fuse_cell(group[0].0, merge_frame(group));
        }
        self.returns = returns;
    }

    /// A cell's key (j * side + i) for the point `p`, if inside the map.
    fn key(&self, p: Vec2) -> Option<u32> {
        let (i, j) = self.grid(p)?;
        u32::try_from(j * self.side + i).ok()
    }

    /// Fuses a measurement into cell `key` and, where its estimate changed, keeps its bound
    /// and the local ground around it up to date.
    fn fuse_cell(&mut self, key: u32, m: Estimate) {
        let (i, j) = (key as usize % self.side, key as usize / self.side);
        let Some(c) = self.at(i, j) else { return };
        let Some(tile) = self.tile_mut(c) else {
            return;
        };
        let mut e = Estimate {
            height_m: tile.height_m[c.at],
            var_m2: tile.var_m2[c.at],
        };
        let mut candidate = Estimate {
            height_m: tile.candidate_m[c.at],
            var_m2: tile.candidate_var_m2[c.at],
        };
        let changed = fuse_confirmed(&mut e, &mut candidate, m);
        tile.height_m[c.at] = e.height_m;
        tile.var_m2[c.at] = e.var_m2;
        tile.candidate_m[c.at] = candidate.height_m;
        tile.candidate_var_m2[c.at] = candidate.var_m2;
        if changed {
            let (old, new) = tile.update_bound(c.at);
            self.update_ground_around(i, j, old, new);
        }
    }

    /// Keeps the local ground of every cell within two of (i, j) the lowest bound of its
    /// 5x5 after the bound of cell (i, j) went from `old` to `new`: a cell whose ground
    /// the new bound undercuts takes it, a cell whose ground was the old bound is
    /// recomputed, the rest keep theirs. A minimum does not depend on the order it is
    /// taken in, so each ground is exactly what a recomputation of its 25 cells gives.
    pub(super) fn update_ground_around(&mut self, i: usize, j: usize, old: f32, new: f32) {
        let last = self.side - 1;
        for y in j.saturating_sub(2)..=(j + 2).min(last) {
            for x in i.saturating_sub(2)..=(i + 2).min(last) {
                let Some(c) = self.at(x, y) else { continue };
                let ground = self.tile(c).map_or(f32::INFINITY, |t| t.ground_m[c.at]);
                let lowered = if new <= ground {
                    new
                } else if old <= ground {
                    // Cell (i, j) held this ground (a bound that is not a number never
                    // does: the minimum passes it over).
                    self.lowest_bound_around(x, y)
                } else {
                    continue;
                };
                if let Some(tile) = self.tile_mut(c) {
                    tile.ground_m[c.at] = lowered;
                }
            }
        }
    }

    /// The lowest bound (upper bound or floor) of the cells within two of (i, j).
    fn lowest_bound_around(&self, i: usize, j: usize) -> f32 {
        let last = self.side - 1;
        let (ti, tj) = (i % TILE, j % TILE);
        let inside = (2..TILE - 2).contains(&ti) && (2..TILE - 2).contains(&tj);
        if inside && i + 2 <= last && j + 2 <= last {
            // The neighbourhood lies in one tile: read it once.
            let Some(tile) = self.at(i, j).and_then(|c| self.tile(c)) else {
                return f32::INFINITY;
            };
            let mut low = f32::INFINITY;
            for y in tj - 2..=tj + 2 {
                for &bound in &tile.bound_m[y * TILE + ti - 2..=y * TILE + ti + 2] {
                    low = low.min(bound);
                }
            }
            return low;
        }
        let mut low = f32::INFINITY;
        for y in j.saturating_sub(2)..=(j + 2).min(last) {
            for x in i.saturating_sub(2)..=(i + 2).min(last) {
                if let Some((tile, c)) = self.at(x, y).and_then(|c| Some((self.tile(c)?, c))) {
                    low = low.min(tile.bound_m[c.at]);
                }
            }
        }
        low
    }

    /// Adds one return of height `z_m` with sigma [`super::MIN_SIGMA_M`] at `p` as a frame
    /// of its own (tests build maps point by point).
    #[cfg(test)]
    pub(super) fn add_point(&mut self, p: Vec2, z_m: f32) {
        let Some(key) = self.key(p) else { return };
        let var = super::MIN_SIGMA_M * super::MIN_SIGMA_M;
        self.fuse_cell(
            key,
            Estimate {
                height_m: z_m,
                var_m2: var,
            },
        );
    }
}

/// Folds measurement `m` into a cell's `estimate`, a clearly higher one by way of its
/// `candidate`: the first sight of a higher surface is held there, the next clearly higher
/// one that agrees with it replaces the estimate with both; a consistent measurement in
/// between drops it. Returns whether the estimate changed.
fn fuse_confirmed(estimate: &mut Estimate, candidate: &mut Estimate, m: Estimate) -> bool {
    let none = f32::INFINITY;
    let mut trial = *estimate;
    match trial.fuse(m) {
        Fusion::Ignored => false,
        Fusion::Fused => {
            *estimate = trial;
            candidate.var_m2 = none;
            true
        }
        Fusion::Replaced if !estimate.var_m2.is_finite() => {
            *estimate = m;
            true
        }
        Fusion::Replaced => {
            let mut held = *candidate;
            if held.var_m2.is_finite() && held.fuse(m) == Fusion::Fused {
                *estimate = held;
                candidate.var_m2 = none;
                true
            } else {
                *candidate = m;
                false
            }
        }
    }
}

/// One frame's returns in one cell, (cell, height, variance), merged into one measurement:
/// fused by the map's rule on their independent parts, the share of the variance common to
/// the frame's patch added back (it does not average away within a frame).
pub(super) fn merge_frame(returns: &[(u32, f32, f32)]) -> Estimate {
    let rho = shared_fraction();
    let mut e = Estimate {
        height_m: 0.0,
        var_m2: f32::INFINITY,
    };
    let (mut kept_var, mut kept) = (0.0, 0u32);
    for &(_, h, var) in returns {
        let independent = Estimate {
            height_m: h,
            var_m2: ((1.0 - rho) * var).max(f32::MIN_POSITIVE),
        };
        match e.fuse(independent) {
            Fusion::Replaced => (kept_var, kept) = (var, 1),
            Fusion::Fused => (kept_var, kept) = (kept_var + var, kept + 1),
            Fusion::Ignored => {}
        }
    }
    let shared = rho * kept_var / kept.max(1) as f32;
    Estimate {
        height_m: e.height_m,
        var_m2: e.var_m2.max(0.0) + shared,
    }
}
