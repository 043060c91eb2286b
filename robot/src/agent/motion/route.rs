//! Ground routes on the UGV's own height map (paper, Sec. "Ground Search Policy"): A* over
//! 0.5 m cells, unknown cells dearer than free ones, cells beside obstacles dearer still,
//! ending at the reachable cell nearest the target within 4.5 m when the target itself is
//! blocked (a victim behind a wall is reached from outside it).

use glam::Vec2;

use crate::belief::{CellState, HeightMap};
use crate::paper;

/// Expansions after which a search gives up.
const MAX_EXPANSIONS: usize = 40_000;
const CELL: f32 = paper::HEIGHT_MAP_CELL_M;

/// An open cell's queue key: its f = g + h (never negative, so its bits order as the
/// float does) above its index, so the queue pops the lowest f, ties to the lowest index,
/// with one integer comparison.
fn key(f: f32, k: usize) -> u64 {
    (u64::from(f.max(0.0).to_bits()) << 32) | (k as u64 & 0xFFFF_FFFF)
}

/// A min-heap of keys with four children a node: half the depth of a binary heap, and a
/// node's children share a cache line. It pops the least key, as any heap does.
#[derive(Clone, Debug, Default)]
struct QuadHeap {
    keys: Vec<u64>,
}

impl QuadHeap {
    fn clear(&mut self) {
        self.keys.clear();
    }

    fn push(&mut self, key: u64) {
        let mut i = self.keys.len();
        self.keys.push(key);
        while i > 0 {
            let parent = (i - 1) / 4;
            if self.keys[parent] <= key {
                break;
            }
            self.keys[i] = self.keys[parent];
            i = parent;
        }
        self.keys[i] = key;
    }

    fn pop(&mut self) -> Option<u64> {
        let last = self.keys.pop()?;
        let Some(&top) = self.keys.first() else {
            return Some(last);
        };
        // Sift the last key down from the root.
        let n = self.keys.len();
        let mut i = 0;
        loop {
            let first = 4 * i + 1;
            if first >= n {
                break;
            }
            let end = (first + 4).min(n);
            let (mut child, mut least) = (first, self.keys[first]);
            for c in first + 1..end {
                if self.keys[c] < least {
                    (child, least) = (c, self.keys[c]);
                }
            }
            if last <= least {
                break;
            }
            self.keys[i] = least;
            i = child;
        }
        self.keys[i] = last;
        Some(top)
    }
}

/// Whether the straight segment from `a` to `b` crosses an obstacle cell.
pub fn segment_blocked(map: &HeightMap, a: Vec2, b: Vec2) -> bool {
    let n = (a.distance(b) / (0.5 * CELL)).ceil() as usize;
    (1..=n).any(|i| map.state(a.lerp(b, i as f32 / n as f32)) == CellState::Obstacle)
}

/// A route from `from` toward `to` on `map`: waypoints every cell, ending at `to` or, if
/// it is blocked, at the reachable cell nearest it within 4.5 m. `None` when none exists.
/// (A search of its own; an agent keeps one [`RouteSearch`] and reuses its memory.)
pub fn plan(map: &HeightMap, from: Vec2, to: Vec2) -> Option<Vec<Vec2>> {
    RouteSearch::default().plan(map, from, to)
}

/// How far beyond the box of start and goal a search may go, metres.
const MARGIN_M: f32 = 12.0;

/// A* over 0.5 m cells, with memory kept from search to search: its cells are stamped
/// with the search that last touched them, so a search starts without clearing what the
/// last one wrote.
#[derive(Clone, Debug, Default)]
pub struct RouteSearch {
    nodes: Vec<Node>,
    stamp: u32,
    open: QuadHeap,
}

/// One cell's search state.
#[derive(Clone, Copy, Debug, Default)]
struct Node {
    /// The search that last wrote it (older stamps read as untouched).
    stamp: u32,
    /// Its step cost per metre (infinity: an obstacle).
    cost: f32,
    /// Its centre's distance to the target, metres.
    to_target_m: f32,
    /// The cheapest cost to reach it so far.
    g: f32,
    /// The cell it is reached from (`u32::MAX`: none).
    parent: u32,
    /// Expanded.
    closed: bool,
}

