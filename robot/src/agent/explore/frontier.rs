//! Frontier exploration (Yamauchi 1997, "A frontier-based approach for autonomous
//! exploration"; paper, Sec. "Comparison Methods", Frontier): on a robot's own explored
//! grid, the frontier is the explored ground that borders unexplored ground inside the
//! disk; its blocks are clustered, each cluster thinned to representatives, and a
//! representative is chosen by utility = information gain - lambda * travel cost -
//! teammate-claim penalty.
//!
//! The explored grid is the belief's observed mask ([`LogOddsGrid::observed`]: the cells
//! the robot's own depth showed, within its sensing radius), read in square blocks
//! ([`ExploredMap`]) because a coarse depth image observes a speckle of cells. Everything
//! here is a pure function of the grid and plain inputs, for the frontier baselines and
//! for a planner tool (`NextFrontier`) alike.

use glam::Vec2;

use crate::agent::tuning::{FRONTIER_HOLE_FILL_NEIGHBOURS, FRONTIER_MIN_CLUSTER_BLOCKS};
use crate::belief::grid::CELL_M;
use crate::belief::LogOddsGrid;

/// One frontier representative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frontier {
    /// Where to go: the centre of the member block nearest its piece's centroid, world x
    /// and y, metres.
    pub point_m: Vec2,
    /// The cluster (connected frontier blocks) it stands for, numbered in scan order.
    pub cluster: usize,
    /// Frontier blocks in its piece of the cluster.
    pub blocks: usize,
    /// Frontier blocks in its whole cluster.
    pub cluster_blocks: usize,
    /// Information gain: the unexplored share of the disk's blocks within the gain radius
    /// of [`Frontier::point_m`], 0-1.
    pub gain: f32,
}

/// How frontiers are read off a grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontierParams {
    /// Block width, metres (rounded to whole cells, at least one).
    pub block_m: f32,
    /// Clusters longer than this are cut into pieces about this wide, one representative
    /// each (the paper thins at the robot's spacing s), metres.
    pub piece_m: f32,
    /// The information gain counts unexplored ground within this, metres.
    pub gain_radius_m: f32,
}

/// The weights of the utility.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UtilityWeights {
    /// Per unit of [`Frontier::gain`].
    pub gain: f32,
    /// Lambda, per metre of straight-line travel from the robot.
    pub travel_per_m: f32,
    /// The penalty at the partner's claimed frontier, fading linearly to zero at
    /// [`UtilityWeights::claim_radius_m`].
    pub claim_penalty: f32,
    /// See [`UtilityWeights::claim_penalty`], metres.
    pub claim_radius_m: f32,
}

/// The observed grid read in blocks: which blocks lie in the disk, which are explored
/// (an observed cell in them, or a hole closed by its neighbours) and which are frontier.
#[derive(Clone, Debug)]
pub struct ExploredMap {
    block_m: f32,
    /// Blocks per side.
    side: usize,
    /// The south-west corner of block 0, metres.
    origin_m: Vec2,
    inside: Vec<bool>,
    explored: Vec<bool>,
    frontier: Vec<bool>,
}

impl ExploredMap {
    /// `grid`'s observed cells in blocks of `block_m` (whole cells, at least one): a
    /// block is inside when one of its cells is, explored when one of its inside cells was
    /// observed or when at least [`FRONTIER_HOLE_FILL_NEIGHBOURS`] of its eight neighbours
    /// are, and frontier when it is explored and a 4-neighbour is inside and unexplored.
    pub fn from_grid(grid: &LogOddsGrid, block_m: f32) -> Self {
        let cells = (block_m / CELL_M).round().max(1.0) as usize;
        let grid_side = grid.side();
        let side = grid_side.div_ceil(cells).max(1);
        let origin_m = grid.cell_centre(0) - Vec2::splat(0.5 * CELL_M);
        let mut inside = vec![false; side * side];
        let mut observed = vec![false; side * side];
        let rows = grid
            .inside()
            .chunks(grid_side)
            .zip(grid.observed().chunks(grid_side));
        for (row, (in_row, seen_row)) in rows.enumerate() {
            let first = (row / cells) * side;
            let blocks = in_row.chunks(cells).zip(seen_row.chunks(cells));
            for (b, (ins, seen)) in (first..).zip(blocks) {
                let (mut any_in, mut any_seen) = (false, false);
                for (is_in, s) in ins.iter().zip(seen) {
                    any_in |= *is_in;
                    any_seen |= *is_in && *s;
                }
                if let (true, Some(i), Some(o)) = (any_in, inside.get_mut(b), observed.get_mut(b)) {
                    *i = true;
                    *o |= any_seen;
                }
            }
        }
        let mut map = Self {
            block_m: cells as f32 * CELL_M,
            side,
            origin_m,
            inside,
            explored: observed,
            frontier: Vec::new(),
        };
        map.close_holes();
        map.frontier = map.rims();
        map
    }

