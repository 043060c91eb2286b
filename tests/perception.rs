//! The detector stage on rendered frames: what a 30%-visible person and a church look like
//! to it, how many phantoms a mission sees, and the back-projection's error pattern.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::{Vec2, Vec3};
use heroic_engine::paper;
use heroic_engine::perception::{
    backproject, CalibratedVerifier, ClassMap, DepthNoise, Detection, Detector, LiteCatalog,
    LiteDetector, RenderedDetector, Verdict, Verifier, Vocabulary,
};
use heroic_engine::render::{CameraPose, Frame, Gpu, RenderConfig, Renderer};
use heroic_engine::rng::Rng;
use heroic_engine::scene::{Entity, Scene, Tier};
use heroic_engine::world::World;

fn gpu() -> Gpu {
    Gpu::headless().unwrap_or_else(|e| panic!("{e}"))
}

fn detector(scene: &Scene, seed: u64) -> RenderedDetector {
    RenderedDetector::new(
        ClassMap::from_scene(scene),
        Vocabulary::builtin().unwrap(),
        Rng::new(seed, "test/detector"),
    )
}

/// Whether a detection's box centre falls on `id` in the frame's id buffer.
fn on(frame: &Frame, det: &Detection, id: u32) -> bool {
    let c = det.bbox.centre();
    let (u0, v0) = (det.bbox.u0.max(0.0) as u32, det.bbox.v0.max(0.0) as u32);
    let (u1, v1) = (det.bbox.u1 as u32, det.bbox.v1 as u32);
    let centre_hit = frame.id_at(c.x as u32, c.y as u32) == Some(id);
    centre_hit
        || (v0..v1.min(frame.height()))
            .any(|v| (u0..u1.min(frame.width())).any(|u| frame.id_at(u, v) == Some(id)))
}

/// A level camera at `eye_height_m` looking at `target` from `range_m`, from the first of
/// 24 bearings with a clear view of its top.
fn clear_view(
    world: &World,
    target: &Entity,
    range_m: f32,
    eye_height_m: f32,
) -> Option<CameraPose> {
    (0..24).find_map(|k| {
        let a = k as f32 / 24.0 * std::f32::consts::TAU;
        let base = target.position_m;
        let eye = base + Vec3::new(a.cos(), a.sin(), 0.0) * range_m + Vec3::Z * eye_height_m;
        let top = base + Vec3::Z * (0.9 * target.height_m());
        let aim = base + Vec3::Z * (0.5 * target.height_m());
        let to = aim - eye;
        let decline = (-to.z).atan2(to.truncate().length());
        world
            .line_of_sight(eye, top, Some(target.id))
            .then(|| CameraPose::from_yaw_decline(eye, a + std::f32::consts::PI, decline))
    })
}

#[test]
fn a_thirty_percent_visible_person_is_detected_only_at_close_range() {
    let gpu = gpu();
    // The disaster seed whose victim is least visible.
    let scene = (0..12)
        .map(|s| Scene::generate(Tier::Disaster, s).unwrap())
        .min_by(|a, b| {
            let nu = |s: &Scene| s.primary_target().unwrap().visible_fraction.unwrap();
            nu(a).total_cmp(&nu(b))
        })
        .unwrap();
    let victim = scene.primary_target().unwrap().clone();
    let nu = victim.visible_fraction.unwrap();
    assert!(nu < 0.36, "{nu}");
    let world = World::from_scene(&scene).unwrap();
    let mut renderer =
        Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
    let mut det = detector(&scene, 1);
    let r_max = 244.3 * nu * 1.7 / paper::PX_MIN;
    let hidden = (1.0 - nu) * victim.height_m();
    let mut rates = Vec::new();
    for range in [2.5_f32, 3.5, 6.0, 9.0, 14.0, 20.0] {
        let Some(pose) = clear_view(&world, &victim, range, hidden + 0.05) else {
            continue;
        };
        let frame = renderer.render(&[pose]).unwrap().remove(0);
        let trials = 60;
        let mut hits = 0;
        let mut heights = Vec::new();
        for _ in 0..trials {
            for d in det.detect(&frame, "person") {
                if d.label == "person" && on(&frame, &d, victim.id) {
                    hits += 1;
                    heights.push(d.bbox.height_px());
                }
            }
        }
        let rate = hits as f32 / trials as f32;
        println!(
            "R = {range} m (R_max {r_max:.1}): rate {rate:.2}, box heights {:?}",
            heights.first()
        );
        rates.push((range, rate, heights));
    }
    for (range, rate, heights) in &rates {
        if *range <= 0.8 * r_max {
            assert!(*rate > 0.7, "R = {range}: rate {rate}");
            let median = {
                let mut h = heights.clone();
                h.sort_by(f32::total_cmp);
                h[h.len() / 2]
            };
            assert!(
                (paper::PX_MIN..6.0 * paper::PX_MIN).contains(&median),
                "R = {range}: box {median}"
            );
        }
        if *range >= 2.0 * r_max {
            assert!(*rate < 0.2, "R = {range}: rate {rate} beyond R_max {r_max}");
        }
    }
}

