//! A height map from the robot's own depth (paper, Secs. "Ground Search Policy" and
//! "Route guide"): 0.5 m cells keeping the highest and lowest points seen, a cell an
//! obstacle when its highest point stands more than 0.4 m above the local ground (the
//! lowest point seen in its 5x5 neighbourhood).
//!
//! Only returns the sensor states accurate to a quarter of the obstacle height count
//! (`DepthImage::sigma_at_m`): a stereo camera's error grows with the square of depth
//! (0.5 m at 5 m for the full stack's), and the extremes of noisier returns raise walls and
//! dig pits on open ground. Lite's depth is exact and counts to the full range.
//!
//! The map covers the whole search area but stores it in 16 m tiles allocated on first
//! write: a robot sees a small part of the area, and a mission starts without touching
//! megabytes it may never use.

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

/// Returns whose stated error exceeds this are left out, metres: a quarter of the obstacle
/// height (a cell's local ground is the lowest of 25 cells, about two sigma low).
pub const MAX_SIGMA_M: f32 = 0.25 * paper::OBSTACLE_HEIGHT_M;

/// Cells along a tile's side.
const TILE: usize = 32;

/// One tile's cells, row-major.
#[derive(Clone, Debug)]
struct Tile {
    max_z: [f32; TILE * TILE],
    min_z: [f32; TILE * TILE],
    /// The lowest point seen in each cell's 5x5 neighbourhood (the local ground), kept up
    /// to date as points arrive: `min_z` only ever falls, so a running minimum is exact.
    ground_z: [f32; TILE * TILE],
}

impl Tile {
    fn unseen() -> Box<Self> {
        Box::new(Self {
            max_z: [f32::NEG_INFINITY; TILE * TILE],
            min_z: [f32::INFINITY; TILE * TILE],
            ground_z: [f32::INFINITY; TILE * TILE],
        })
    }
}