    /// Closes holes: an unexplored inside block with enough explored neighbours.
    fn close_holes(&mut self) {
        let n = self.side;
        let explored = &self.explored;
        let at = |x: usize, y: usize| usize::from(explored[y * n + x]);
        let mut filled = vec![false; n * n];
        for y in 0..n {
            let (y0, y1) = (y.saturating_sub(1), (y + 1).min(n - 1));
            for x in 0..n {
                let b = y * n + x;
                if !self.inside[b] {
                    continue;
                }
                if explored[b] {
                    filled[b] = true;
                    continue;
                }
                let (x0, x1) = (x.saturating_sub(1), (x + 1).min(n - 1));
                let around: usize = (y0..=y1)
                    .flat_map(|yy| (x0..=x1).map(move |xx| (xx, yy)))
                    .map(|(xx, yy)| at(xx, yy))
                    .sum();
                filled[b] = around >= FRONTIER_HOLE_FILL_NEIGHBOURS;
            }
        }
        self.explored = filled;
    }

    /// Per block, whether it is explored and borders an unexplored inside 4-neighbour.
    fn rims(&self) -> Vec<bool> {
        let n = self.side;
        let open = |b: usize| self.inside[b] && !self.explored[b];
        (0..n * n)
            .map(|b| {
                let (x, y) = (b % n, b / n);
                self.explored[b]
                    && ((x + 1 < n && open(b + 1))
                        || (x > 0 && open(b - 1))
                        || (y + 1 < n && open(b + n))
                        || (y > 0 && open(b - n)))
            })
            .collect()
    }