#[test]
fn a_church_is_detected_from_a_hundred_metres() {
    let gpu = gpu();
    let scene = (0..40)
        .map(|s| Scene::generate(Tier::Standard, s).unwrap())
        .find(|s| s.primary_target().unwrap().label == "church")
        .unwrap();
    let church = scene.primary_target().unwrap().clone();
    let world = World::from_scene(&scene).unwrap();
    let mut renderer =
        Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
    let mut det = detector(&scene, 2);
    let pose = clear_view(&world, &church, 105.0, 25.0).expect("no clear view of the church");
    let frame = renderer.render(&[pose]).unwrap().remove(0);
    let mut hits = 0;
    for _ in 0..40 {
        hits += det
            .detect(&frame, "church")
            .iter()
            .filter(|d| d.label == "church" && on(&frame, d, church.id))
            .count();
    }
    assert!(hits >= 30, "church found {hits}/40 times at 105 m");
}

/// A lawnmower over the disk at the law's altitude for the standard tier's person target.
fn sweep_poses(scene: &Scene, altitude_m: f32, frames: usize) -> Vec<CameraPose> {
    let r = scene.search_disk.radius_m;
    let mut poses = Vec::new();
    let spacing = 10.0;
    let mut y = -r;
    let mut dir = 1.0;
    while poses.len() < frames && y <= r {
        let mut x = -r;
        while x <= r && poses.len() < frames {
            let p = Vec2::new(dir * x, y);
            let z = scene.terrain.height_at(p) + altitude_m;
            poses.push(CameraPose::from_yaw_decline(
                p.extend(z),
                if dir > 0.0 { 0.0 } else { std::f32::consts::PI },
                1.2,
            ));
            x += 5.0;
        }
        y += spacing;
        dir = -dir;
    }
    poses
}

#[test]
fn a_mission_sees_tens_of_goal_class_phantoms() {
    let gpu = gpu();
    let mut per_mission = Vec::new();
    for seed in 0..3 {
        let scene = (seed * 10..)
            .map(|s| Scene::generate(Tier::Standard, s).unwrap())
            .find(|s| s.primary_target().unwrap().label == "person")
            .unwrap();
        let target = scene.truth.primary_id;
        let mut renderer =
            Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
        let mut det = detector(&scene, seed);
        let poses = sweep_poses(&scene, 9.9, 300);
        let mut phantoms = 0;
        for chunk in poses.chunks(2) {
            for frame in renderer.render(chunk).unwrap() {
                phantoms += det
                    .detect(&frame, "person")
                    .iter()
                    .filter(|d| d.label == "person" && !on(&frame, d, target))
                    .count();
            }
        }
        // Scale to a 900 s mission of two robots at one frame a second.
        let scaled = phantoms as f32 * 1800.0 / poses.len() as f32;
        println!(
            "seed {}: {phantoms} phantoms in {} frames, {scaled:.0} per mission",
            scene.seed,
            poses.len()
        );
        per_mission.push(scaled);
    }
    let mean = per_mission.iter().sum::<f32>() / per_mission.len() as f32;
    assert!(
        (10.0..=150.0).contains(&mean),
        "{mean:.0} phantoms per mission"
    );
}

#[test]
fn far_back_projections_have_good_bearing_and_bad_range() {
    let gpu = gpu();
    let noise = DepthNoise::default();
    let mut planar = Vec::new();
    let mut miss = Vec::new();
    for seed in 0..60 {
        let scene = Scene::generate(Tier::Standard, seed).unwrap();
        let target = scene.primary_target().unwrap().clone();
        if !matches!(target.label.as_str(), "church" | "truck") {
            continue;
        }
        let world = World::from_scene(&scene).unwrap();
        let mut renderer =
            Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
        let mut det = detector(&scene, seed);
        let centre = target.position_m + Vec3::Z * (0.5 * target.height_m());
        for (k, range) in [15.0_f32, 25.0, 35.0, 50.0, 65.0].into_iter().enumerate() {
            let Some(pose) = clear_view(&world, &target, range, 10.0) else {
                continue;
            };
            let frame = renderer.render(&[pose]).unwrap().remove(0);
            let depth = heroic_engine::perception::sense(&frame, &noise, seed * 16 + k as u64);
            for d in det.detect(&frame, &target.label) {
                if d.label != target.label || !on(&frame, &d, target.id) {
                    continue;
                }
                let Some(b) = backproject(&d, &frame.intrinsics, &depth) else {
                    continue;
                };
                let t = (centre - b.origin_m).dot(b.direction);
                miss.push((b.origin_m + b.direction * t).distance(centre));
                if let Some(p) = b.point_m {
                    planar.push(p.truncate().distance(target.position_xy()));
                }
            }
        }
        if planar.len() > 60 {
            break;
        }
    }
    planar.sort_by(f32::total_cmp);
    miss.sort_by(f32::total_cmp);
    let (mp, mm) = (planar[planar.len() / 2], miss[miss.len() / 2]);
    println!(
        "{} far detections: median planar error {mp:.1} m, median bearing miss {mm:.2} m",
        planar.len()
    );
    assert!(planar.len() >= 20);
    assert!(mm < 2.5, "bearing miss {mm}");
    assert!((6.0..=25.0).contains(&mp), "median planar error {mp}");
    // The paper: 10-18 m against 1-2 m. Here (D455-class stereo, whole-box median) the
    // range error is about four times the bearing miss (docs/CALIBRATION.md).
    assert!(mp > 3.0 * mm, "range should be much worse than bearing");
}