/// The search's window on the height map: the cells round `from` and `to`, and the
/// target.
struct Window<'m> {
    map: &'m HeightMap,
    /// The window's lower corner, world x and y.
    lo: Vec2,
    cols: usize,
    rows: usize,
    /// The map cell holding search cell (0, 0)'s centre.
    base: (i64, i64),
    to: Vec2,
}

impl<'m> Window<'m> {
    /// The window for a search from `from` to `to`, if it fits.
    fn new(map: &'m HeightMap, from: Vec2, to: Vec2) -> Option<(Self, usize)> {
        let lo = from.min(to) - Vec2::splat(MARGIN_M);
        let hi = from.max(to) + Vec2::splat(MARGIN_M);
        let cols = ((hi.x - lo.x) / CELL).ceil() as usize + 1;
        let rows = ((hi.y - lo.y) / CELL).ceil() as usize + 1;
        let cells = cols.checked_mul(rows).filter(|n| *n <= u32::MAX as usize)?;
        let mut w = Self {
            map,
            lo,
            cols,
            rows,
            base: (0, 0),
            to,
        };
        // Search cell (i, j) covers the map cell holding its centre: the cell (i, j) on
        // from the one holding cell (0, 0)'s (the grids share a cell size).
        w.base = map.cell_index(w.centre_ij(0, 0))?;
        Some((w, cells))
    }

    /// Search cell (i, j)'s centre.
    #[inline]
    fn centre_ij(&self, i: usize, j: usize) -> Vec2 {
        self.lo + (Vec2::new(i as f32, j as f32) + 0.5) * CELL
    }

    /// Search cell `k`'s centre.
    #[inline]
    fn centre(&self, k: usize) -> Vec2 {
        self.centre_ij(k % self.cols, k / self.cols)
    }

    /// The search cell holding `p`.
    fn index(&self, p: Vec2) -> Option<usize> {
        let g = (p - self.lo) / CELL;
        (g.x >= 0.0 && g.y >= 0.0 && (g.x as usize) < self.cols && (g.y as usize) < self.rows)
            .then(|| g.y as usize * self.cols + g.x as usize)
    }

    /// Cell `k`'s grid coordinates.
    #[inline]
    fn ij(&self, k: usize) -> (i64, i64) {
        ((k % self.cols) as i64, (k / self.cols) as i64)
    }

    /// The neighbour (i + di, j + dj) of cell (i, j), if inside the window.
    #[inline]
    fn neighbour(&self, (i, j): (i64, i64), di: i64, dj: i64) -> Option<(usize, usize)> {
        let (ni, nj) = (i + di, j + dj);
        if ni < 0 || nj < 0 || ni >= self.cols as i64 || nj >= self.rows as i64 {
            return None;
        }
        Some((ni as usize, nj as usize))
    }

    /// A cell's cost per metre and its distance to the target (the heuristic, and the
    /// goal test), worked out once a search, when the search first meets it.
    #[inline]
    fn fresh(&self, i: usize, j: usize) -> (f32, f32) {
        let (mi, mj) = (self.base.0 + i as i64, self.base.1 + j as i64);
        let cost = match self.map.state_and_walls_at(mi, mj) {
            (CellState::Obstacle, _) => f32::INFINITY,
            (CellState::Unknown, _) => 1.5,
            (CellState::Free, true) => 3.0,
            (CellState::Free, false) => 1.0,
        };
        (cost, self.centre_ij(i, j).distance(self.to))
    }
}

/// The eight neighbours of a cell, straight ones first.
pub(crate) const NEIGHBOURS: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