    fn neighbours8(&self, b: usize) -> impl Iterator<Item = usize> + '_ {
        self.offsets(b, &crate::agent::motion::route::NEIGHBOURS)
    }

    fn offsets<'a>(&'a self, b: usize, d: &'a [(i64, i64)]) -> impl Iterator<Item = usize> + 'a {
        let n = self.side as i64;
        let (i, j) = ((b % self.side) as i64, (b / self.side) as i64);
        d.iter().filter_map(move |(di, dj)| {
            let (x, y) = (i + di, j + dj);
            ((0..n).contains(&x) && (0..n).contains(&y)).then_some((y * n + x) as usize)
        })
    }

    /// Block width, metres.
    pub fn block_m(&self) -> f32 {
        self.block_m
    }

    /// The centre of block `b`, world x and y, metres.
    pub fn block_centre(&self, b: usize) -> Vec2 {
        let ij = Vec2::new((b % self.side) as f32, (b / self.side) as f32);
        self.origin_m + (ij + 0.5) * self.block_m
    }

    /// The centres of every frontier block, in row-major order from the south-west.
    pub fn frontier_blocks(&self) -> impl Iterator<Item = Vec2> + '_ {
        (0..self.frontier.len())
            .filter(|b| self.frontier[*b])
            .map(|b| self.block_centre(b))
    }

    /// Whether a frontier block's centre lies within `radius_m` of `p`.
    pub fn frontier_near(&self, p: Vec2, radius_m: f32) -> bool {
        self.frontier_blocks().any(|c| c.distance(p) <= radius_m)
    }

    /// The unexplored share of the inside blocks whose centres lie within `radius_m` of
    /// `p` (0 where none does).
    pub fn unexplored_share(&self, p: Vec2, radius_m: f32) -> f32 {
        let (mut inside, mut open) = (0usize, 0usize);
        let reach = (radius_m / self.block_m).ceil() as i64 + 1;
        let g = ((p - self.origin_m) / self.block_m).floor();
        let n = self.side as i64;
        for y in (g.y as i64 - reach).max(0)..(g.y as i64 + reach + 1).min(n) {
            for x in (g.x as i64 - reach).max(0)..(g.x as i64 + reach + 1).min(n) {
                let b = (y * n + x) as usize;
                if !self.inside[b] || self.block_centre(b).distance(p) > radius_m {
                    continue;
                }
                inside += 1;
                open += usize::from(!self.explored[b]);
            }
        }
        if inside == 0 {
            0.0
        } else {
            open as f32 / inside as f32
        }
    }

    /// The frontier clusters (8-connected frontier blocks, numbered in scan order), those
    /// of fewer than [`FRONTIER_MIN_CLUSTER_BLOCKS`] blocks dropped: each a list of blocks.
    pub fn clusters(&self) -> Vec<Vec<usize>> {
        let mut label = vec![usize::MAX; self.frontier.len()];
        let mut clusters = Vec::new();
        for start in 0..self.frontier.len() {
            if !self.frontier[start] || label[start] != usize::MAX {
                continue;
            }
            let id = clusters.len();
            let mut members = vec![start];
            label[start] = id;
            let mut k = 0;
            while let Some(&b) = members.get(k) {
                k += 1;
                for n in self.neighbours8(b) {
                    if self.frontier[n] && label[n] == usize::MAX {
                        label[n] = id;
                        members.push(n);
                    }
                }
            }
            members.sort_unstable();
            clusters.push(members);
        }
        clusters.retain(|c| c.len() >= FRONTIER_MIN_CLUSTER_BLOCKS);
        clusters
    }

    /// The thinned frontiers: each cluster cut into pieces of about `piece_m` across (a
    /// block, in row-major order, joins the first piece whose first block lies within half
    /// of `piece_m`, else starts one; a cluster that small is one piece), one
    /// representative per piece (the member block nearest the piece's centroid), its gain
    /// read within `gain_radius_m`. In cluster order, then piece order.
    pub fn frontiers(&self, piece_m: f32, gain_radius_m: f32) -> Vec<Frontier> {
        let reach = 0.5 * piece_m.max(self.block_m);
        let mut out = Vec::new();
        for (id, members) in self.clusters().iter().enumerate() {
            let mut pieces: Vec<(Vec2, Vec<Vec2>)> = Vec::new();
            for c in members.iter().map(|b| self.block_centre(*b)) {
                match pieces
                    .iter_mut()
                    .find(|(seed, _)| seed.distance(c) <= reach)
                {
                    Some((_, blocks)) => blocks.push(c),
                    None => pieces.push((c, vec![c])),
                }
            }
            for (_, centres) in &pieces {
                let centroid = centres.iter().copied().sum::<Vec2>() / centres.len() as f32;
                let point_m = centres
                    .iter()
                    .copied()
                    .min_by(|a, b| a.distance(centroid).total_cmp(&b.distance(centroid)))
                    .unwrap_or(centroid);
                out.push(Frontier {
                    point_m,
                    cluster: id,
                    blocks: centres.len(),
                    cluster_blocks: members.len(),
                    gain: self.unexplored_share(point_m, gain_radius_m),
                });
            }
        }
        out
    }
}

/// The thinned frontiers of `grid`'s observed cells ([`ExploredMap::frontiers`]).
pub fn frontiers(grid: &LogOddsGrid, params: &FrontierParams) -> Vec<Frontier> {
    ExploredMap::from_grid(grid, params.block_m).frontiers(params.piece_m, params.gain_radius_m)
}

/// The teammate-claim penalty at `p` for the partner's claimed frontier `claim_m`.
pub fn claim_penalty(p: Vec2, claim_m: Option<Vec2>, w: &UtilityWeights) -> f32 {
    claim_m.map_or(0.0, |c| {
        let d = p.distance(c);
        if d < w.claim_radius_m {
            w.claim_penalty * (1.0 - d / w.claim_radius_m.max(f32::EPSILON))
        } else {
            0.0
        }
    })
}

/// Yamauchi's utility of `f` for a robot at `from_m`: gain - lambda * travel - the
/// teammate-claim penalty.
pub fn utility(f: &Frontier, from_m: Vec2, claim_m: Option<Vec2>, w: &UtilityWeights) -> f32 {
    w.gain * f.gain
        - w.travel_per_m * f.point_m.distance(from_m)
        - claim_penalty(f.point_m, claim_m, w)
}

