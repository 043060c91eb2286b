//! The renderer against the geometry (golden checks on numbers, not images): depth equals
//! the parry ray-cast range, pixel heights follow f_y h / R, occluded things do not show,
//! a person in rubble shows only its visible fraction. Runs on lavapipe in CI.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::{Vec2, Vec3};
use heroic_engine::camera::Intrinsics;
use heroic_engine::render::{CameraPose, Frame, Gpu, RenderConfig, Renderer, SKY_ID, TERRAIN_ID};
use heroic_engine::rng::Rng;
use heroic_engine::scene::{EntityKind, Scene, Tier};
use heroic_engine::world::World;
use heroic_tests::{cuboid, entity, flat_scene, person_at, wall_at};

fn gpu() -> Gpu {
    Gpu::headless().unwrap_or_else(|e| panic!("{e}"))
}

fn render_one(gpu: &Gpu, scene: &Scene, pose: CameraPose) -> Frame {
    let mut r = Renderer::new(&gpu.device, &gpu.queue, scene, RenderConfig::default()).unwrap();
    r.render(&[pose]).unwrap().remove(0)
}

/// Rows covered by `id` in the id buffer: (top, bottom) inclusive.
fn id_rows(frame: &Frame, id: u32) -> Option<(u32, u32)> {
    let w = frame.width();
    let rows: Vec<u32> = frame
        .ids
        .iter()
        .enumerate()
        .filter(|(_, v)| **v == id)
        .map(|(i, _)| i as u32 / w)
        .collect();
    Some((*rows.iter().min()?, *rows.iter().max()?))
}

/// Whether pixel (u, v) and its 8 neighbours show one id (not a silhouette).
fn interior(frame: &Frame, u: u32, v: u32) -> bool {
    let id = frame.id_at(u, v);
    (-1i32..=1).all(|dv| {
        (-1i32..=1).all(|du| frame.id_at((u as i32 + du) as u32, (v as i32 + dv) as u32) == id)
    })
}

#[test]
fn depth_equals_the_ray_cast_range_within_one_percent() {
    let gpu = gpu();
    let mut rng = Rng::new(9, "depth");
    for tier in Tier::ALL {
        let scene = Scene::generate(tier, 1).unwrap();
        let world = World::from_scene(&scene).unwrap();
        let s = scene.spawn.ugv_m;
        let ground = scene.terrain.height_at(s);
        let poses = [
            CameraPose::from_yaw_decline(s.extend(ground + 0.7), scene.spawn.heading_rad, 0.14),
            CameraPose::from_yaw_decline(s.extend(ground + 20.0), scene.spawn.heading_rad, 1.0),
        ];
        let mut r =
            Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
        let frames = r.render(&poses).unwrap();
        let (mut checked, mut within) = (0, 0);
        let mut errors = Vec::new();
        for frame in &frames {
            let k = frame.intrinsics;
            for _ in 0..600 {
                let u = rng.range_usize(1, k.width_px as usize - 2) as u32;
                let v = rng.range_usize(1, k.height_px as usize - 2) as u32;
                let depth = frame.depth_at(u, v).unwrap();
                if depth <= 0.0 || !interior(frame, u, v) {
                    continue;
                }
                let ray = frame
                    .pose
                    .ray_world(&k, Vec2::new(u as f32 + 0.5, v as f32 + 0.5));
                let Some(hit) = world.cast_ray(frame.pose.position_m(), ray, 2000.0) else {
                    continue;
                };
                let range = frame.range_at(u, v).unwrap();
                let rel = (range - hit.distance_m).abs() / hit.distance_m;
                checked += 1;
                if rel <= 0.01 {
                    within += 1;
                }
                errors.push(rel);
                // The id buffer names what the ray hit.
                let id = frame.id_at(u, v).unwrap();
                if rel < 0.01 {
                    assert_eq!(
                        hit.entity_id.unwrap_or(TERRAIN_ID),
                        id,
                        "{tier}: ids disagree at ({u}, {v})"
                    );
                }
            }
        }
        errors.sort_by(f32::total_cmp);
        let median = errors[errors.len() / 2];
        let share = within as f32 / checked as f32;
        println!(
            "{tier}: {checked} pixels, {:.1}% within 1%, median error {:.4}%",
            share * 100.0,
            median * 100.0
        );
        assert!(checked > 300, "{tier}: only {checked} pixels checked");
        assert!(
            share >= 0.99,
            "{tier}: only {:.1}% within 1%",
            share * 100.0
        );
        assert!(median < 0.002, "{tier}: median error {median}");
    }
}