/// The state of cell `at` of `tile`.
#[inline]
fn tile_state(tile: &Tile, at: usize) -> CellState {
    let (Some(top), Some(ground)) = (tile.max_z.get(at), tile.ground_z.get(at)) else {
        return CellState::Unknown;
    };
    if !top.is_finite() {
        CellState::Unknown
    } else if top - ground > paper::OBSTACLE_HEIGHT_M {
        CellState::Obstacle
    } else {
        CellState::Free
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
    /// The last depth image integrated and how: the same image again adds nothing (a
    /// cell's highest and lowest points are a running max and min, and only
    /// `mark_blocked`, which forgets it, sets them otherwise), so it is skipped.
    last: Option<(DepthImage, f32, u32)>,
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
        let tiles_across = side.div_ceil(TILE);
        Self {
            origin_m: centre_m - Vec2::splat(half),
            side,
            tiles_across,
            tiles: vec![None; tiles_across * tiles_across],
            last: None,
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

    /// Adds the surface points of a depth image within `max_range_m`, sampling every
    /// `stride` pixels.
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
        for v in (0..depth.height()).step_by(stride as usize) {
            for u in (0..depth.width()).step_by(stride as usize) {
                let Some(p) = depth.point_at(u, v) else {
                    continue;
                };
                if eye.distance(p) > max_range_m {
                    continue;
                }
                let z_cam = depth.depth_at(u, v).unwrap_or(f32::INFINITY);
                if depth.sigma_at_m(z_cam) > MAX_SIGMA_M {
                    continue;
                }
                self.add_point(p.truncate(), p.z);
            }
        }
    }

    fn add_point(&mut self, p: Vec2, z: f32) {
        let Some((i, j)) = self.grid(p) else { return };
        let Some(c) = self.at(i, j) else { return };
        let Some(tile) = self.tile_mut(c) else { return };
        tile.max_z[c.at] = tile.max_z[c.at].max(z);
        if z < tile.min_z[c.at] {
            tile.min_z[c.at] = z;
            self.lower_ground(i, j, z);
        }
    }

    /// The state of the cell containing `p`: an obstacle when its highest point stands
    /// more than 0.4 m above the lowest point seen in its 5x5 neighbourhood.
    pub fn state(&self, p: Vec2) -> CellState {
        let Some(c) = self.grid(p).and_then(|(i, j)| self.at(i, j)) else {
            return CellState::Unknown;
        };
        self.state_of(c)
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
        self.tiles
            .get(c.tile)
            .and_then(Option::as_deref)
            .map_or(CellState::Unknown, |tile| tile_state(tile, c.at))
    }

    /// A new lowest point `z` in cell (i, j): the local ground of its 5x5 neighbourhood.
    fn lower_ground(&mut self, i: usize, j: usize, z: f32) {
        let last = self.side - 1;
        // Most neighbourhoods lie inside one tile: that tile, borrowed once.
        let (ti, tj) = (i % TILE, j % TILE);
        if (2..TILE - 2).contains(&ti)
            && (2..TILE - 2).contains(&tj)
            && i + 2 <= last
            && j + 2 <= last
        {
            if let Some(tile) = self.at(i, j).and_then(|c| self.tile_mut(c)) {
                for y in tj - 2..=tj + 2 {
                    for g in &mut tile.ground_z[y * TILE + ti - 2..=y * TILE + ti + 2] {
                        *g = g.min(z);
                    }
                }
            }
            return;
        }
        for y in j.saturating_sub(2)..=(j + 2).min(last) {
            for x in i.saturating_sub(2)..=(i + 2).min(last) {
                let Some(c) = self.at(x, y) else { continue };
                if let Some(tile) = self.tile_mut(c) {
                    tile.ground_z[c.at] = tile.ground_z[c.at].min(z);
                }
            }
        }
    }

    /// Marks the cell at `p` an obstacle (a stalled route's cell ahead).
    pub fn mark_blocked(&mut self, p: Vec2) {
        // It may lower a cell's highest point: the next image is integrated in full.
        self.last = None;
        let Some((i, j)) = self.grid(p) else { return };
        let Some(c) = self.at(i, j) else { return };
        let Some(tile) = self.tile_mut(c) else { return };
        let base = if tile.min_z[c.at].is_finite() {
            tile.min_z[c.at]
        } else {
            0.0
        };
        tile.min_z[c.at] = base;
        tile.max_z[c.at] = base + 2.0 * paper::OBSTACLE_HEIGHT_M + 1.0;
        self.lower_ground(i, j, base);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell's highest, lowest and ground heights, for comparing maps.
    fn cells(map: &HeightMap) -> Vec<(f32, f32, f32)> {
        map.tiles
            .iter()
            .flatten()
            .flat_map(|t| (0..TILE * TILE).map(|k| (t.max_z[k], t.min_z[k], t.ground_z[k])))
            .collect()
    }

    /// The same image again is skipped, and a map that forgot it (after `mark_blocked`)
    /// integrates it in full: either way the map is what integrating every image gives.
    #[test]
    fn an_image_integrated_again_changes_nothing_and_is_skipped() {
        use crate::camera::{CameraPose, Intrinsics};
        use glam::Vec3;
        let k = Intrinsics::PAPER.at_resolution(40, 30);
        let image = |x_m: f32| DepthImage {
            intrinsics: k,
            pose: CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 1.5), 0.0, 0.0),
            depth_m: std::sync::Arc::from(vec![x_m; (k.width_px * k.height_px) as usize]),
            sigma_k_per_m: 0.0,
        };
        let wall = Vec2::new(3.0, 0.0);
        let mut once = HeightMap::new(Vec2::ZERO, 20.0);
        once.integrate(&image(3.0), 12.0, 1);
        assert_eq!(once.state(wall), CellState::Obstacle);
        let mut twice = once.clone();
        twice.integrate(&image(3.0), 12.0, 1);
        assert_eq!(cells(&twice), cells(&once));
        // Marking lowers the wall cell's top; the image seen again raises it back.
        let mut marked = once.clone();
        marked.mark_blocked(wall);
        let lowered = cells(&marked);
        marked.integrate(&image(3.0), 12.0, 1);
        let mut full = once.clone();
        full.mark_blocked(wall);
        full.last = None;
        full.integrate(&image(3.0), 12.0, 1);
        assert_eq!(cells(&marked), cells(&full));
        assert_ne!(cells(&marked), lowered, "the wall's top came back");
        // Another image is integrated.
        let mut other = once.clone();
        other.integrate(&image(5.0), 12.0, 1);
        assert_eq!(other.state(Vec2::new(5.0, 0.0)), CellState::Obstacle);
    }

    #[test]
    fn a_wall_beside_seen_ground_is_an_obstacle_across_a_tile_edge() {
        let mut map = HeightMap::new(Vec2::ZERO, 40.0);
        // Tiles are 16 m: x = -24 m is a tile edge (the map starts at -40 m).
        let ground = Vec2::new(-24.3, 5.0);
        let wall = Vec2::new(-23.8, 5.0);
        assert_eq!(map.state(wall), CellState::Unknown);
        map.add_point(ground, 0.1);
        map.add_point(wall, 0.3);
        assert_eq!(map.state(wall), CellState::Free);
        map.add_point(wall, 1.2);
        assert_eq!(map.state(wall), CellState::Obstacle);
        assert_eq!(map.state(ground), CellState::Free);
        // Beyond the 5x5 neighbourhood the ground does not count.
        let far = Vec2::new(-21.0, 5.0);
        map.add_point(far, 1.2);
        assert_eq!(map.state(far), CellState::Free);
        // Outside the map, and never written, it is unknown.
        assert_eq!(map.state(Vec2::new(100.0, 0.0)), CellState::Unknown);
        map.mark_blocked(Vec2::new(30.0, 30.0));
        assert_eq!(map.state(Vec2::new(30.0, 30.0)), CellState::Obstacle);
    }

    /// Cells read by index say what cells read by point say, inside the map, at its
    /// edges and beyond them; neighbouring indices are neighbouring cells.
    #[test]
    fn cells_read_by_index_are_the_cells_read_by_point() {
        let mut map = HeightMap::new(Vec2::new(3.0, -2.0), 20.0);
        let mut rng = crate::rng::Rng::new(7, "cell index");
        for _ in 0..3000 {
            let p = Vec2::new(rng.range(-18.0, 24.0), rng.range(-23.0, 19.0));
            map.add_point(p, rng.range(-0.2, 0.1));
            if rng.chance(0.3) {
                map.add_point(p + Vec2::new(0.5, 0.0), 1.0);
            }
        }
        let (mut free, mut blocked, mut walled) = (0, 0, 0);
        for _ in 0..5000 {
            let p = Vec2::new(rng.range(-30.0, 36.0), rng.range(-35.0, 31.0));
            let (i, j) = map.cell_index(p).unwrap();
            assert_eq!(map.state_at(i, j), map.state(p), "{p}");
            let walls = map.state(p) == CellState::Free
                && [(1, 0), (-1, 0), (0, 1), (0, -1)]
                    .iter()
                    .any(|(di, dj)| map.state_at(i + di, j + dj) == CellState::Obstacle);
            assert_eq!(map.state_and_walls_at(i, j), (map.state(p), walls), "{p}");
            walled += usize::from(walls);
            let east = p + Vec2::new(paper::HEIGHT_MAP_CELL_M, 0.0);
            if map.cell_index(east) == Some((i + 1, j)) {
                assert_eq!(map.state_at(i + 1, j), map.state(east), "{east}");
            }
            free += usize::from(map.state(p) == CellState::Free);
            blocked += usize::from(map.state(p) == CellState::Obstacle);
        }
        assert!(
            free > 500 && blocked > 200,
            "{free} free, {blocked} blocked"
        );
        assert!(walled > 100, "{walled} beside a wall");
        assert_eq!(map.cell_index(Vec2::NAN), None);
        assert_eq!(map.state_at(-1, 0), CellState::Unknown);
        assert_eq!(map.state_at(0, i64::MAX), CellState::Unknown);
    }

    #[test]
    fn the_local_ground_is_the_lowest_point_of_each_five_by_five() {
        // Against a brute-force recomputation from the points themselves, inside tiles
        // and across their edges.
        let mut map = HeightMap::new(Vec2::ZERO, 20.0);
        let mut rng = crate::rng::Rng::new(3, "height map");
        let mut points = Vec::new();
        for _ in 0..3000 {
            let p = Vec2::new(rng.range(-19.9, 19.9), rng.range(-19.9, 19.9));
            let z = rng.range(0.0, 1.2);
            map.add_point(p, z);
            points.push((p, z));
        }
        let cell = |p: Vec2| map.grid(p);
        let mut checked = 0;
        for _ in 0..2000 {
            let q = Vec2::new(rng.range(-19.9, 19.9), rng.range(-19.9, 19.9));
            let Some((i, j)) = cell(q) else { continue };
            let near = |(a, b): (usize, usize), r: usize| a.abs_diff(i) <= r && b.abs_diff(j) <= r;
            let top = points
                .iter()
                .filter(|(p, _)| cell(*p).is_some_and(|c| near(c, 0)))
                .map(|(_, z)| *z)
                .fold(f32::NEG_INFINITY, f32::max);
            let ground = points
                .iter()
                .filter(|(p, _)| cell(*p).is_some_and(|c| near(c, 2)))
                .map(|(_, z)| *z)
                .fold(f32::INFINITY, f32::min);
            let want = if !top.is_finite() {
                CellState::Unknown
            } else if top - ground > paper::OBSTACLE_HEIGHT_M {
                CellState::Obstacle
            } else {
                CellState::Free
            };
            assert_eq!(map.state(q), want, "cell ({i}, {j})");
            checked += usize::from(want != CellState::Unknown);
        }
        assert!(checked > 500, "{checked}");
    }
}