impl RouteSearch {
    /// [`plan`], with this search's memory.
    pub fn plan(&mut self, map: &HeightMap, from: Vec2, to: Vec2) -> Option<Vec<Vec2>> {
        if !(from.is_finite() && to.is_finite()) {
            return None;
        }
        let (w, cells) = Window::new(map, from, to)?;
        self.begin(cells);
        let start = w.index(from)?;
        let end_radius_m = if map.state(to) != CellState::Obstacle {
            CELL
        } else {
            paper::ROUTE_END_RADIUS_M
        };
        visit(&mut self.nodes, self.stamp, start, || {
            w.fresh(start % w.cols, start / w.cols)
        })?
        .g = 0.0;
        let mut k = self.expand(&w, start, from.distance(to), end_radius_m)?;
        if end_radius_m > CELL {
            k = self.nearest_inside(&w, k);
        }
        self.path_to(&w, k, cells)
    }

    /// The route guide's search (paper, Sec. "Route guide"): the cheapest path from `from`
    /// to the reachable cell closest to a `standoff_m` standoff from `to` (the first cell
    /// the search reaches inside that radius lies on its edge, on the cheapest side), with
    /// the search's costs for unknown and wall-adjacent cells.
    pub fn plan_to_standoff(
        &mut self,
        map: &HeightMap,
        from: Vec2,
        to: Vec2,
        standoff_m: f32,
    ) -> Option<Vec<Vec2>> {
        if !(from.is_finite() && to.is_finite() && standoff_m.is_finite()) {
            return None;
        }
        let (w, cells) = Window::new(map, from, to)?;
        self.begin(cells);
        let start = w.index(from)?;
        visit(&mut self.nodes, self.stamp, start, || {
            w.fresh(start % w.cols, start / w.cols)
        })?
        .g = 0.0;
        let k = self.expand(&w, start, from.distance(to), standoff_m.max(CELL))?;
        self.path_to(&w, k, cells)
    }

    /// A* from `start` until a cell within `end_radius_m` of the target is expanded.
    fn expand(
        &mut self,
        w: &Window<'_>,
        start: usize,
        h0: f32,
        end_radius_m: f32,
    ) -> Option<usize> {
        let stamp = self.stamp;
        let nodes = &mut self.nodes;
        let open = &mut self.open;
        open.clear();
        open.push(key(h0, start));
        let mut expansions = 0;
        while let Some(top) = open.pop() {
            let k = (top & 0xFFFF_FFFF) as usize;
            let n = nodes.get_mut(k)?;
            // A cell is queued again whenever its cost improves: expand it once, at its best.
            if std::mem::replace(&mut n.closed, true) {
                continue;
            }
            let g = n.g;
            if n.to_target_m <= end_radius_m {
                return Some(k);
            }
            expansions += 1;
            if expansions > MAX_EXPANSIONS {
                return None;
            }
            let ij = w.ij(k);
            for (di, dj) in NEIGHBOURS {
                let Some((ni, nj)) = w.neighbour(ij, di, dj) else {
                    continue;
                };
                let nk = nj * w.cols + ni;
                let Some(n) = passable(nodes, stamp, nk, || w.fresh(ni, nj)) else {
                    continue;
                };
                let step = if di != 0 && dj != 0 {
                    std::f32::consts::SQRT_2
                } else {
                    1.0
                } * CELL
                    * n.cost;
                let ng = g + step;
                if ng < n.g {
                    n.g = ng;
                    n.parent = k as u32;
                    open.push(key(ng + n.to_target_m, nk));
                }
            }
        }
        None
    }

