//! The height map's tests: its bookkeeping (tiles, indices, the local ground), and on
//! numbers, a 2 m wall seen by a hovering UAV through the stereo camera's noise.

use super::frame::merge_frame;
use super::*;
use crate::camera::{CameraPose, Intrinsics};
use glam::Vec3;

mod hover;

/// Every cell's height, variance and ground, for comparing maps.
fn cells(map: &HeightMap) -> Vec<(f32, f32, f32)> {
    map.tiles
        .iter()
        .flatten()
        .flat_map(|t| (0..TILE * TILE).map(|k| (t.height_m[k], t.var_m2[k], t.ground_m[k])))
        .collect()
}

/// The same image again is skipped (its returns would count twice); another image is
/// fused; a blocked cell stays blocked whatever a later image shows.
#[test]
fn an_image_integrated_again_is_skipped_and_a_blocked_cell_stays_blocked() {
    let k = Intrinsics::PAPER.at_resolution(40, 30);
    let image = |x_m: f32| DepthImage {
        intrinsics: k,
        pose: CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 1.5), 0.0, 0.0),
        depth_m: std::sync::Arc::from(vec![x_m; (k.width_px * k.height_px) as usize]),
        sigma_k_per_m: StereoModel::D455.k_per_m(),
    };
    let wall = Vec2::new(3.0, 0.0);
    let mut once = HeightMap::new(Vec2::ZERO, 20.0);
    once.integrate(&image(3.0), 12.0, 1);
    let mut twice = once.clone();
    twice.integrate(&image(3.0), 12.0, 1);
    assert_eq!(cells(&twice), cells(&once));
    // Seen only as a wall face with nothing lower beside it, the wall cell is free (its
    // own ground); blocked, it is an obstacle, and seeing it again changes nothing.
    let mut marked = once.clone();
    marked.mark_blocked(wall);
    assert_eq!(marked.state(wall), CellState::Obstacle);
    marked.integrate(&image(3.0), 12.0, 1);
    assert_eq!(marked.state(wall), CellState::Obstacle);
    let mut other = once.clone();
    other.integrate(&image(5.0), 12.0, 1);
    assert_ne!(cells(&other), cells(&once));
    assert!(other.height_at(Vec2::new(5.0, 0.0)).is_some());
}

/// Fusion: consistent measurements average by their variances, a clearly higher one
/// replaces the estimate, a clearly lower one is ignored.
#[test]
fn fusion_averages_consistent_keeps_the_higher_and_ignores_the_lower() {
    let mut e = Estimate {
        height_m: 1.0,
        var_m2: 0.04,
    };
    let m = Estimate {
        height_m: 1.2,
        var_m2: 0.04,
    };
    assert_eq!(e.fuse(m), Fusion::Fused);
    assert!((e.height_m - 1.1).abs() < 1e-6 && (e.var_m2 - 0.02).abs() < 1e-6);
    let high = Estimate {
        height_m: 3.0,
        var_m2: 0.01,
    };
    assert_eq!(e.fuse(high), Fusion::Replaced);
    assert_eq!(e, high);
    let low = Estimate {
        height_m: 0.0,
        var_m2: 0.01,
    };
    assert_eq!(e.fuse(low), Fusion::Ignored);
    assert_eq!(e, high);
    // A frame's returns in one cell: the ground beside a wall top is ignored, the shared
    // share of the variance stays.
    let merged = merge_frame(&[(0, 2.0, 0.01), (0, 0.0, 0.01), (0, 2.01, 0.01)]);
    assert!((merged.height_m - 2.005).abs() < 1e-3, "{merged:?}");
    let rho = shared_fraction();
    assert!((merged.var_m2 - (rho * 0.01 + (1.0 - rho) * 0.005)).abs() < 1e-5);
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
    // A higher surface seen once is held; seen again, it is the cell's.
    map.add_point(wall, 1.2);
    assert_eq!(map.state(wall), CellState::Free);
    map.add_point(wall, 1.21);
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
fn the_local_ground_is_the_lowest_upper_bound_of_each_five_by_five() {
    // Against a brute-force recomputation from the cells' estimates, inside tiles and
    // across their edges.
    let mut map = HeightMap::new(Vec2::ZERO, 20.0);
    let mut rng = crate::rng::Rng::new(3, "height map");
    for _ in 0..3000 {
        let p = Vec2::new(rng.range(-19.9, 19.9), rng.range(-19.9, 19.9));
        map.add_point(p, rng.range(0.0, 1.2));
    }
    map.mark_blocked(Vec2::new(0.1, 0.1));
    let mut checked = 0;
    for _ in 0..2000 {
        let q = Vec2::new(rng.range(-19.9, 19.9), rng.range(-19.9, 19.9));
        let Some((i, j)) = map.grid(q) else { continue };
        let mut ground = f32::INFINITY;
        for y in j.saturating_sub(2)..=j + 2 {
            for x in i.saturating_sub(2)..=i + 2 {
                if let Some(t) = map.at(x, y).and_then(|c| Some((map.tile(c)?, c.at))) {
                    ground = ground.min(t.0.low_bound(t.1));
                }
            }
        }
        let want = match map.height_at(q) {
            None => CellState::Unknown,
            Some((h, s)) if h - 2.0 * s - ground > paper::OBSTACLE_HEIGHT_M => CellState::Obstacle,
            Some((h, s)) if h + 2.0 * s - ground <= paper::OBSTACLE_HEIGHT_M => CellState::Free,
            Some(_) => CellState::Unknown,
        };
        assert_eq!(map.state(q), want, "cell ({i}, {j})");
        checked += usize::from(want != CellState::Unknown);
    }
    assert!(checked > 500, "{checked}");
}