/// The frontier of highest [`utility`] plus `bonus` (VLFM's value map; zero for plain
/// frontier exploration), the first of equals; `None` for no frontier.
pub fn choose(
    frontiers: &[Frontier],
    from_m: Vec2,
    claim_m: Option<Vec2>,
    w: &UtilityWeights,
    bonus: &dyn Fn(&Frontier) -> f32,
) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
    for (i, f) in frontiers.iter().enumerate() {
        let score = utility(f, from_m, claim_m, w) + bonus(f);
        if best.is_none_or(|(_, s)| score > s) {
            best = Some((i, score));
        }
    }
    best.map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 40 m disk round the origin (80 x 80 one-metre cells) with the cells in `blob`
    /// observed.
    fn grid_with(blob: impl Fn(Vec2) -> bool) -> LogOddsGrid {
        let mut g = LogOddsGrid::new(Vec2::ZERO, 40.0);
        for k in 0..g.side() * g.side() {
            if g.inside()[k] && blob(g.cell_centre(k)) {
                g.set_observed(k);
            }
        }
        g
    }

    fn square(c: Vec2, half: f32) -> impl Fn(Vec2) -> bool {
        move |p: Vec2| (p - c).abs().max_element() < half
    }

    const WEIGHTS: UtilityWeights = UtilityWeights {
        gain: 1.0,
        travel_per_m: 0.01,
        claim_penalty: 0.5,
        claim_radius_m: 20.0,
    };

    /// The plain per-cell reading [`ExploredMap::from_grid`] replaced: each cell's block
    /// by division, the hole fill and the rim by neighbour lists.
    fn plain_blocks(g: &LogOddsGrid, cells: usize) -> (Vec<bool>, Vec<bool>, Vec<bool>) {
        let (gs, side) = (g.side(), g.side().div_ceil(cells));
        let (mut inside, mut seen) = (vec![false; side * side], vec![false; side * side]);
        for k in 0..gs * gs {
            let b = (k / gs / cells) * side + (k % gs) / cells;
            if g.inside()[k] {
                inside[b] = true;
                seen[b] |= g.observed()[k];
            }
        }
        let around = |b: usize, d: &[(i64, i64)]| -> Vec<usize> {
            let (i, j, n) = ((b % side) as i64, (b / side) as i64, side as i64);
            (d.iter())
                .map(|(di, dj)| (i + di, j + dj))
                .filter(|(x, y)| (0..n).contains(x) && (0..n).contains(y))
                .map(|(x, y)| (y * n + x) as usize)
                .collect()
        };
        let explored: Vec<bool> = (0..side * side)
            .map(|b| {
                let near = around(b, &crate::agent::motion::route::NEIGHBOURS);
                inside[b]
                    && (seen[b]
                        || near.iter().filter(|n| seen[**n]).count()
                            >= FRONTIER_HOLE_FILL_NEIGHBOURS)
            })
            .collect();
        let rim = (0..side * side)
            .map(|b| {
                let four = around(b, &[(1, 0), (-1, 0), (0, 1), (0, -1)]);
                explored[b] && four.iter().any(|n| inside[*n] && !explored[*n])
            })
            .collect();
        (inside, explored, rim)
    }

    #[test]
    fn blocks_read_as_the_plain_per_cell_computation() {
        // A pseudo-random speckle, dense in places and sparse in others, at every block
        // width the frontier methods and the tests use (and one that does not divide the
        // grid's side).
        let speckle = |p: Vec2| {
            let h = ((p.x * 7.3 + p.y * 13.1).sin() * 43758.5).fract().abs();
            h < 0.02 + 0.9 * (p.x / 40.0).powi(2)
        };
        let g = grid_with(speckle);
        for block_m in [1.0, 2.0, 3.0, 4.0] {
            let cells = (block_m / CELL_M).round() as usize;
            let map = ExploredMap::from_grid(&g, block_m);
            let (inside, explored, rim) = plain_blocks(&g, cells);
            assert_eq!(map.inside, inside, "{block_m}");
            assert_eq!(map.explored, explored, "{block_m}");
            assert_eq!(map.frontier, rim, "{block_m}");
            assert!(rim.iter().any(|r| *r), "{block_m}");
        }
    }

    #[test]
    fn the_frontier_is_exactly_the_rim_of_the_observed_blob() {
        // A 10 x 10 m square of observed cells: its 36 rim cells are frontier, nothing
        // inside it or outside it is.
        let inside_blob = square(Vec2::new(5.0, -5.0), 5.0);
        let g = grid_with(&inside_blob);
        let map = ExploredMap::from_grid(&g, 1.0);
        let rim: Vec<Vec2> = map.frontier_blocks().collect();
        assert_eq!(rim.len(), 36);
        for p in &rim {
            assert!(inside_blob(*p), "{p} is not observed");
            let d = (*p - Vec2::new(5.0, -5.0)).abs().max_element();
            assert!((d - 4.5).abs() < 1e-4, "{p} is not on the rim");
        }
        // The disk's own edge is no frontier: a blob reaching it has no rim there.
        let g = grid_with(|p: Vec2| p.x > 30.0);
        let rim: Vec<Vec2> = ExploredMap::from_grid(&g, 1.0).frontier_blocks().collect();
        assert!(!rim.is_empty());
        assert!(rim.iter().all(|p| p.x < 31.0), "{rim:?}");
    }

    #[test]
    fn thinning_leaves_one_representative_per_cluster() {
        // Two blobs far apart: two clusters, one representative each (pieces wider than
        // the blobs), each on its own blob's rim; narrower pieces cut a cluster up.
        let a = square(Vec2::new(-20.0, 0.0), 4.0);
        let b = square(Vec2::new(20.0, 5.0), 3.0);
        let g = grid_with(|p| a(p) || b(p));
        let map = ExploredMap::from_grid(&g, 1.0);
        assert_eq!(map.clusters().len(), 2);
        let f = map.frontiers(30.0, 10.0);
        assert_eq!(f.len(), 2, "{f:?}");
        assert!(a(f[0].point_m) && b(f[1].point_m), "{f:?}");
        assert_eq!((f[0].cluster_blocks, f[1].cluster_blocks), (28, 20));
        assert!(f.iter().all(|f| f.gain > 0.5 && f.gain < 1.0));
        assert!(map.frontiers(4.0, 10.0).len() > 2);
        // A hole between depth samples is closed, not a frontier of its own.
        let holed = grid_with(|p| a(p) && p.distance(Vec2::new(-20.5, 0.5)) > 0.6);
        let closed = ExploredMap::from_grid(&holed, 1.0);
        assert_eq!(closed.frontier_blocks().count(), 28);
    }

    #[test]
    fn the_claim_penalty_moves_the_choice() {
        // Two equal blobs either side of the robot: the nearer wins, unless the partner
        // claimed it.
        let a = square(Vec2::new(-15.0, 0.0), 3.0);
        let b = square(Vec2::new(17.0, 0.0), 3.0);
        let g = grid_with(|p| a(p) || b(p));
        let f = frontiers(
            &g,
            &FrontierParams {
                block_m: 1.0,
                piece_m: 30.0,
                gain_radius_m: 10.0,
            },
        );
        assert_eq!(f.len(), 2);
        let none = |_: &Frontier| 0.0;
        let at = Vec2::ZERO;
        let free = choose(&f, at, None, &WEIGHTS, &none).unwrap();
        assert!(a(f[free].point_m));
        let claimed = choose(&f, at, Some(f[free].point_m), &WEIGHTS, &none).unwrap();
        assert!(b(f[claimed].point_m));
        // A claim far from both changes nothing.
        let far = Some(Vec2::new(0.0, 35.0));
        assert_eq!(choose(&f, at, far, &WEIGHTS, &none), Some(free));
        assert_eq!(choose(&[], at, None, &WEIGHTS, &none), None);
    }

    #[test]
    fn blocks_join_a_speckle_into_one_explored_region() {
        // Every third cell observed: at one-metre cells every observed cell is a frontier
        // speck of its own (too small to keep); in four-metre blocks the region is one,
        // its frontier only the rim.
        let speckle = |p: Vec2| {
            square(Vec2::ZERO, 10.0)(p)
                && ((p.x + 0.5) as i32 % 3 == 0)
                && ((p.y + 0.5) as i32 % 3 == 0)
        };
        let g = grid_with(speckle);
        let fine = ExploredMap::from_grid(&g, 1.0);
        let coarse = ExploredMap::from_grid(&g, 4.0);
        let observed = g.observed().iter().filter(|o| **o).count();
        assert_eq!(fine.frontier_blocks().count(), observed);
        assert!(fine.clusters().is_empty());
        assert_eq!(coarse.clusters().len(), 1);
        assert!(coarse
            .frontier_blocks()
            .all(|c| (c.abs().max_element() - 10.0).abs() < 4.0));
        assert!(coarse.unexplored_share(Vec2::ZERO, 6.0) < 1e-6);
    }
}