    /// The first cell reached inside the end radius is the cheapest to reach, not the
    /// nearest the target: walk on inside the radius (only there) to the reachable cell
    /// nearest it, so a UGV at a building stands as close to it as the walls allow.
    fn nearest_inside(&mut self, w: &Window<'_>, k: usize) -> usize {
        let stamp = self.stamp;
        let nodes = &mut self.nodes;
        let inside = |k: usize| w.centre(k).distance(w.to) <= paper::ROUTE_END_RADIUS_M;
        let mut frontier = std::collections::VecDeque::from([k]);
        let mut seen = std::collections::HashSet::from([k]);
        let mut best = (w.centre(k).distance(w.to), k);
        while let Some(c) = frontier.pop_front() {
            let ij = w.ij(c);
            for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let Some((ni, nj)) = w.neighbour(ij, di, dj) else {
                    continue;
                };
                let nk = nj * w.cols + ni;
                if seen.contains(&nk) || !inside(nk) {
                    continue;
                }
                let Some(n) = passable(nodes, stamp, nk, || w.fresh(nk % w.cols, nk / w.cols))
                else {
                    continue;
                };
                n.parent = c as u32;
                seen.insert(nk);
                let d = w.centre(nk).distance(w.to);
                if d < best.0 {
                    best = (d, nk);
                }
                frontier.push_back(nk);
            }
        }
        best.1
    }

    /// The cell centres from the start to `k`, along the parents.
    fn path_to(&self, w: &Window<'_>, mut k: usize, cells: usize) -> Option<Vec<Vec2>> {
        let mut path = vec![w.centre(k)];
        while let Some(parent) = self
            .nodes
            .get(k)
            .filter(|n| n.stamp == self.stamp)
            .map(|n| n.parent)
            .filter(|p| *p != u32::MAX)
        {
            k = parent as usize;
            path.push(w.centre(k));
            if path.len() > cells {
                return None;
            }
        }
        path.reverse();
        Some(path)
    }

    /// Readies the memory for a search over `cells` cells.
    fn begin(&mut self, cells: usize) {
        if self.nodes.len() < cells {
            self.nodes.resize(cells, Node::default());
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            // Stamps wrapped: forget every old one.
            self.nodes.fill(Node::default());
            self.stamp = 1;
        }
    }
}

/// Node `k` of the search stamped `stamp` if its cell can be crossed, met by `visit`.
fn passable(
    nodes: &mut [Node],
    stamp: u32,
    k: usize,
    fresh: impl FnOnce() -> (f32, f32),
) -> Option<&mut Node> {
    visit(nodes, stamp, k, fresh).filter(|n| n.cost.is_finite())
}

/// Node `k` of the search stamped `stamp`; when an older search last wrote it, it starts
/// afresh with the cost per metre and distance to the target that `fresh` gives.
fn visit(
    nodes: &mut [Node],
    stamp: u32,
    k: usize,
    fresh: impl FnOnce() -> (f32, f32),
) -> Option<&mut Node> {
    let n = nodes.get_mut(k)?;
    if n.stamp != stamp {
        let (cost, to_target_m) = fresh();
        *n = Node {
            stamp,
            cost,
            to_target_m,
            g: f32::INFINITY,
            parent: u32::MAX,
            closed: false,
        };
    }
    Some(n)
}

