//! Idle-agent waypoint choosers: the UAV's boustrophedon at spacing s, the UGV's
//! value-ordered Victor Sierra sweep (salience prior, distance penalty, 40 m horizon), and
//! the baselines' plain lawnmower and random walk.

use glam::Vec2;

use crate::belief::LogOddsGrid;
use crate::paper;
use crate::rng::Rng;

/// Boustrophedon lanes over the disk at `spacing_m`, lanes along x; `reverse` starts at the
/// far end (the baselines' UAV flies it in reverse order).
pub fn boustrophedon(centre: Vec2, radius: f32, spacing_m: f32, reverse: bool) -> Vec<Vec2> {
    let spacing = spacing_m.max(1.0);
    let mut out = Vec::new();
    let lanes = ((2.0 * radius / spacing).floor() as i32).max(0);
    let first = -(lanes as f32) * 0.5 * spacing;
    for k in 0..=lanes {
        let y = first + k as f32 * spacing;
        let half = (radius * radius - y * y).max(0.0).sqrt() * 0.92;
        let (a, b) = (Vec2::new(-half, y), Vec2::new(half, y));
        let (a, b) = if k % 2 == 0 { (a, b) } else { (b, a) };
        out.push(centre + a);
        out.push(centre + b);
    }
    if reverse {
        out.reverse();
    }
    out
}

/// Grid points of the Victor Sierra-style ground sweep at `spacing_m` inside the disk.
pub fn sweep_points(centre: Vec2, radius: f32, spacing_m: f32) -> Vec<Vec2> {
    let s = spacing_m.max(2.0);
    let n = (radius / s).ceil() as i32;
    let mut out = Vec::new();
    for j in -n..=n {
        for i in -n..=n {
            let p = centre + Vec2::new(i as f32, j as f32) * s;
            if p.distance(centre) <= radius * 0.95 {
                out.push(p);
            }
        }
    }
    out
}

/// The value-ordered choice: the unvisited point with the most posterior mass nearby
/// (times the salience of nearby cues), less a distance penalty, within the travel horizon
/// (or the nearest, when none is).
pub fn value_ordered(
    points: &[Vec2],
    visited: &[bool],
    from: Vec2,
    grid: &LogOddsGrid,
    salience: &dyn Fn(Vec2) -> f32,
    spacing_m: f32,
) -> Option<usize> {
    let posterior = grid.posterior();
    let mass_near = |p: Vec2| -> f32 {
        let r = 0.5 * spacing_m.max(2.0);
        let mut m = 0.0;
        let steps = (r / 1.0).ceil() as i32;
        for dj in -steps..=steps {
            for di in -steps..=steps {
                let q = p + Vec2::new(di as f32, dj as f32);
                if q.distance(p) <= r {
                    if let Some(k) = grid.cell_of(q) {
                        m += posterior.get(k).copied().unwrap_or(0.0);
                    }
                }
            }
        }
        m
    };
    let mut best: Option<(usize, f32)> = None;
    let mut nearest: Option<(usize, f32)> = None;
    for (i, p) in points.iter().enumerate() {
        if visited.get(i).copied().unwrap_or(true) {
            continue;
        }
        let d = p.distance(from);
        if nearest.is_none_or(|(_, nd)| d < nd) {
            nearest = Some((i, d));
        }
        if d > paper::SWEEP_HORIZON_M {
            continue;
        }
        let value = mass_near(*p) * 1000.0 * salience(*p) - 0.02 * d;
        if best.is_none_or(|(_, bv)| value > bv) {
            best = Some((i, value));
        }
    }
    best.or(nearest).map(|(i, _)| i)
}

/// An area-uniform goal in the disk (the random-walk baseline).
pub fn random_goal(rng: &mut Rng, centre: Vec2, radius: f32) -> Vec2 {
    centre + rng.in_disk(radius * 0.95)
}