#[test]
fn pixel_height_follows_fy_h_over_r() {
    let gpu = gpu();
    let h = 1.7;
    let person = entity(
        1,
        "person",
        EntityKind::Target,
        Vec3::ZERO,
        vec![cuboid(
            Vec3::new(0.0, 0.0, 0.5 * h),
            Vec3::new(0.1, 0.25, 0.5 * h),
            0.0,
        )],
    );
    let scene = flat_scene(vec![person]);
    let k = Intrinsics::PAPER;
    for range in [4.0_f32, 7.0, 10.0, 14.0, 20.0, 30.0] {
        // A level camera at mid-height, `range` from the person's front face.
        let pose = CameraPose::from_yaw_decline(Vec3::new(-(range + 0.1), 0.0, 0.5 * h), 0.0, 0.0);
        let frame = render_one(&gpu, &scene, pose);
        let (top, bottom) = id_rows(&frame, 1).unwrap();
        let px = (bottom - top + 1) as f32;
        let expected = k.pixel_extent(h, range);
        assert!(
            (px - expected).abs() <= 2.0,
            "R = {range}: {px} px, expected {expected:.1}"
        );
    }
}

#[test]
fn a_person_behind_a_wall_does_not_appear() {
    let gpu = gpu();
    let person = person_at(1, 10.0);
    let wall = wall_at(2, 6.0);
    let scene = flat_scene(vec![person, wall]);
    let ground_view = CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 0.7), 0.0, 0.0);
    let frame = render_one(&gpu, &scene, ground_view);
    assert!(!frame.ids.contains(&1), "the person shows through the wall");
    assert!(frame.ids.contains(&2));
    // From above the wall, it is in view.
    let air_view = CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 12.0), 0.0, 0.7);
    assert!(render_one(&gpu, &scene, air_view).ids.contains(&1));
}

#[test]
fn a_person_in_rubble_shows_only_its_visible_fraction() {
    let gpu = gpu();
    let k = Intrinsics::PAPER;
    for seed in 0..4 {
        let scene = Scene::generate(Tier::Disaster, seed).unwrap();
        let world = World::from_scene(&scene).unwrap();
        let victim = scene.primary_target().unwrap().clone();
        let nu = victim.visible_fraction.unwrap();
        let hidden_m = (1.0 - nu) * victim.height_m();
        let base = victim.position_m;
        let range = 4.0;
        // A level camera at the rubble's top, from a side with a clear view of the head.
        let Some(pose) = (0..24).find_map(|k| {
            let a = k as f32 / 24.0 * std::f32::consts::TAU;
            let eye = base + Vec3::new(a.cos(), a.sin(), 0.0) * range + Vec3::Z * (hidden_m + 0.02);
            let head = base + Vec3::Z * (victim.height_m() - 0.1);
            let open = world.line_of_sight(eye, head, Some(victim.id))
                && world.line_of_sight(eye, base + Vec3::Z * (hidden_m + 0.3), Some(victim.id));
            open.then(|| CameraPose::from_yaw_decline(eye, a + std::f32::consts::PI, 0.0))
        }) else {
            continue;
        };
        let frame = render_one(&gpu, &scene, pose);
        let (top, bottom) = id_rows(&frame, victim.id).unwrap();
        let px = (bottom - top + 1) as f32;
        let full = k.pixel_extent(victim.height_m(), range);
        let visible = k.pixel_extent(nu * victim.height_m(), range);
        assert!(
            px < 0.5 * full + 0.5 * visible + 2.0,
            "seed {seed}: {px} px of a {full:.0} px person (nu {nu:.2})"
        );
        assert!(
            (px - visible).abs() <= 0.2 * visible + 2.0,
            "seed {seed}: {px} px, visible part {visible:.1} px"
        );
    }
}

