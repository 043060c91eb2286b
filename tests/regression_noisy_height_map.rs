//! Regression: in full mode the robots' height maps filled with false relief. A map cell
//! is an obstacle when its highest return stands 0.4 m above the lowest in its 5x5
//! neighbourhood, and the rendered depth carries a stereo error of sigma_z = 0.02 z^2
//! (0.5 m at 5 m, 2 m at 10 m), shared over a patch: far returns made walls and pits
//! everywhere. The blind UAV answered nearly every [HELP] with "no route" (10-17 times an
//! episode on disaster seeds 0-14, never in lite), and the UGV gave up reachable sites as
//! UNREACHED. Full-mode disaster seeds that lite solved failed for it (with the depth
//! error switched off, 5 of 8 such seeds succeeded). Returns whose stated error exceeds a
//! quarter of the obstacle height now stay out of the map; lite's exact depth is unchanged.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;

use glam::{Vec2, Vec3};
use heroic_engine::agent::route;
use heroic_engine::belief::{CellState, HeightMap};
use heroic_engine::camera::{CameraPose, Intrinsics};
use heroic_engine::perception::DepthImage;
use heroic_engine::rng::Rng;

/// The old full-stack stereo error, sigma_z = k z^2 with k = 0.02 /m (0.5 m at 5 m), 15
/// times the D455 model's: the harsh case.
const K_PER_M: f32 = 0.02;

/// The D455 model's k, per metre (`heroic_robot::perception::StereoModel::D455`).
const D455_K: f32 = 0.0013;

/// Flat ground (z = 0) seen from `pose` with the full stack's stereo error model: sigma_z =
/// k z^2, one draw per 8 x 8 pixel patch (32 px at 640 wide), new each frame; no return
/// beyond 80 m or nearer than 5 cm, as the sensor gives none.
fn noisy_ground(pose: CameraPose, k_per_m: f32, rng: &mut Rng) -> DepthImage {
    let k = Intrinsics::PAPER.at_resolution(160, 120);
    let patch: Vec<f32> = (0..20 * 15)
        .map(|_| {
            let (u1, u2) = (rng.unit_f64().max(1e-12), rng.unit_f64());
            ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
        })
        .collect();
    let mut depth = vec![0.0; (k.width_px * k.height_px) as usize];
    for v in 0..k.height_px {
        for u in 0..k.width_px {
            let ray = pose.ray_world(&k, Vec2::new(u as f32 + 0.5, v as f32 + 0.5));
            if ray.z < -1e-3 {
                let t = -pose.position_m().z / ray.z;
                let z = pose
                    .camera_from_world()
                    .transform_point3(pose.position_m() + ray * t)
                    .z;
                if z > 80.0 {
                    continue; // beyond the sensor's range, as the sensor drops it
                }
                let noisy = z + patch[((v / 8) * 20 + u / 8) as usize] * k_per_m * z * z;
                depth[(v * k.width_px + u) as usize] = if noisy > 0.05 { noisy } else { 0.0 };
            }
        }
    }
    DepthImage {
        intrinsics: k,
        pose,
        depth_m: Arc::from(depth),
        sigma_k_per_m: k_per_m,
    }
}

/// (cells seen, of which obstacles) in the square of half side `half_m` around `centre`.
fn relief(map: &HeightMap, centre: Vec2, half_m: f32) -> (usize, usize) {
    let n = (half_m / 0.5) as i32;
    let (mut seen, mut walls) = (0, 0);
    for i in -n..=n {
        for j in -n..=n {
            match map.state(centre + Vec2::new(i as f32, j as f32) * 0.5) {
                CellState::Obstacle => (seen, walls) = (seen + 1, walls + 1),
                CellState::Free => seen += 1,
                CellState::Unknown => {}
            }
        }
    }
    (seen, walls)
}

/// The map from `frames` noisy frames along a UGV's walk or over a hovering UAV, with the
/// returns labelled as the sensor states them (`stated_k_per_m`, 0 = exact).
fn map_from(poses: &[CameraPose], stated_k_per_m: f32, seed: u64) -> HeightMap {
    map_from_noise(poses, K_PER_M, stated_k_per_m, seed)
}

/// The map from frames with the error `k_per_m`, stated as it is.
fn map_from_k(poses: &[CameraPose], k_per_m: f32, seed: u64) -> HeightMap {
    map_from_noise(poses, k_per_m, k_per_m, seed)
}

/// The map from frames with the error `k_per_m`, stated as `stated_k_per_m`.
fn map_from_noise(poses: &[CameraPose], k_per_m: f32, stated_k_per_m: f32, seed: u64) -> HeightMap {
    let mut map = HeightMap::new(Vec2::ZERO, 40.0);
    let mut rng = Rng::new(seed, "stereo");
    for pose in poses {
        let mut depth = noisy_ground(*pose, k_per_m, &mut rng);
        depth.sigma_k_per_m = stated_k_per_m;
        map.integrate(&depth, 12.0, 1);
    }
    map
}

#[test]
fn noisy_far_returns_no_longer_raise_walls_on_open_ground() {
    let ugv: Vec<CameraPose> = (0..20)
        .map(|f| CameraPose::from_yaw_decline(Vec3::new(f as f32 * 0.5, 0.0, 0.7), 0.0, 0.26))
        .collect();
    let uav: Vec<CameraPose> = (0..20)
        .map(|f| CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 8.0), f as f32 * 0.3, 1.05))
        .collect();
    for (who, poses, centre) in [
        ("UGV", &ugv, Vec2::new(7.5, 0.0)),
        ("UAV", &uav, Vec2::ZERO),
    ] {
        // Taken at face value (stated exact), the old sensor's returns make walls of flat
        // ground; fused by their stated error, fewer. (At this noise, 15 times the
        // D455's, the fused UAV map still has false walls: docs/MODELS.md.)
        let (_, old_walls) = relief(&map_from(poses, 0.0, 5), centre, 8.0);
        let (seen, walls) = relief(&map_from(poses, K_PER_M, 5), centre, 8.0);
        println!("{who}: {walls} walls of {seen} seen cells, {old_walls} at face value");
        assert!(
            old_walls >= 20,
            "{who}: the old noise raises walls at face value"
        );
        assert!(
            walls < old_walls,
            "{who}: {walls} walls, {old_walls} at face value"
        );
        // With the D455 model's error there are none.
        let (seen, walls) = relief(&map_from_k(poses, D455_K, 5), centre, 8.0);
        assert!(
            seen >= 40 && walls == 0,
            "{who}: {walls} walls of {seen} at the D455's"
        );
    }
    // The UGV still sees the ground near it.
    let (seen, _) = relief(&map_from(&ugv, K_PER_M, 5), Vec2::new(7.5, 0.0), 8.0);
    assert!(seen >= 40, "only {seen} cells seen");
    // And over the UAV's map, where it sees too little to say, a route exists.
    let map = map_from(&uav, K_PER_M, 5);
    assert!(route::plan(&map, Vec2::new(-4.0, -4.0), Vec2::new(5.0, 4.0)).is_some());
}

#[test]
fn exact_depth_keeps_its_full_range() {
    // Error-free depth (lite's) counts to the map's 12 m range, as before.
    let pose = CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 0.7), 0.0, 0.26);
    let mut map = HeightMap::new(Vec2::ZERO, 40.0);
    let mut rng = Rng::new(7, "stereo");
    map.integrate(&noisy_ground(pose, 0.0, &mut rng), 12.0, 1);
    let (far_seen, _) = relief(&map, Vec2::new(9.0, 0.0), 2.0);
    assert!(far_seen > 10, "{far_seen} cells seen 7-11 m out");
}