/// The farthest route point within `lookahead_m` of `from` whose segment is clear.
pub fn lookahead(map: &HeightMap, path: &[Vec2], from: Vec2, lookahead_m: f32) -> Option<Vec2> {
    path.iter()
        .rev()
        .find(|p| p.distance(from) <= lookahead_m && !segment_blocked(map, from, **p))
        .copied()
        .or_else(|| path.get(1).or(path.first()).copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The route guide's search ends at the standoff, not at the site (regression:
    /// GUIDE_STANDOFF_M was unused and guides ran to the target's own cell).
    #[test]
    fn the_guide_plans_to_the_cell_at_its_standoff() {
        let map = HeightMap::new(Vec2::ZERO, 40.0);
        let (from, to) = (Vec2::new(-20.0, 0.0), Vec2::new(10.0, 0.0));
        let mut search = RouteSearch::default();
        let path = search
            .plan_to_standoff(&map, from, to, paper::GUIDE_STANDOFF_M)
            .expect("a route on an open map");
        let end = path.last().copied().expect("a path has an end");
        let d = end.distance(to);
        assert!(
            (2.5..=paper::GUIDE_STANDOFF_M + 0.01).contains(&d),
            "ends {d} m off"
        );
        let to_site = search.plan(&map, from, to).expect("a route");
        let d_site = to_site.last().map_or(f32::INFINITY, |p| p.distance(to));
        assert!(d_site < 1.0, "plan() still runs to the site: {d_site}");
    }

    /// Pushes and pops in any mix: the quad heap pops what a binary heap pops.
    #[test]
    fn the_quad_heap_pops_the_least_key_as_a_binary_heap_does() {
        use std::cmp::Reverse;
        let mut rng = crate::rng::Rng::new(2, "quad heap");
        let mut quad = QuadHeap::default();
        let mut binary = std::collections::BinaryHeap::new();
        for _ in 0..20_000 {
            if rng.chance(0.55) {
                let key = u64::from(rng.range_usize(0, 5000) as u32) << 32
                    | rng.range_usize(0, 64) as u64;
                quad.push(key);
                binary.push(Reverse(key));
            } else {
                assert_eq!(quad.pop(), binary.pop().map(|Reverse(k)| k));
            }
        }
        while let Some(Reverse(k)) = binary.pop() {
            assert_eq!(quad.pop(), Some(k));
        }
        assert_eq!(quad.pop(), None);
    }

    /// One search's memory reused across searches of every size gives what fresh
    /// searches give.
    #[test]
    fn a_reused_search_plans_as_a_fresh_one() {
        let mut map = HeightMap::new(Vec2::ZERO, 40.0);
        let mut rng = crate::rng::Rng::new(5, "route reuse");
        for _ in 0..400 {
            map.mark_blocked(Vec2::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0)));
        }
        let mut search = RouteSearch::default();
        let mut routes = 0;
        for _ in 0..60 {
            let from = Vec2::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0));
            let to = from + Vec2::new(rng.range(-20.0, 20.0), rng.range(-20.0, 20.0));
            let reused = search.plan(&map, from, to);
            assert_eq!(reused, plan(&map, from, to), "{from} -> {to}");
            routes += usize::from(reused.is_some());
            if routes == 20 {
                // Stamps wrap: the memory is forgotten, not misread.
                search.stamp = u32::MAX;
            }
        }
        assert!(routes > 40, "{routes} routes");
        assert_eq!(search.plan(&map, Vec2::NAN, Vec2::ZERO), None);
    }

    #[test]
    fn routes_go_around_a_wall_and_stop_outside_a_closed_room() {
        let mut map = HeightMap::new(Vec2::ZERO, 30.0);
        for k in -20..=20 {
            map.mark_blocked(Vec2::new(5.0, k as f32 * 0.25));
        }
        let from = Vec2::new(0.0, 0.0);
        let to = Vec2::new(10.0, 0.0);
        assert!(segment_blocked(&map, from, to));
        let path = plan(&map, from, to).unwrap();
        assert!(path.last().unwrap().distance(to) < 0.6);
        assert!(
            path.iter().any(|p| p.y.abs() > 4.5),
            "goes around the wall's end"
        );
        // A target inside a closed box: the route ends within 4.5 m, outside.
        let mut boxed = HeightMap::new(Vec2::ZERO, 30.0);
        for k in -12..=12 {
            let s = k as f32 * 0.25;
            for p in [
                Vec2::new(17.0 + s, -3.0),
                Vec2::new(17.0 + s, 3.0),
                Vec2::new(14.0, s),
                Vec2::new(20.0, s),
            ] {
                boxed.mark_blocked(p);
            }
        }
        boxed.mark_blocked(Vec2::new(17.0, 0.0));
        let path = plan(&boxed, from, Vec2::new(17.0, 0.0)).unwrap();
        let end = *path.last().unwrap();
        assert!(
            end.distance(Vec2::new(17.0, 0.0)) <= 4.5 && end.x < 14.0,
            "{end}"
        );
        // ... at the reachable cell nearest the target: beside the wall, not at the rim.
        assert!(end.x > 13.0, "{end}");
    }
}
