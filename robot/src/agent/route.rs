//! Ground routes on the UGV's own height map (paper, Sec. "Ground Search Policy"): A* over
//! 0.5 m cells, unknown cells dearer than free ones, cells beside obstacles dearer still,
//! ending at the reachable cell nearest the target within 4.5 m when the target itself is
//! blocked (a victim behind a wall is reached from outside it).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::Vec2;

use crate::belief::{CellState, HeightMap};
use crate::paper;

/// Expansions after which a search gives up.
const MAX_EXPANSIONS: usize = 40_000;
const CELL: f32 = paper::HEIGHT_MAP_CELL_M;

/// An open cell's queue key: its f = g + h (never negative, so its bits order as the
/// float does) above its index, so the queue pops the lowest f, ties to the lowest index,
/// with one integer comparison.
fn key(f: f32, k: usize) -> Reverse<u64> {
    Reverse((u64::from(f.max(0.0).to_bits()) << 32) | (k as u64 & 0xFFFF_FFFF))
}

/// Whether the straight segment from `a` to `b` crosses an obstacle cell.
pub fn segment_blocked(map: &HeightMap, a: Vec2, b: Vec2) -> bool {
    let n = (a.distance(b) / (0.5 * CELL)).ceil() as usize;
    (1..=n).any(|i| map.state(a.lerp(b, i as f32 / n as f32)) == CellState::Obstacle)
}

/// A route from `from` toward `to` on `map`: waypoints every cell, ending at `to` or, if
/// it is blocked, at the reachable cell nearest it within 4.5 m. `None` when none exists.
pub fn plan(map: &HeightMap, from: Vec2, to: Vec2) -> Option<Vec<Vec2>> {
    let lo = from.min(to) - Vec2::splat(12.0);
    let hi = from.max(to) + Vec2::splat(12.0);
    let cols = ((hi.x - lo.x) / CELL).ceil() as usize + 1;
    let rows = ((hi.y - lo.y) / CELL).ceil() as usize + 1;
    // Cell (i, j)'s centre; `centre` by index where only the index is at hand.
    let centre_ij = |i: usize, j: usize| lo + (Vec2::new(i as f32, j as f32) + 0.5) * CELL;
    let centre = |k: usize| centre_ij(k % cols, k / cols);
    let index = |p: Vec2| -> Option<usize> {
        let g = (p - lo) / CELL;
        (g.x >= 0.0 && g.y >= 0.0 && (g.x as usize) < cols && (g.y as usize) < rows)
            .then(|| g.y as usize * cols + g.x as usize)
    };
    let cost_of = |p: Vec2| -> Option<f32> {
        match map.state(p) {
            CellState::Obstacle => None,
            CellState::Unknown => Some(1.5),
            CellState::Free => {
                let near_wall = [Vec2::X, -Vec2::X, Vec2::Y, -Vec2::Y]
                    .iter()
                    .any(|d| map.state(p + *d * CELL) == CellState::Obstacle);
                Some(if near_wall { 3.0 } else { 1.0 })
            }
        }
    };
    // Each cell's cost, computed once (a cell is the neighbour of up to eight expanded
    // cells): NaN not yet known, infinity an obstacle.
    let mut costs = vec![f32::NAN; cols * rows];
    let mut cost_at = |k: usize, q: Vec2| -> Option<f32> {
        let c = costs.get_mut(k)?;
        if c.is_nan() {
            *c = cost_of(q).unwrap_or(f32::INFINITY);
        }
        c.is_finite().then_some(*c)
    };
    let start = index(from)?;
    let target_free = map.state(to) != CellState::Obstacle;
    let goal_ok = |p: Vec2| {
        if target_free {
            p.distance(to) <= CELL
        } else {
            p.distance(to) <= paper::ROUTE_END_RADIUS_M
        }
    };
    let mut g = vec![f32::INFINITY; cols * rows];
    let mut parent = vec![usize::MAX; cols * rows];
    let mut open = BinaryHeap::new();
    g[start] = 0.0;
    open.push(key(from.distance(to), start));
    let mut expansions = 0;
    let mut reached = None;
    let mut closed = vec![false; cols * rows];
    while let Some(Reverse(top)) = open.pop() {
        let k = (top & 0xFFFF_FFFF) as usize;
        // A cell is queued again whenever its cost improves: expand it once, at its best.
        if std::mem::replace(&mut closed[k], true) {
            continue;
        }
        let (ci, cj) = (k % cols, k / cols);
        if goal_ok(centre_ij(ci, cj)) {
            reached = Some(k);
            break;
        }
        expansions += 1;
        if expansions > MAX_EXPANSIONS {
            break;
        }
        let (i, j) = (ci as i64, cj as i64);
        for (di, dj) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let (ni, nj) = (i + di, j + dj);
            if ni < 0 || nj < 0 || ni >= cols as i64 || nj >= rows as i64 {
                continue;
            }
            let nk = nj as usize * cols + ni as usize;
            let q = centre_ij(ni as usize, nj as usize);
            let Some(c) = cost_at(nk, q) else { continue };
            let step = if di != 0 && dj != 0 {
                std::f32::consts::SQRT_2
            } else {
                1.0
            } * CELL
                * c;
            let ng = g[k] + step;
            if ng < g[nk] {
                g[nk] = ng;
                parent[nk] = k;
                open.push(key(ng + q.distance(to), nk));
            }
        }
    }
    let mut k = reached?;
    if !target_free {
        // The first cell reached inside the end radius is the cheapest to reach, not the
        // nearest the target: walk on inside the radius (only there) to the reachable cell
        // nearest it, so a UGV at a building stands as close to it as the walls allow.
        let inside = |q: Vec2| q.distance(to) <= paper::ROUTE_END_RADIUS_M;
        let mut frontier = std::collections::VecDeque::from([k]);
        let mut seen = vec![false; cols * rows];
        seen[k] = true;
        let mut best = (centre(k).distance(to), k);
        while let Some(c) = frontier.pop_front() {
            let (i, j) = ((c % cols) as i64, (c / cols) as i64);
            for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (ni, nj) = (i + di, j + dj);
                if ni < 0 || nj < 0 || ni >= cols as i64 || nj >= rows as i64 {
                    continue;
                }
                let nk = nj as usize * cols + ni as usize;
                let q = centre_ij(ni as usize, nj as usize);
                if seen[nk] || !inside(q) || cost_at(nk, q).is_none() {
                    continue;
                }
                seen[nk] = true;
                parent[nk] = c;
                let d = q.distance(to);
                if d < best.0 {
                    best = (d, nk);
                }
                frontier.push_back(nk);
            }
        }
        k = best.1;
    }
    let mut path = vec![centre(k)];
    while parent[k] != usize::MAX {
        k = parent[k];
        path.push(centre(k));
    }
    path.reverse();
    Some(path)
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
