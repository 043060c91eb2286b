//! A height map from the robot's own depth (paper, Secs. "Ground Search Policy" and
//! "Route guide"): 0.5 m cells keeping the height of the highest surface seen, a cell an
//! obstacle when that surface stands more than 0.4 m above the local ground.
//!
//! A maximum of raw noisy returns is biased upward (a stereo camera's error grows with the
//! square of depth: 0.5 m at 20 m for the robot's, [`crate::perception::StereoModel`]), so
//! each cell keeps a height estimate and its variance, as elevation mapping on legged
//! robots does (Fankhauser et al. 2014, 2018). A return's variance is the camera's stated
//! z-error carried along its ray to height. A frame's returns in one cell are first merged
//! into one measurement (their shared patch error does not average away within a frame);
//! the measurement is then fused by its variance when consistent with the estimate (within
//! [`MAHALANOBIS_GATE`] sigmas), replaces it when clearly higher (the cell's highest surface
//! wins: a wall top over the ground beside it), and is ignored when clearly lower. A
//! clearly higher measurement replaces the estimate only when the next clearly higher one
//! agrees with it (no consistent one between): with hundreds of cells a frame, a 2.5-sigma
//! upward draw is common, two in a row in one cell are not.
//!
//! The local ground of a cell is the lowest upper bound (estimate + [`CONFIDENCE_SIGMAS`]
//! sigma) in its 5x5 neighbourhood: the lowest of 25 noisy estimates would sit about two
//! sigma low. A cell is an obstacle when its lower bound stands more than 0.4 m above that
//! ground, free when its upper bound does not, and unknown until it is one or the other (a
//! cell seen only from far away): so a hovering UAV's frames, fused, make a map it can
//! route on, and one noisy frame makes neither walls nor free ground.
//!
//! The map covers the whole search area but stores it in 16 m tiles allocated on first
//! write: a robot sees a small part of the area, and a mission starts without touching
//! megabytes it may never use.

use glam::Vec2;

use crate::paper;
use crate::perception::{DepthImage, StereoModel};

/// What the map says of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellState {
    /// Never seen, or not yet seen well enough to tell.
    Unknown,
    /// Seen, traversable.
    Free,
    /// Seen, taller than the obstacle threshold above the local ground.
    Obstacle,
}

/// A measurement further from a cell's estimate than this many sigmas (of the two
/// variances together) is not fused with it: higher replaces it, lower is ignored
/// (elevation_mapping's default Mahalanobis threshold).
pub const MAHALANOBIS_GATE: f32 = 2.5;

/// Sigmas of confidence in a cell's state: an obstacle's estimate minus this many sigma
/// stands above the threshold, a free cell's plus this many does not (about 98% one-sided).
pub const CONFIDENCE_SIGMAS: f32 = 2.0;

/// The least sigma a return is given, metres: the spread of heights within a 0.5 m cell of
/// sloping ground, for a sensor that states no error (a test's exact depth).
pub const MIN_SIGMA_M: f32 = 0.02;

/// Cells along a tile's side.
const TILE: usize = 32;

/// One tile's cells, row-major.
#[derive(Clone, Debug)]
struct Tile {
    /// The fused height of the cell's highest surface, metres (meaningless while unseen).
    height_m: [f32; TILE * TILE],
    /// Its variance, m^2; infinite while unseen.
    var_m2: [f32; TILE * TILE],
    /// A clearly higher surface seen once, waiting for a second sight to replace the
    /// estimate (its variance infinite when there is none).
    candidate_m: [f32; TILE * TILE],
    /// Its variance, m^2.
    candidate_var_m2: [f32; TILE * TILE],
    /// A floor set by [`HeightMap::mark_blocked`] (infinite otherwise): the cell's own
    /// ground.
    floor_m: [f32; TILE * TILE],
    /// The cell's own low bound ([`Tile::low_bound`]), kept as the estimate and floor
    /// change: the local grounds around it read it.
    bound_m: [f32; TILE * TILE],
    /// The local ground: the lowest upper bound (or floor) in the 5x5 neighbourhood.
    ground_m: [f32; TILE * TILE],
}

impl Tile {
    fn unseen() -> Box<Self> {
        Box::new(Self {
            height_m: [0.0; TILE * TILE],
            var_m2: [f32::INFINITY; TILE * TILE],
            candidate_m: [0.0; TILE * TILE],
            candidate_var_m2: [f32::INFINITY; TILE * TILE],
            floor_m: [f32::INFINITY; TILE * TILE],
            bound_m: [f32::INFINITY; TILE * TILE],
            ground_m: [f32::INFINITY; TILE * TILE],
        })
    }

    /// Recomputes cell `at`'s kept bound from its estimate and floor; returns the
    /// (old, new) bound.
    fn update_bound(&mut self, at: usize) -> (f32, f32) {
        let new = self.low_bound(at);
        (std::mem::replace(&mut self.bound_m[at], new), new)
    }

