//! Scene generation across tiers: determinism, variety, and what the paper's tier table
//! says each tier contains.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::Vec2;
use heroic_engine::scene::{map, EntityKind, Scene, Tier};

fn stems_per_ha(scene: &Scene) -> f32 {
    let r = scene.search_disk.radius_m;
    let inside = scene
        .entities
        .iter()
        .filter(|e| e.label == "tree" && e.position_xy().length() <= r)
        .count();
    inside as f32 / (std::f32::consts::PI * r * r / 10_000.0)
}

#[test]
fn same_seed_same_bytes_different_seed_different_layout() {
    for tier in Tier::ALL {
        let a = Scene::generate(tier, 5).unwrap().to_json().unwrap();
        let b = Scene::generate(tier, 5).unwrap().to_json().unwrap();
        assert_eq!(a, b, "{tier}: not deterministic");
        let c = Scene::generate(tier, 6).unwrap();
        let d = Scene::generate(tier, 5).unwrap();
        let moved = c
            .primary_target()
            .unwrap()
            .position_xy()
            .distance(d.primary_target().unwrap().position_xy());
        assert!(
            moved > 1.0 || c.entities.len() != d.entities.len(),
            "{tier}: seeds 5 and 6 look alike"
        );
    }
}

#[test]
fn every_tier_has_its_targets_inside_the_disk_and_a_clear_spawn() {
    for tier in Tier::ALL {
        for seed in 0..8 {
            let s = Scene::generate(tier, seed).unwrap();
            assert!(!s.truth.target_ids.is_empty());
            for t in s.targets() {
                assert_eq!(t.kind, EntityKind::Target);
                assert!(
                    s.search_disk.contains(t.position_xy()),
                    "{tier} {seed}: target outside the disk"
                );
                let nu = t.visible_fraction.unwrap();
                assert!(nu > 0.0 && nu <= 1.0);
            }
            assert!(
                s.search_disk.contains(s.spawn.ugv_m),
                "{tier} {seed}: spawn outside"
            );
            let d = s
                .spawn
                .ugv_m
                .distance(s.primary_target().unwrap().position_xy());
            assert!(d > 15.0, "{tier} {seed}: spawn {d:.1} m from the target");
            // Ids are dense, 1-based, and the brief names a goal the law knows.
            for (i, e) in s.entities.iter().enumerate() {
                assert_eq!(e.id as usize, i + 1);
            }
            heroic_engine::scale_law::ScaleLaw::from_text(&s.mission).unwrap();
        }
    }
}

