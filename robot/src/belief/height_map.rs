//! A height map from the robot's own depth (paper, Secs. "Ground Search Policy" and
//! "Route guide"): 0.5 m cells keeping the maximum height seen, a cell an obstacle when it
//! stands more than 0.4 m above the local ground. Stereo depth has outliers, so a cell's
//! height is its second-highest point: one stray return does not raise a wall.

use glam::Vec2;

use crate::paper;
use crate::perception::DepthImage;

/// What the map says of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellState {
    /// Never seen.
    Unknown,
    /// Seen, traversable.
    Free,
    /// Seen, taller than the obstacle threshold above the local ground.
    Obstacle,
}

/// The height map.
#[derive(Clone, Debug)]
pub struct HeightMap {
    origin_m: Vec2,
    side: usize,
    max_z: Vec<f32>,
    second_z: Vec<f32>,
    min_z: Vec<f32>,
    /// The lowest point seen in each cell's 5x5 neighbourhood (the local ground), kept up
    /// to date as points arrive: `min_z` only ever falls, so a running minimum is exact.
    ground_z: Vec<f32>,
}

impl HeightMap {
    /// A map of the square of half side `half_extent_m` around `centre_m`.
    pub fn new(centre_m: Vec2, half_extent_m: f32) -> Self {
        let half = if half_extent_m.is_finite() {
            half_extent_m.clamp(1.0, 1000.0)
        } else {
            50.0
        };
        let side = (2.0 * half / paper::HEIGHT_MAP_CELL_M).ceil() as usize;
        Self {
            origin_m: centre_m - Vec2::splat(half),
            side,
            max_z: vec![f32::NEG_INFINITY; side * side],
            second_z: vec![f32::NEG_INFINITY; side * side],
            min_z: vec![f32::INFINITY; side * side],
            ground_z: vec![f32::INFINITY; side * side],
        }
    }

    fn cell(&self, p: Vec2) -> Option<usize> {
        let g = (p - self.origin_m) / paper::HEIGHT_MAP_CELL_M;
        if !(g.x >= 0.0 && g.y >= 0.0) {
            return None;
        }
        let (i, j) = (g.x as usize, g.y as usize);
        (i < self.side && j < self.side).then_some(j * self.side + i)
    }

    /// Adds the surface points of a depth image within `max_range_m`, sampling every
    /// `stride` pixels.
    pub fn integrate(&mut self, depth: &DepthImage, max_range_m: f32, stride: u32) {
        if !depth.pose.is_valid() {
            return;
        }
        let eye = depth.pose.position_m();
        let stride = stride.max(1);
        for v in (0..depth.height()).step_by(stride as usize) {
            for u in (0..depth.width()).step_by(stride as usize) {
                let Some(p) = depth.point_at(u, v) else {
                    continue;
                };
                if eye.distance(p) > max_range_m {
                    continue;
                }
                if let Some(k) = self.cell(p.truncate()) {
                    if p.z > self.max_z[k] {
                        self.second_z[k] = self.max_z[k];
                        self.max_z[k] = p.z;
                    } else if p.z > self.second_z[k] {
                        self.second_z[k] = p.z;
                    }
                    if p.z < self.min_z[k] {
                        self.min_z[k] = p.z;
                        self.lower_ground(k, p.z);
                    }
                }
            }
        }
    }

    /// The state of the cell containing `p`: an obstacle when its highest point stands
    /// more than 0.4 m above the lowest point seen in its 5x5 neighbourhood.
    pub fn state(&self, p: Vec2) -> CellState {
        let Some(k) = self.cell(p) else {
            return CellState::Unknown;
        };
        let top = self.max_z[k];
        if !top.is_finite() {
            return CellState::Unknown;
        }
        let ground = self.ground_z[k];
        if top - ground > paper::OBSTACLE_HEIGHT_M {
            CellState::Obstacle
        } else {
            CellState::Free
        }
    }

    /// A new lowest point `z` in cell `k`: the local ground of its 5x5 neighbourhood.
    fn lower_ground(&mut self, k: usize, z: f32) {
        let side = self.side as i64;
        let (i, j) = ((k % self.side) as i64, (k / self.side) as i64);
        for y in (j - 2).max(0)..=(j + 2).min(side - 1) {
            for x in (i - 2).max(0)..=(i + 2).min(side - 1) {
                let n = (y * side + x) as usize;
                self.ground_z[n] = self.ground_z[n].min(z);
            }
        }
    }

    /// Marks the cell at `p` an obstacle (a stalled route's cell ahead).
    pub fn mark_blocked(&mut self, p: Vec2) {
        if let Some(k) = self.cell(p) {
            let base = if self.min_z[k].is_finite() {
                self.min_z[k]
            } else {
                0.0
            };
            self.min_z[k] = base;
            self.lower_ground(k, base);
            self.max_z[k] = base + 2.0 * paper::OBSTACLE_HEIGHT_M + 1.0;
            self.second_z[k] = self.max_z[k];
        }
    }
}