    /// The cell's upper bound on its surface, or its floor, whichever is lower.
    fn low_bound(&self, at: usize) -> f32 {
        let upper = self.height_m[at] + CONFIDENCE_SIGMAS * self.var_m2[at].sqrt();
        upper.min(self.floor_m[at])
    }
}

/// The state of cell `at` of `tile`.
#[inline]
fn tile_state(tile: &Tile, at: usize) -> CellState {
    let (Some(h), Some(var), Some(ground)) = (
        tile.height_m.get(at),
        tile.var_m2.get(at),
        tile.ground_m.get(at),
    ) else {
        return CellState::Unknown;
    };
    if !var.is_finite() || !ground.is_finite() {
        return CellState::Unknown;
    }
    let margin = CONFIDENCE_SIGMAS * var.sqrt();
    if h - margin - ground > paper::OBSTACLE_HEIGHT_M {
        CellState::Obstacle
    } else if h + margin - ground <= paper::OBSTACLE_HEIGHT_M {
        CellState::Free
    } else {
        CellState::Unknown
    }
}

/// A height and its variance, fused by the map's rule: consistent measurements by their
/// variances, a clearly higher one replaces, a clearly lower one is ignored.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Estimate {
    height_m: f32,
    var_m2: f32,
}

/// What folding a measurement into an estimate did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Fusion {
    /// Consistent: fused by the variances.
    Fused,
    /// Clearly higher (or the first): it replaced the estimate.
    Replaced,
    /// Clearly lower: ignored.
    Ignored,
}

impl Estimate {
    /// Folds `m` in.
    fn fuse(&mut self, m: Estimate) -> Fusion {
        if !self.var_m2.is_finite() {
            *self = m;
            return Fusion::Replaced;
        }
        let d = m.height_m - self.height_m;
        let total = (self.var_m2 + m.var_m2).max(f32::MIN_POSITIVE);
        if d * d <= MAHALANOBIS_GATE * MAHALANOBIS_GATE * total {
            self.height_m += d * self.var_m2 / total;
            self.var_m2 = self.var_m2 * m.var_m2 / total;
            Fusion::Fused
        } else if d > 0.0 {
            *self = m;
            Fusion::Replaced
        } else {
            Fusion::Ignored
        }
    }
}

/// A cell: its tile and its place in the tile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct CellRef {
    tile: usize,
    at: usize,
}

/// The height map.
#[derive(Clone, Debug)]
pub struct HeightMap {
    origin_m: Vec2,
    /// Cells along the map's side.
    side: usize,
    /// Tiles along the map's side.
    tiles_across: usize,
    tiles: Vec<Option<Box<Tile>>>,
    /// The last depth image integrated and how: the same image again would count its
    /// returns twice, so it is skipped.
    last: Option<(DepthImage, f32, u32)>,
    /// A frame's returns, (cell, height, variance), reused from frame to frame.
    returns: Vec<(u32, f32, f32)>,
}

mod frame;

impl HeightMap {
    /// A map of the square of half side `half_extent_m` around `centre_m`.
    pub fn new(centre_m: Vec2, half_extent_m: f32) -> Self {
        let half = if half_extent_m.is_finite() {
            half_extent_m.clamp(1.0, 1000.0)
        } else {
            50.0
        };
        let side = (2.0 * half / paper::HEIGHT_MAP_CELL_M).ceil() as usize;
        let tiles_across = side.div_ceil(TILE);
        Self {
            origin_m: centre_m - Vec2::splat(half),
            side,
            tiles_across,
            tiles: vec![None; tiles_across * tiles_across],
            last: None,
            returns: Vec::new(),
        }
    }

    /// The cell at grid coordinates (i, j), if inside the map.
    fn at(&self, i: usize, j: usize) -> Option<CellRef> {
        (i < self.side && j < self.side).then(|| CellRef {
            tile: (j / TILE) * self.tiles_across + i / TILE,
            at: (j % TILE) * TILE + i % TILE,
        })
    }

    fn grid(&self, p: Vec2) -> Option<(usize, usize)> {
        let g = (p - self.origin_m) / paper::HEIGHT_MAP_CELL_M;
        if !(g.x >= 0.0 && g.y >= 0.0) {
            return None;
        }
        let (i, j) = (g.x as usize, g.y as usize);
        (i < self.side && j < self.side).then_some((i, j))
    }

    fn tile_mut(&mut self, c: CellRef) -> Option<&mut Tile> {
        let slot = self.tiles.get_mut(c.tile)?;
        Some(slot.get_or_insert_with(Tile::unseen))
    }

    fn tile(&self, c: CellRef) -> Option<&Tile> {
        self.tiles.get(c.tile).and_then(Option::as_deref)
    }

    /// The state of the cell containing `p`: an obstacle when its fused height stands
    /// confidently more than 0.4 m above its local ground, free when confidently not.
    pub fn state(&self, p: Vec2) -> CellState {
        let Some(c) = self.grid(p).and_then(|(i, j)| self.at(i, j)) else {
            return CellState::Unknown;
        };
        self.state_of(c)
    }

