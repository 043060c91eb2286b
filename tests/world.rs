//! The physics world against the scene geometry: ray casts, line of sight, the UGV's
//! stalls, and the warehouse's two entries.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::{Mat3, Vec2, Vec3};
use heroic_engine::rng::Rng;
use heroic_engine::scene::{EntityKind, Scene, Shape, Tier};
use heroic_engine::world::{Uav, UavParams, Ugv, UgvParams, World};
use heroic_tests::{cuboid, drive_route, entity, flat_scene, person_at, wall_at};

/// Distance along a unit ray to an oriented box, if it hits.
fn ray_box(origin: Vec3, dir: Vec3, centre: Vec3, rot: glam::Quat, half: Vec3) -> Option<f32> {
    let inv = rot.inverse();
    let o = inv * (origin - centre);
    let d = inv * dir;
    let (mut t0, mut t1) = (f32::NEG_INFINITY, f32::INFINITY);
    for k in 0..3 {
        if d[k].abs() < 1e-9 {
            if o[k].abs() > half[k] {
                return None;
            }
            continue;
        }
        let a = (-half[k] - o[k]) / d[k];
        let b = (half[k] - o[k]) / d[k];
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    (t0 <= t1 && t1 > 0.0).then_some(t0.max(0.0))
}

#[test]
fn downward_rays_meet_the_terrain() {
    for tier in [Tier::Standard, Tier::Hiker] {
        let mut scene = Scene::generate(tier, 1).unwrap();
        scene.entities.clear();
        let target = scene.truth.target_ids[0];
        let _ = target;
        let world = World::from_scene(&Scene {
            entities: Vec::new(),
            ..scene.clone()
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let mut rng = Rng::new(5, "test");
        for _ in 0..200 {
            let p = rng.in_disk(scene.search_disk.radius_m);
            let hit = world.cast_ray(p.extend(50.0), -Vec3::Z, 100.0).unwrap();
            let expected = scene.terrain.height_at(p);
            assert!(
                (hit.point_m.z - expected).abs() < 0.03,
                "{p}: {} vs {expected}",
                hit.point_m.z
            );
            assert_eq!(hit.entity_id, None);
        }
    }
}

#[test]
fn rays_hit_boxes_where_the_geometry_says() {
    let mut rng = Rng::new(11, "rays");
    let mut checked = 0;
    for tier in Tier::ALL {
        let scene = Scene::generate(tier, 0).unwrap();
        let world = World::from_scene(&scene).unwrap();
        for e in scene
            .entities
            .iter()
            .filter(|e| e.kind != EntityKind::Vegetation)
        {
            for part in e.parts.iter().filter(|p| p.solid) {
                let Shape::Cuboid { half_extents_m } = part.shape else {
                    continue;
                };
                if part.centre_m.z < scene.terrain.height_at(part.centre_m.truncate()) + 0.05 {
                    continue;
                }
                // A ray from a random point 2-8 m away, aimed at the box centre.
                let dir = Vec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-0.6, 0.2),
                )
                .normalize();
                let origin = part.centre_m - dir * rng.range(2.0, 8.0);
                let analytic =
                    ray_box(origin, dir, part.centre_m, part.rotation, half_extents_m).unwrap();
                let hit = world.cast_ray(origin, dir, 20.0).unwrap();
                // Something else may stand in front, never behind.
                assert!(
                    hit.distance_m <= analytic + 2e-3,
                    "{} hit at {} > box at {analytic}",
                    e.label,
                    hit.distance_m
                );
                if hit.entity_id == Some(e.id)
                    && analytic > 0.0
                    && (hit.distance_m - analytic).abs() < 2e-3
                {
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 150, "only {checked} exact hits");
}

#[test]
fn stems_are_cylinders_of_their_radius() {
    let scene = Scene::generate(Tier::Forest, 2).unwrap();
    let tree = scene
        .entities
        .iter()
        .find(|e| e.label == "tree")
        .unwrap()
        .clone();
    let Shape::Cylinder { radius_m, .. } = tree.parts[0].shape else {
        panic!()
    };
    let axis = Mat3::from_quat(tree.parts[0].rotation).z_axis;
    assert!(axis.z > 0.999);
    let mut alone = scene.clone();
    alone.entities = vec![tree.clone()];
    let world = World::from_scene(&alone).unwrap();
    let base = tree.position_m + Vec3::Z * 1.5;
    for k in 0..12 {
        let a = k as f32 * 0.5;
        let from = base + Vec3::new(a.cos(), a.sin(), 0.0) * 6.0;
        let hit = world.cast_ray(from, base - from, 10.0).unwrap();
        assert_eq!(hit.entity_id, Some(tree.id));
        assert!(
            (hit.distance_m - (6.0 - radius_m)).abs() < 0.01,
            "{} vs {}",
            hit.distance_m,
            6.0 - radius_m
        );
    }
}

#[test]
fn a_wall_blocks_the_line_of_sight() {
    let person = person_at(1, 10.0);
    let wall = wall_at(2, 6.0);
    let world = World::from_scene(&flat_scene(vec![person.clone(), wall])).unwrap();
    let eye = Vec3::new(0.0, 0.0, 0.7);
    assert!(!world.line_of_sight(eye, Vec3::new(10.0, 0.0, 1.0), Some(1)));
    // Over the wall from a drone's height the person is in sight.
    assert!(world.line_of_sight(
        Vec3::new(0.0, 0.0, 12.0),
        Vec3::new(10.0, 0.0, 1.6),
        Some(1)
    ));
    // Without the wall, the person is visible from the ground too.
    let world = World::from_scene(&flat_scene(vec![person])).unwrap();
    assert!(world.line_of_sight(eye, Vec3::new(10.0, 0.0, 1.0), Some(1)));
}

/// A 10 m wide wall across the x axis at x = 5 m, entity 1, `2 * half_thickness_m` thick
/// and `2 * half_height_m` tall.
fn wall_across_x5(half_thickness_m: f32, half_height_m: f32) -> heroic_engine::scene::Entity {
    entity(
        1,
        "wall",
        EntityKind::Structure,
        Vec3::new(5.0, 0.0, 0.0),
        vec![cuboid(
            Vec3::new(5.0, 0.0, half_height_m),
            Vec3::new(half_thickness_m, 5.0, half_height_m),
            0.0,
        )],
    )
}

#[test]
fn a_ugv_driven_into_a_wall_stalls_instead_of_passing() {
    let wall = wall_across_x5(0.15, 1.5);
    let world = World::from_scene(&flat_scene(vec![wall])).unwrap();
    let mut ugv = Ugv::new(&world, Vec2::ZERO, 0.0, UgvParams::default());
    let mut stalled_at = None;
    for step in 0..200 {
        let r = ugv.drive(&world, Vec2::new(1.2, 0.0), 0.1);
        assert!(
            ugv.position_m.x < 5.0 - 0.15 - 0.25,
            "passed into the wall: {}",
            ugv.position_m
        );
        if r.stalled {
            stalled_at = Some(step);
            break;
        }
    }
    let step = stalled_at.expect("never reported a stall");
    assert!(
        ugv.position_m.x > 4.0,
        "stopped early at {}",
        ugv.position_m
    );
    assert!(step < 80, "stall took {step} steps");
}

#[test]
fn a_ugv_crosses_open_ground_and_climbs_a_low_step_but_not_a_high_one() {
    let scene = Scene::generate(Tier::Standard, 4).unwrap();
    let mut open = scene.clone();
    open.entities.clear();
    let world = World::from_scene(&open).unwrap();
    let mut ugv = Ugv::new(&world, Vec2::ZERO, 0.0, UgvParams::default());
    for _ in 0..100 {
        let r = ugv.drive(&world, Vec2::new(0.0, 1.2), 0.1);
        assert!(!r.stalled);
    }
    assert!((ugv.position_m.y - 12.0).abs() < 0.3, "{}", ugv.position_m);
    let ground = world.ground_height_m(ugv.position_xy());
    assert!(
        (ugv.position_m.z - ground).abs() < 0.2,
        "{} vs ground {ground}",
        ugv.position_m.z
    );

    for (height, climbs) in [(0.2, true), (0.6, false)] {
        let step = entity(
            1,
            "step",
            EntityKind::Structure,
            Vec3::new(3.0, 0.0, 0.0),
            vec![cuboid(
                Vec3::new(5.0, 0.0, 0.5 * height),
                Vec3::new(2.0, 3.0, 0.5 * height),
                0.0,
            )],
        );
        let world = World::from_scene(&flat_scene(vec![step])).unwrap();
        let mut ugv = Ugv::new(&world, Vec2::ZERO, 0.0, UgvParams::default());
        let (_, stalled) = drive_route(&world, &mut ugv, &[Vec2::new(5.0, 0.0)], 20.0);
        assert_eq!(
            ugv.position_m.x > 4.5,
            climbs,
            "step {height}: at {}",
            ugv.position_m
        );
        assert_eq!(stalled, !climbs);
    }
}

#[test]
fn the_uav_keeps_its_altitude_band_and_does_not_fly_through_walls() {
    let wall = wall_across_x5(0.2, 5.0);
    let world = World::from_scene(&flat_scene(vec![wall])).unwrap();
    let mut uav = Uav::new(&world, Vec2::ZERO, 0.0, UavParams::default());
    for _ in 0..100 {
        uav.fly_toward(&world, Vec3::new(20.0, 0.0, 6.0), 0.1);
        assert!(uav.position_m.x < 5.0 - 0.2 - 0.35, "{}", uav.position_m);
    }
    for _ in 0..200 {
        uav.fly_toward(&world, Vec3::new(0.0, 0.0, 100.0), 0.1);
    }
    assert!(
        (uav.position_m.z - 40.0).abs() < 0.05,
        "ceiling: {}",
        uav.position_m
    );
    for _ in 0..100 {
        let before = uav.position_m;
        uav.fly_toward(&world, Vec3::new(1.0, 0.0, 12.0), 0.1);
        let step = uav.position_m - before;
        assert!(
            step.truncate().length() <= 0.5 + 1e-3 && step.z.abs() <= 0.2 + 1e-3,
            "{step}"
        );
    }
}

/// The warehouse's entry points and outward directions, from the scene's ground truth.
fn warehouse_entries(scene: &Scene) -> (Vec2, Vec2, Vec2, Vec2, Vec2) {
    let w = scene
        .entities
        .iter()
        .find(|e| e.label == "warehouse")
        .unwrap();
    let find = |label: &str| {
        scene
            .truth
            .entries
            .iter()
            .find(|e| e.label == label)
            .unwrap()
            .position_m
    };
    let yaw = Vec2::from_angle(w.yaw_rad);
    let crack_out = yaw.rotate(Vec2::X);
    let corner_out = yaw.rotate(Vec2::new(-1.0, 1.0).normalize());
    (
        find("crack"),
        crack_out,
        find("collapsed corner"),
        corner_out,
        find("blocked door"),
    )
}

fn inside_warehouse(scene: &Scene, p: Vec2) -> bool {
    let w = scene
        .entities
        .iter()
        .find(|e| e.label == "warehouse")
        .unwrap();
    let local = Vec2::from_angle(-w.yaw_rad).rotate(p - w.position_xy());
    local.x.abs() < 0.5 * w.size_m.x - 0.5 && local.y.abs() < 0.5 * w.size_m.y - 0.5
}

#[test]
fn the_warehouse_is_entered_only_through_the_crack_or_the_collapsed_corner() {
    for seed in 0..3 {
        let scene = Scene::generate(Tier::Warehouse, seed).unwrap();
        let world = World::from_scene(&scene).unwrap();
        let (crack, crack_out, corner, corner_out, door) = warehouse_entries(&scene);
        let w = scene
            .entities
            .iter()
            .find(|e| e.label == "warehouse")
            .unwrap();
        let centre = w.position_xy();

        // Straight at the walls from all around: any path that ends inside went through
        // one of the two entries.
        for k in 0..24 {
            let a = k as f32 / 24.0 * std::f32::consts::TAU;
            let start = centre + Vec2::from_angle(a) * 30.0;
            let mut ugv = Ugv::new(
                &world,
                start,
                a + std::f32::consts::PI,
                UgvParams::default(),
            );
            let (path, _) = drive_route(&world, &mut ugv, &[centre], 60.0);
            if inside_warehouse(&scene, ugv.position_xy()) {
                let via_crack = path.iter().any(|p| p.distance(crack) < 1.5);
                let via_corner = path.iter().any(|p| p.distance(corner) < 6.0);
                assert!(
                    via_crack || via_corner,
                    "seed {seed}: entered from bearing {a:.2} elsewhere"
                );
            }
        }

        // Through the crack.
        let mut ugv = Ugv::new(&world, crack + crack_out * 3.0, 0.0, UgvParams::default());
        drive_route(
            &world,
            &mut ugv,
            &[crack + crack_out * 0.5, crack - crack_out * 3.0],
            40.0,
        );
        assert!(
            inside_warehouse(&scene, ugv.position_xy()),
            "seed {seed}: crack refused, at {}",
            ugv.position_xy()
        );

        // Through the collapsed corner.
        let mut ugv = Ugv::new(&world, corner + corner_out * 4.0, 0.0, UgvParams::default());
        drive_route(&world, &mut ugv, &[corner, corner - corner_out * 6.0], 60.0);
        assert!(
            inside_warehouse(&scene, ugv.position_xy()),
            "seed {seed}: corner refused, at {}",
            ugv.position_xy()
        );

        // Not through the blocked front door.
        let door_out = (door - centre).normalize();
        let mut ugv = Ugv::new(&world, door + door_out * 6.0, 0.0, UgvParams::default());
        let (_, stalled) = drive_route(&world, &mut ugv, &[door, door - door_out * 4.0], 40.0);
        assert!(
            !inside_warehouse(&scene, ugv.position_xy()),
            "seed {seed}: got in by the blocked door"
        );
        assert!(
            stalled,
            "seed {seed}: the blocked door did not stall the UGV"
        );
    }
}

#[test]
fn the_fast_ray_cast_agrees_with_the_mesh_ray_cast() {
    let mut rng = Rng::new(21, "fast");
    for tier in Tier::ALL {
        let scene = Scene::generate(tier, 2).unwrap();
        let world = World::from_scene(&scene).unwrap();
        let mut agree = 0;
        let n = 400;
        for _ in 0..n {
            let o = rng
                .in_disk(scene.search_disk.radius_m)
                .extend(rng.range(0.5, 30.0));
            let o = o + Vec3::Z * scene.terrain.height_at(o.truncate());
            let d = Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 0.1),
            )
            .normalize();
            let a = world.cast_ray(o, d, 80.0);
            let b = world.cast_ray_fast(o, d, 80.0);
            let same = match (a, b) {
                (None, None) => true,
                // Starting inside overlapping solids (a stem in its crown): either will do.
                (Some(a), Some(b)) if a.distance_m == 0.0 && b.distance_m == 0.0 => true,
                (Some(a), Some(b)) => {
                    a.entity_id == b.entity_id
                        && (a.distance_m - b.distance_m).abs() < 0.05 + 0.01 * a.distance_m
                }
                _ => false,
            };
            agree += usize::from(same);
        }
        assert!(agree as f32 >= 0.99 * n as f32, "{tier}: {agree}/{n}");
    }
}

/// The batch line of sight skips the terrain march where another object blocks the line
/// first: it still says what the fast cast says, sight line by sight line (the terrain
/// before the target, another object before it, nothing before it).
#[test]
fn the_fast_line_of_sight_reads_the_fast_cast() {
    let mut rng = Rng::new(22, "fast sight");
    for tier in Tier::ALL {
        let scene = Scene::generate(tier, 3).unwrap();
        let world = World::from_scene(&scene).unwrap();
        // Sight lines seen, blocked by the terrain, blocked by another object.
        let mut cases = [0; 3];
        for _ in 0..3000 {
            let eye = rng
                .in_disk(scene.search_disk.radius_m)
                .extend(if rng.chance(0.5) {
                    rng.range(0.2, 30.0)
                } else {
                    0.05
                });
            let eye = eye + Vec3::Z * scene.terrain.height_at(eye.truncate());
            // A point on an entity (its own id the target), or on open ground; low points
            // and eyes make sight lines that graze the terrain.
            let e = &scene.entities[rng.range_usize(0, scene.entities.len() - 1)];
            let (to, target) = if rng.chance(0.8) {
                let up = e.size_m.z * rng.range(0.0, 0.95);
                (e.position_m + Vec3::Z * up, Some(e.id))
            } else {
                let p = rng.in_disk(scene.search_disk.radius_m);
                (p.extend(scene.terrain.height_at(p) + 0.05), None)
            };
            let d = to - eye;
            let hit = world.cast_ray_fast(eye, d / d.length(), d.length() - 1e-3);
            let case = match hit {
                None => 0,
                Some(hit) if target.is_some() && hit.entity_id == target => 0,
                Some(hit) if hit.entity_id.is_none() => 1,
                Some(_) => 2,
            };
            cases[case] += 1;
            assert_eq!(
                world.line_of_sight_fast(eye, to, target),
                case == 0,
                "{tier}: {eye} -> {to} ({target:?})"
            );
        }
        assert!(cases.iter().all(|n| *n > 10), "{tier}: {cases:?}");
    }
}