#[test]
fn the_verifier_confirms_a_close_victim_and_rejects_empty_ground() {
    let gpu = gpu();
    let scene = Scene::generate(Tier::Disaster, 0).unwrap();
    let victim = scene.primary_target().unwrap().clone();
    let world = World::from_scene(&scene).unwrap();
    let mut renderer =
        Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
    let nu = victim.visible_fraction.unwrap();
    let pose = clear_view(&world, &victim, 2.5, (1.0 - nu) * victim.height_m() + 0.05).unwrap();
    let frame = renderer.render(&[pose]).unwrap().remove(0);
    let mut v = CalibratedVerifier::new(
        ClassMap::from_scene(&scene),
        Vocabulary::builtin().unwrap(),
        Default::default(),
        Rng::new(3, "v"),
    );
    let at = victim.position_m + Vec3::Z * 1.2;
    let confirmed = (0..100)
        .filter(|_| v.verify(&frame, at, "person") == Verdict::Confirmed)
        .count();
    assert!(confirmed > 85, "{confirmed}");
    let beside = at + (pose.position_m() - at).cross(Vec3::Z).normalize() * 2.5;
    let wrong = (0..100)
        .filter(|_| {
            v.verify(&frame, beside.with_z(victim.position_m.z), "person") == Verdict::Confirmed
        })
        .count();
    assert!(wrong < 15, "{wrong}");
}

#[test]
fn lite_and_rendered_detectors_agree_on_what_is_resolvable() {
    let gpu = gpu();
    let scene = Scene::generate(Tier::Standard, 5).unwrap();
    let target = scene.primary_target().unwrap().clone();
    let world = World::from_scene(&scene).unwrap();
    let vocab = Vocabulary::builtin().unwrap();
    let mut renderer =
        Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
    let mut rendered = detector(&scene, 4);
    let mut lite = LiteDetector::new(LiteCatalog::new(&scene, &vocab), vocab, Rng::new(4, "lite"));
    let h = target.height_m();
    let resolvable = 244.3 * h / paper::PX_MIN;
    for (range, expect_high) in [(0.5 * resolvable, true), (3.0 * resolvable, false)] {
        let Some(pose) = clear_view(&world, &target, range.max(3.0), 0.5 * h) else {
            continue;
        };
        let frame = renderer.render(&[pose]).unwrap().remove(0);
        let (mut a, mut b) = (0, 0);
        for _ in 0..50 {
            a += rendered
                .detect(&frame, &target.label)
                .iter()
                .filter(|d| d.label == target.label && on(&frame, d, target.id))
                .count();
            b += lite
                .detect(&world, &pose, &frame.intrinsics, &target.label)
                .iter()
                .filter(|d| {
                    d.label == target.label
                        && (d.bbox.centre()
                            - frame.intrinsics.cx_px * Vec2::X
                            - frame.intrinsics.cy_px * Vec2::Y)
                            .length()
                            < 0.5 * d.bbox.height_px().max(d.bbox.width_px()) + 20.0
                })
                .count();
        }
        println!(
            "{} at {range:.1} m: rendered {a}/50, lite {b}/50",
            target.label
        );
        if expect_high {
            assert!(a > 35 && b > 35, "rendered {a}, lite {b}");
        } else {
            assert!(a < 15 && b < 15, "rendered {a}, lite {b}");
        }
    }
}

#[test]
fn malformed_frames_give_no_detections() {
    let gpu = gpu();
    let scene = Scene::generate(Tier::Farm, 1).unwrap();
    let mut renderer =
        Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
    let pose = CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 20.0), 0.0, 1.0);
    let mut frame = renderer.render(&[pose]).unwrap().remove(0);
    let mut det = detector(&scene, 5);
    frame.pose.world_from_camera.translation.y = f32::INFINITY;
    assert!(det.detect(&frame, "person").is_empty());
    let mut empty = renderer.render(&[pose]).unwrap().remove(0);
    empty.ids.clear();
    assert!(det.detect(&empty, "person").is_empty());
    let mut bad = pose;
    bad.world_from_camera.translation.x = f32::NAN;
    assert!(renderer.render(&[bad]).is_err());
}