    /// The fused height of the highest surface in the cell containing `p` and its sigma,
    /// metres, if the cell was seen.
    pub fn height_at(&self, p: Vec2) -> Option<(f32, f32)> {
        let c = self.grid(p).and_then(|(i, j)| self.at(i, j))?;
        let tile = self.tile(c)?;
        let var = tile.var_m2[c.at];
        var.is_finite().then(|| (tile.height_m[c.at], var.sqrt()))
    }

    /// The grid coordinates of the cell containing `p`, cells outside the map counted on
    /// (`None` only for a point that is not finite): a walk over the map cell by cell,
    /// with [`HeightMap::state_at`], needs no point arithmetic of its own.
    pub fn cell_index(&self, p: Vec2) -> Option<(i64, i64)> {
        let g = ((p - self.origin_m) / paper::HEIGHT_MAP_CELL_M).floor();
        g.is_finite().then_some((g.x as i64, g.y as i64))
    }

    /// The state of the cell at grid coordinates `(i, j)` (as [`HeightMap::cell_index`]
    /// gives them): [`CellState::Unknown`] outside the map.
    pub fn state_at(&self, i: i64, j: i64) -> CellState {
        let (Ok(i), Ok(j)) = (usize::try_from(i), usize::try_from(j)) else {
            return CellState::Unknown;
        };
        self.at(i, j)
            .map_or(CellState::Unknown, |c| self.state_of(c))
    }

    /// The state of the cell at grid coordinates `(i, j)` and, for a free cell, whether
    /// one of its four edge neighbours is an obstacle (false for any other cell): what
    /// [`HeightMap::state_at`] says of the five, the tile read once where they share it.
    pub fn state_and_walls_at(&self, i: i64, j: i64) -> (CellState, bool) {
        let edge = |x: i64| !(1..TILE as i64 - 1).contains(&x.rem_euclid(TILE as i64));
        let side = self.side as i64;
        if edge(i) || edge(j) || !(0..side).contains(&i) || !(0..side).contains(&j) {
            let state = self.state_at(i, j);
            let walls = state == CellState::Free
                && [(1, 0), (-1, 0), (0, 1), (0, -1)]
                    .iter()
                    .any(|(di, dj)| self.state_at(i + di, j + dj) == CellState::Obstacle);
            return (state, walls);
        }
        let (i, j) = (i as usize, j as usize);
        let Some(tile) = self
            .tiles
            .get((j / TILE) * self.tiles_across + i / TILE)
            .and_then(Option::as_deref)
        else {
            return (CellState::Unknown, false);
        };
        let at = (j % TILE) * TILE + i % TILE;
        let state = tile_state(tile, at);
        let walls = state == CellState::Free
            && [at + 1, at - 1, at + TILE, at - TILE]
                .iter()
                .any(|k| tile_state(tile, *k) == CellState::Obstacle);
        (state, walls)
    }

    fn state_of(&self, c: CellRef) -> CellState {
        self.tile(c)
            .map_or(CellState::Unknown, |tile| tile_state(tile, c.at))
    }

    /// Marks the cell at `p` an obstacle (a stalled route's cell ahead): its own ground
    /// is its local ground (or 0), and its surface stands well above it. Nothing a later
    /// frame sees lowers it (a lower surface is ignored).
    pub fn mark_blocked(&mut self, p: Vec2) {
        let Some((i, j)) = self.grid(p) else { return };
        let Some(c) = self.at(i, j) else { return };
        let Some(tile) = self.tile_mut(c) else { return };
        let ground = tile.ground_m[c.at];
        let base = if ground.is_finite() { ground } else { 0.0 };
        let top = base + 2.0 * paper::OBSTACLE_HEIGHT_M + 1.0;
        let seen = tile.var_m2[c.at].is_finite();
        if !seen || tile.height_m[c.at] < top {
            tile.height_m[c.at] = top;
        }
        tile.var_m2[c.at] = MIN_SIGMA_M * MIN_SIGMA_M;
        tile.floor_m[c.at] = tile.floor_m[c.at].min(base);
        let (old, new) = tile.update_bound(c.at);
        self.update_ground_around(i, j, old, new);
    }
}

/// The variance of a return's height from the camera's stated z-error: the error moves
/// the point along its pixel ray, whose vertical part per metre of z-depth is
/// `rise_per_z`.
fn height_var_m2(depth: &DepthImage, z_m: f32, rise_per_z: f32) -> f32 {
    let sigma = (depth.sigma_at_m(z_m) * rise_per_z.abs()).max(MIN_SIGMA_M);
    sigma * sigma
}

/// The share of a return's variance common to one patch of one frame (the robot's camera's
/// datasheet figure).
fn shared_fraction() -> f32 {
    StereoModel::D455.shared_variance_fraction.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests;