#[test]
fn sky_and_terrain_have_their_ids() {
    let gpu = gpu();
    let scene = flat_scene(vec![entity(
        1,
        "box",
        EntityKind::Prop,
        Vec3::new(5.0, 0.0, 0.0),
        vec![cuboid(Vec3::new(5.0, 0.0, 0.5), Vec3::splat(0.5), 0.0)],
    )]);
    let frame = render_one(
        &gpu,
        &scene,
        CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 1.0), 0.0, 0.0),
    );
    let k = frame.intrinsics;
    assert_eq!(frame.id_at(k.width_px / 2, 2), Some(SKY_ID));
    assert_eq!(frame.depth_at(k.width_px / 2, 2), Some(0.0));
    assert_eq!(
        frame.id_at(k.width_px / 2, k.height_px - 3),
        Some(TERRAIN_ID)
    );
    // The ground below a level camera 1 m up, at the bottom row: z-depth = 1 / tan(angle).
    let v = k.height_px - 1;
    let tan = (v as f32 + 0.5 - k.cy_px) / k.fy_px;
    let d = frame.depth_at(k.width_px / 2, v).unwrap();
    assert!((d - 1.0 / tan).abs() < 0.01, "{d} vs {}", 1.0 / tan);
}

#[test]
fn culling_changes_cost_not_pixels() {
    let gpu = gpu();
    let scene = Scene::generate(Tier::Hiker, 2).unwrap();
    let s = scene.spawn.ugv_m;
    let pose = CameraPose::from_yaw_decline(
        s.extend(scene.terrain.height_at(s) + 0.7),
        scene.spawn.heading_rad,
        0.1,
    );
    let mut culled = Renderer::new(
        &gpu.device,
        &gpu.queue,
        &scene,
        RenderConfig {
            level_of_detail: false,
            ..RenderConfig::default()
        },
    )
    .unwrap();
    let mut full = Renderer::new(
        &gpu.device,
        &gpu.queue,
        &scene,
        RenderConfig {
            frustum_culling: false,
            level_of_detail: false,
            ..RenderConfig::default()
        },
    )
    .unwrap();
    let a = culled.render(&[pose]).unwrap().remove(0);
    let b = full.render(&[pose]).unwrap().remove(0);
    assert!(
        culled.stats().instances_drawn * 10 < full.stats().instances_drawn * 9,
        "{:?} vs {:?}",
        culled.stats(),
        full.stats()
    );
    assert_eq!(a.ids, b.ids);
    assert_eq!(a.depth_m, b.depth_m);
}

/// Several cameras in one call each get their own targets and read-back: every frame is
/// the one that camera gives alone, in pose order, and the stats sum over the cameras.
#[test]
fn one_call_for_two_cameras_gives_each_its_own_frame() {
    let gpu = gpu();
    let scene = Scene::generate(Tier::Forest, 3).unwrap();
    let s = scene.spawn.ugv_m;
    let ground = scene.terrain.height_at(s);
    let low = CameraPose::from_yaw_decline(s.extend(ground + 0.7), scene.spawn.heading_rad, 0.1);
    let high = CameraPose::from_yaw_decline(s.extend(ground + 25.0), 0.5, 0.9);
    let mut both = Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
    let frames = both.render(&[low, high]).unwrap();
    let together = both.stats();
    let mut alone =
        Renderer::new(&gpu.device, &gpu.queue, &scene, RenderConfig::default()).unwrap();
    let mut drawn = 0;
    for (frame, pose) in frames.iter().zip([low, high]) {
        let single = alone.render(&[pose]).unwrap().remove(0);
        drawn += alone.stats().instances_drawn;
        assert_eq!(frame.pose, pose);
        assert_eq!(frame.ids, single.ids);
        assert_eq!(frame.depth_m, single.depth_m);
        assert_eq!(frame.colour_rgba8, single.colour_rgba8);
    }
    assert_ne!(frames[0].ids, frames[1].ids);
    assert_eq!(together.instances_drawn, drawn);
}
