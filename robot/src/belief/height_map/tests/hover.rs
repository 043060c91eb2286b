//! On numbers: a 2 m wall, 12 m long and 0.5 m thick, on flat ground, seen by a UAV
//! hovering 15-25 m up beside it through the D455 model's noise (sigma_z = 1.3 mm z^2,
//! 81% of the variance shared over 32-camera-pixel patches, each frame afresh). Fused over
//! the hover, the map has the wall and clear ground and a route bends round it; one frame,
//! or the raw maximum of the same returns, does not.

use super::*;
use crate::rng::Rng;

/// The wall: x, y and z extents, metres.
const WALL: ([f32; 2], [f32; 2], [f32; 2]) = ([-0.2, 0.3], [-6.0, 6.0], [0.0, 2.0]);

/// Where the ray from `eye` along unit `dir` first meets the wall or the ground.
fn hit(eye: Vec3, dir: Vec3) -> Option<Vec3> {
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    for (axis, [lo, hi]) in [(0, WALL.0), (1, WALL.1), (2, WALL.2)] {
        let (o, d) = (eye[axis], dir[axis]);
        let (a, b) = ((lo - o) / d, (hi - o) / d);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    let t = if t0 <= t1 {
        t0
    } else if dir.z < 0.0 {
        -eye.z / dir.z
    } else {
        return None;
    };
    Some(eye + dir * t)
}

/// One frame from `pose`: 160x120 pixels (the full stack's height-map sampling, every 4th
/// of 640), noisy as the sensor is, with its stated error.
fn frame(pose: CameraPose, rng: &mut Rng) -> DepthImage {
    let k = Intrinsics::PAPER.at_resolution(160, 120);
    let m = StereoModel::D455;
    let rho = m.shared_variance_fraction;
    let patch: Vec<f32> = (0..20 * 15).map(|_| rng.normal()).collect();
    let mut depth = vec![0.0; (k.width_px * k.height_px) as usize];
    for v in 0..k.height_px {
        for u in 0..k.width_px {
            let dir = pose.ray_world(&k, Vec2::new(u as f32 + 0.5, v as f32 + 0.5));
            let Some(p) = hit(pose.position_m(), dir) else {
                continue;
            };
            let z = pose.camera_from_world().transform_point3(p).z;
            if !m.in_range(z) {
                continue;
            }
            let n = rho.sqrt() * patch[((v / 8) * 20 + u / 8) as usize]
                + (1.0 - rho).sqrt() * rng.normal();
            depth[(v * k.width_px + u) as usize] = (z + m.sigma_z_m(z) * n).max(0.0);
        }
    }
    DepthImage {
        intrinsics: k,
        pose,
        depth_m: std::sync::Arc::from(depth),
        sigma_k_per_m: m.k_per_m(),
    }
}

/// The hover: 40 frames from 15-25 m up, 10 m west of the wall, wobbling half a metre.
fn hover(rng: &mut Rng) -> Vec<DepthImage> {
    (0..40)
        .map(|f| {
            let alt = 15.0 + 10.0 * (f % 5) as f32 / 4.0;
            let eye = Vec3::new(-10.0 + rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), alt);
            let decline = (alt / 10.0).atan() + rng.range(-0.1, 0.1);
            let pose = CameraPose::from_yaw_decline(eye, rng.range(-0.15, 0.15), decline);
            frame(pose, rng)
        })
        .collect()
}

/// (wall rows blocked of 24, flat cells that are obstacles, flat cells free) over the
/// square x, y in [-8, 8]: a wall row is blocked when one of the two cells it covers is an
/// obstacle; flat cells are those 1.5 m or more from the wall.
fn score(state: impl Fn(Vec2) -> CellState) -> (usize, usize, usize) {
    let (mut rows, mut false_walls, mut free) = (0, 0, 0);
    for j in -16..16 {
        let y = (j as f32 + 0.5) * 0.5;
        if y.abs() < 6.0
            && [-0.25, 0.25]
                .iter()
                .any(|x| state(Vec2::new(*x, y)) == CellState::Obstacle)
        {
            rows += 1;
        }
        for i in -16..16 {
            let p = Vec2::new((i as f32 + 0.5) * 0.5, y);
            let off_wall = (p.x - 0.05).abs() - 0.25 > 1.5 || p.y.abs() - 6.0 > 1.5;
            if off_wall {
                false_walls += usize::from(state(p) == CellState::Obstacle);
                free += usize::from(state(p) == CellState::Free);
            }
        }
    }
    (rows, false_walls, free)
}

/// The old map's rule on the same returns: each cell's highest and lowest raw return, an
/// obstacle when the highest stands 0.4 m above the lowest in the 5x5 neighbourhood.
fn raw_max_state(frames: &[DepthImage]) -> impl Fn(Vec2) -> CellState {
    let cell = |p: Vec2| ((p.x / 0.5).floor() as i32, (p.y / 0.5).floor() as i32);
    let mut top = std::collections::BTreeMap::<(i32, i32), (f32, f32)>::new();
    for d in frames {
        for v in 0..d.height() {
            for u in 0..d.width() {
                if let Some(p) = d.point_at(u, v) {
                    let e = top.entry(cell(p.truncate())).or_insert((p.z, p.z));
                    *e = (e.0.max(p.z), e.1.min(p.z));
                }
            }
        }
    }
    move |p: Vec2| {
        let (i, j) = cell(p);
        let Some((high, _)) = top.get(&(i, j)) else {
            return CellState::Unknown;
        };
        let ground = (-2..=2)
            .flat_map(|a| (-2..=2).map(move |b| (i + a, j + b)))
            .filter_map(|c| top.get(&c).map(|e| e.1))
            .fold(f32::INFINITY, f32::min);
        if high - ground > paper::OBSTACLE_HEIGHT_M {
            CellState::Obstacle
        } else {
            CellState::Free
        }
    }
}

#[test]
fn a_hovering_uav_maps_a_wall_and_clear_ground_and_a_route_bends_round_it() {
    let frames = hover(&mut Rng::new(11, "hover"));
    let mut map = HeightMap::new(Vec2::ZERO, 40.0);
    let mut one = HeightMap::new(Vec2::ZERO, 40.0);
    one.integrate(&frames[0], 40.0, 1);
    for d in &frames {
        map.integrate(d, 40.0, 1);
    }
    let fused = score(|p| map.state(p));
    let single = score(|p| one.state(p));
    let raw = score(raw_max_state(&frames));
    println!("(wall rows of 24, false obstacles, free flat cells): fused {fused:?}, one frame {single:?}, raw max {raw:?}");
    let (rows, false_walls, free) = fused;
    assert_eq!(rows, 24, "every row of the wall is an obstacle");
    assert_eq!(false_walls, 0, "no obstacle on flat ground");
    assert!(free > 700, "{free} flat cells known free");
    // One frame leaves gaps in the wall and knows less ground; the raw maximum raises
    // walls all over flat ground.
    assert!(single.0 < rows && single.2 < free, "{single:?}");
    assert!(raw.1 > 50, "the raw maximum's false obstacles: {raw:?}");
    // A route across the wall goes round an end of it.
    let path = crate::agent::route::plan(&map, Vec2::new(-5.0, 0.0), Vec2::new(5.0, 0.0))
        .expect("a route");
    assert!(path.iter().any(|p| p.y.abs() > 6.0), "{path:?}");
    assert!(path
        .last()
        .is_some_and(|p| p.distance(Vec2::new(5.0, 0.0)) < 1.0));
}