#[test]
fn standard_draws_every_goal_class_over_seeds() {
    let mut seen = std::collections::BTreeSet::new();
    for seed in 0..40 {
        let s = Scene::generate(Tier::Standard, seed).unwrap();
        seen.insert(s.primary_target().unwrap().label.clone());
        assert!(s.entities.iter().any(|e| e.kind == EntityKind::Clutter));
        assert!(
            s.entities.iter().filter(|e| e.label == "tree").count() >= 10,
            "groves"
        );
    }
    let want: std::collections::BTreeSet<String> = ["bench", "church", "person", "truck"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(seen, want);
}

#[test]
fn forest_canopy_is_24_to_30_m_and_sparse_or_dense() {
    let mut densities = Vec::new();
    for seed in 0..10 {
        let s = Scene::generate(Tier::Forest, seed).unwrap();
        assert_eq!(s.primary_target().unwrap().label, "hut");
        for tree in s.entities.iter().filter(|e| e.label == "tree") {
            assert!(
                (24.0..=30.0).contains(&tree.height_m()),
                "{}",
                tree.height_m()
            );
        }
        densities.push(stems_per_ha(&s));
    }
    let (lo, hi) = densities
        .iter()
        .fold((f32::MAX, 0.0_f32), |(a, b), d| (a.min(*d), b.max(*d)));
    assert!(lo < 200.0 && hi > 240.0, "densities {densities:?}");
}

#[test]
fn disaster_victim_is_inside_the_house_and_partly_hidden() {
    for seed in 0..10 {
        let s = Scene::generate(Tier::Disaster, seed).unwrap();
        let house = s
            .entities
            .iter()
            .find(|e| e.label == "collapsed house")
            .unwrap();
        assert_eq!(house.size_m.x, 20.0);
        let v = s.primary_target().unwrap();
        let local = Vec2::from_angle(-house.yaw_rad).rotate(v.position_xy() - house.position_xy());
        assert!(
            local.x.abs() < 10.0 && local.y.abs() < 10.0,
            "seed {seed}: victim outside the house"
        );
        let nu = v.visible_fraction.unwrap();
        assert!((0.30..=0.55).contains(&nu), "{nu}");
        // The occluding ring stands as tall as the hidden share of the victim.
        let ring = s
            .entities
            .iter()
            .find(|e| e.label == "rubble" && e.position_xy().distance(v.position_xy()) < 0.01)
            .unwrap();
        assert!((ring.height_m() - (1.0 - nu) * 1.7).abs() < 1e-3);
    }
}

#[test]
fn warehouse_has_three_to_five_victims_two_or_three_in_bays() {
    for seed in 0..10 {
        let s = Scene::generate(Tier::Warehouse, seed).unwrap();
        let w = s.entities.iter().find(|e| e.label == "warehouse").unwrap();
        assert_eq!((w.size_m.x, w.size_m.y), (40.0, 24.0));
        let n = s.truth.target_ids.len();
        assert!((3..=5).contains(&n), "seed {seed}: {n} victims");
        let inside = s
            .targets()
            .filter(|t| {
                let l = Vec2::from_angle(-w.yaw_rad).rotate(t.position_xy() - w.position_xy());
                l.x.abs() < 20.0 && l.y.abs() < 12.0
            })
            .count();
        assert!((2..=3).contains(&inside), "seed {seed}: {inside} inside");
        assert!(
            (1..=2).contains(&(n - inside)),
            "seed {seed}: {} outside",
            n - inside
        );
        let labels: Vec<&str> = s.truth.entries.iter().map(|e| e.label.as_str()).collect();
        assert_eq!(labels, ["crack", "collapsed corner", "blocked door"]);
        assert!(s.mission.contains(&n.to_string()));
    }
}

#[test]
fn hiker_is_four_metres_off_the_trail_end_under_a_dense_canopy() {
    for seed in 0..6 {
        let s = Scene::generate(Tier::Hiker, seed).unwrap();
        let density = stems_per_ha(&s);
        assert!(
            (330.0..=500.0).contains(&density),
            "seed {seed}: {density} stems/ha"
        );
        let trail = s.entities.iter().find(|e| e.label == "trail").unwrap();
        let last = trail.parts.last().unwrap().centre_m.truncate();
        let person = s.primary_target().unwrap().position_xy();
        let d = person.distance(last);
        assert!(
            (2.5..=6.5).contains(&d),
            "seed {seed}: {d} m from the trail's last stretch"
        );
        for crumb in ["backpack", "notebook"] {
            let e = s.entities.iter().find(|e| e.label == crumb).unwrap();
            assert_eq!(e.kind, EntityKind::Cue);
        }
        // No stem stands on the trail.
        for tree in s.entities.iter().filter(|e| e.label == "tree") {
            for part in &trail.parts {
                assert!(tree.position_xy().distance(part.centre_m.truncate()) > 0.9);
            }
        }
    }
}

#[test]
fn farm_cue_names_the_victims_building() {
    let mut places = std::collections::BTreeSet::new();
    let mut cues = std::collections::BTreeSet::new();
    for seed in 0..30 {
        let s = Scene::generate(Tier::Farm, seed).unwrap();
        let cue = s.truth.cue.as_ref().unwrap();
        let building = s.entity(cue.building_id).unwrap();
        let victim = s.primary_target().unwrap();
        assert!(["farmhouse", "barn", "shed"].contains(&building.label.as_str()));
        assert!(
            victim.position_xy().distance(building.position_xy()) < 8.0,
            "seed {seed}"
        );
        let cue_entity = s.entity(cue.cue_id).unwrap();
        assert_eq!(cue_entity.kind, EntityKind::Cue);
        assert!(
            cue_entity.position_xy().distance(building.position_xy()) < 12.0
                || cue.label == "open door"
        );
        places.insert(building.label.clone());
        cues.insert(cue.label.clone());
        for name in ["farmhouse", "barn", "shed"] {
            assert_eq!(s.entities.iter().filter(|e| e.label == name).count(), 1);
        }
    }
    assert_eq!(places.len(), 3, "{places:?}");
    assert_eq!(cues.len(), 3, "{cues:?}");
}

#[test]
fn maps_render_for_every_tier() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("maps");
    std::fs::create_dir_all(&dir).unwrap();
    for tier in Tier::ALL {
        let s = Scene::generate(tier, 3).unwrap();
        let png = map::render(&s).unwrap().to_png().unwrap();
        assert!(png.len() > 10_000);
        std::fs::write(dir.join(format!("{tier}.png")), png).unwrap();
    }
}

#[test]
fn scenes_round_trip_through_json_and_toml() {
    for tier in Tier::ALL {
        let s = Scene::generate(tier, 2).unwrap();
        let json = s.to_json().unwrap();
        let back = Scene::from_json(&json, std::path::Path::new("x.json")).unwrap();
        assert_eq!(back, s);
        let toml = s.to_toml().unwrap();
        let back = Scene::from_toml(&toml, std::path::Path::new("x.toml")).unwrap();
        assert_eq!(back.to_json().unwrap(), json);
    }
}
