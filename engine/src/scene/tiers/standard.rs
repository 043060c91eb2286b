//! Standard tier: a church, truck, person or bench on open ground with groves and depots.

use glam::Vec2;
use serde::Deserialize;

use super::{
    broadleaf_tree, check, check_n, choose_spawn, clearance, count, place_target, scatter_some,
    start, template,
};
use crate::error::{EngineError, Result};
use crate::scene::build::Builder;
use crate::scene::objects::{place, Template};
use crate::scene::{EntityKind, GroundTruth, Preset, Scene, Tier};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Goal classes drawn per seed.
    targets: Vec<String>,
    groves: [usize; 2],
    trees_per_grove: [usize; 2],
    grove_radius_m: [f32; 2],
    tree_height_m: [f32; 2],
    depots: [usize; 2],
    houses: [usize; 2],
    clutter: [usize; 2],
    rocks: [usize; 2],
}

/// Objects a permissive detector confuses with each goal class.
fn confusers(target: &str) -> &'static [&'static str] {
    match target {
        "church" => &["house", "silo", "water tower"],
        "truck" => &["car", "van", "shipping container", "tractor"],
        "person" => &["mannequin", "statue", "scarecrow", "signpost"],
        _ => &["picnic table", "log", "crate", "pallet"],
    }
}

fn mission(target: &str) -> String {
    match target {
        "church" => "Find the church.".to_string(),
        "truck" => "Find the truck parked somewhere in the area.".to_string(),
        "person" => "Find the person standing somewhere in the open field.".to_string(),
        other => format!("Find the {other}."),
    }
}

/// The goal class drawn for this seed and its template; an error naming the preset when
/// it lists none, or one with no template.
fn draw_goal_class(b: &mut Builder, p: &Params, preset: &Preset) -> Result<(String, Template)> {
    let Some(target) = b.rng.pick(&p.targets).cloned() else {
        return Err(EngineError::invalid(
            preset.source.display().to_string(),
            "params.targets",
            "[]",
            "needs at least one goal class",
        ));
    };
    let t = template(&target).ok_or_else(|| {
        EngineError::invalid(
            preset.source.display().to_string(),
            "params.targets",
            &target,
            "no template for this class (church, truck, person, bench)",
        )
    })?;
    Ok((target, t))
}

/// Depots: rows of two to five containers, crates, pallets or barrels.
fn depots(b: &mut Builder, p: &Params) {
    for _ in 0..count(b, p.depots) {
        let Some(centre) = b.free_spot_in_disk(0.9, 8.0) else {
            break;
        };
        let n = b.rng.range_usize(2, 5);
        let depot_yaw = b.rng.angle();
        for k in 0..n {
            let label = *b
                .rng
                .pick(&["shipping container", "crate", "pallet", "barrel"])
                .unwrap_or(&"crate");
            let Some(t) = template(label) else { continue };
            let offset = Vec2::from_angle(depot_yaw).rotate(Vec2::new(0.0, (k as f32 - 1.5) * 3.2));
            let pos = centre + offset;
            if b.is_free(pos, 1.0) {
                place(b, label, EntityKind::Prop, pos, depot_yaw, 1.4, t);
            }
        }
        b.occupy(centre, 7.0);
    }
}

/// Groves of broadleaf trees, each a disc of drawn radius.
fn groves(b: &mut Builder, p: &Params) {
    for _ in 0..count(b, p.groves) {
        let r = b.rng.range(p.grove_radius_m[0], p.grove_radius_m[1]);
        let Some(centre) = b.free_spot_in_disk(1.0, 2.0) else {
            break;
        };
        for _ in 0..count(b, p.trees_per_grove) {
            let q = centre + b.rng.in_disk(r);
            if b.disk.contains(q) && b.is_free(q, 1.5) {
                broadleaf_tree(b, q, p.tree_height_m);
            }
        }
    }
}

pub(super) fn generate(preset: &Preset, seed: u64) -> Result<Scene> {
    let p: Params = preset.tier_params()?;
    check(preset, "grove_radius_m", p.grove_radius_m, 1.0, 50.0)?;
    check(preset, "tree_height_m", p.tree_height_m, 2.0, 40.0)?;
    for (name, r) in [
        ("groves", p.groves),
        ("trees_per_grove", p.trees_per_grove),
        ("depots", p.depots),
        ("houses", p.houses),
        ("clutter", p.clutter),
        ("rocks", p.rocks),
    ] {
        check_n(preset, name, r, 200)?;
    }
    let mut b = start(preset, seed);

    let (target, t) = draw_goal_class(&mut b, &p, preset)?;
    let c = clearance(&target);
    let spot = b.free_spot_in_disk(0.8, c).unwrap_or(Vec2::ZERO);
    let target_id = place_target(&mut b, &target, spot, c, t);
    let spawn = choose_spawn(&mut b, preset, spot);

    scatter_some(&mut b, &["house"], p.houses, EntityKind::Prop, 0.9);
    depots(&mut b, &p);
    groves(&mut b, &p);
    let clutter = confusers(&target);
    scatter_some(&mut b, clutter, p.clutter, EntityKind::Clutter, 0.95);
    scatter_some(&mut b, &["rock"], p.rocks, EntityKind::Prop, 1.0);

    let truth = GroundTruth {
        target_ids: vec![target_id],
        primary_id: target_id,
        description: format!("a {target} on open ground"),
        cue: None,
        entries: Vec::new(),
    };
    Ok(b.finish(Tier::Standard, seed, mission(&target), spawn, truth))
}
