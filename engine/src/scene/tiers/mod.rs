//! One generator per tier, and what they share: the disk, terrain, spawn rule, clutter,
//! trees and occluded victims.

mod disaster;
mod farm;
mod forest;
mod hiker;
mod standard;
mod warehouse;

use glam::{Quat, Vec2, Vec3};

use super::build::{Builder, Frame, FOUNDATION_SINK_M};
use super::objects::{self, place, Template};
use super::preset::{check_count, check_range, Preset};
use super::{EntityKind, Material, Part, Scene, SearchDisk, Spawn, Terrain, Tier};
use crate::error::Result;
use crate::rng::Rng;

/// Generates the scene of `preset.tier` for `seed`.
pub(crate) fn generate(preset: &Preset, seed: u64) -> Result<Scene> {
    match preset.tier {
        Tier::Standard => standard::generate(preset, seed),
        Tier::Forest => forest::generate(preset, seed),
        Tier::Disaster => disaster::generate(preset, seed),
        Tier::Warehouse => warehouse::generate(preset, seed),
        Tier::Hiker => hiker::generate(preset, seed),
        Tier::Farm => farm::generate(preset, seed),
    }
}

/// A builder with the preset's disk and terrain for `seed`.
fn start(preset: &Preset, seed: u64) -> Builder {
    let mut rng = Rng::new(seed, &format!("scene/{}", preset.tier));
    let mut terrain_rng = rng.fork("terrain");
    let half = preset.search_radius_m + preset.terrain.margin_m.max(5.0);
    let terrain = Terrain::random(
        &mut terrain_rng,
        half,
        preset.terrain.amplitude_m,
        preset.terrain.wavelength_m,
        preset.terrain.waves,
    );
    let disk = SearchDisk {
        centre_m: Vec2::ZERO,
        radius_m: preset.search_radius_m,
    };
    Builder::new(rng, terrain, disk)
}

/// Chooses the team's spawn: inside the disk at the preset's radius fraction, clear of
/// objects, and at least the preset's distance from `target`.
fn choose_spawn(b: &mut Builder, preset: &Preset, target: Vec2) -> Spawn {
    let r_s = b.disk.radius_m;
    let [lo, hi] = preset.spawn.radius_frac;
    let mut best: Option<(f32, Vec2)> = None;
    for _ in 0..600 {
        let a = b.rng.angle();
        let r = r_s * b.rng.range(lo, hi);
        let p = b.disk.centre_m + Vec2::new(a.cos(), a.sin()) * r;
        if !b.is_free(p, 2.5) {
            continue;
        }
        let d = p.distance(target);
        if d >= preset.spawn.min_target_distance_m {
            best = Some((d, p));
            break;
        }
        if best.is_none_or(|(bd, _)| d > bd) {
            best = Some((d, p));
        }
    }
    let ugv = best.map_or(b.disk.centre_m + Vec2::new(r_s * hi, 0.0), |(_, p)| p);
    let to_centre = b.disk.centre_m - ugv;
    let heading = to_centre.y.atan2(to_centre.x);
    let side = Vec2::new(-heading.sin(), heading.cos());
    let uav = ugv + side * 1.5;
    b.occupy(ugv, 3.0);
    Spawn {
        ugv_m: ugv,
        uav_m: uav,
        heading_rad: heading,
    }
}

/// The template of a clutter or prop label.
fn template(label: &str) -> Option<Template> {
    Some(match label {
        "person" => objects::person,
        "mannequin" => objects::mannequin,
        "statue" => objects::statue,
        "scarecrow" => objects::scarecrow,
        "signpost" => objects::signpost,
        "traffic cone" => objects::traffic_cone,
        "barrel" => objects::barrel,
        "bench" => objects::bench,
        "picnic table" => objects::picnic_table,
        "log" => objects::log,
        "stump" => objects::stump,
        "crate" => objects::crate_box,
        "pallet" => objects::pallet,
        "rock" => objects::rock,
        "woodpile" => objects::woodpile,
        "hay bale" => objects::hay_bale,
        "backpack" => objects::backpack,
        "notebook" => objects::notebook,
        "car" => objects::car,
        "van" => objects::van,
        "truck" => objects::truck,
        "tractor" => objects::tractor,
        "shipping container" => objects::shipping_container,
        "church" => objects::church,
        "house" => objects::house,
        "hut" => objects::hut,
        "shed" => objects::shed,
        "silo" => objects::silo,
        "water tower" => objects::water_tower,
        _ => return None,
    })
}

/// Footprint radius used to keep a label's placements apart.
fn clearance(label: &str) -> f32 {
    match label {
        "church" => 14.0,
        "water tower" | "silo" | "house" => 7.0,
        "truck" | "shipping container" | "van" | "car" | "tractor" => 4.5,
        "hut" | "shed" => 3.5,
        "picnic table" | "log" | "woodpile" | "bench" => 2.0,
        _ => 1.2,
    }
}

/// Scatters `count` objects drawn from `labels` in the disk (out to `frac` of R_s).
fn scatter(b: &mut Builder, labels: &[&str], count: usize, kind: EntityKind, frac: f32) {
    for _ in 0..count {
        let Some(label) = b.rng.pick(labels).copied() else {
            return;
        };
        let Some(t) = template(label) else {
            continue;
        };
        let c = clearance(label);
        if let Some(p) = b.free_spot_in_disk(frac, c) {
            let yaw = b.rng.angle();
            place(b, label, kind, p, yaw, c, t);
        }
    }
}

/// A count drawn from an inclusive `[lo, hi]` range.
fn count(b: &mut Builder, r: [usize; 2]) -> usize {
    b.rng.range_usize(r[0], r[1])
}

/// A conifer stand over the disk (plus `margin_m`) at `stems_per_ha`, keeping clear of
/// earlier placements and of `keep_clear` (a predicate on planar points).
#[allow(clippy::too_many_arguments)]
fn conifer_stand(
    b: &mut Builder,
    stems_per_ha: f32,
    margin_m: f32,
    canopy_top_m: [f32; 2],
    stem_radius_m: [f32; 2],
    crown_radius_m: [f32; 2],
    keep_clear: &dyn Fn(Vec2) -> bool,
) -> usize {
    let radius = b.disk.radius_m + margin_m;
    let area_ha = std::f32::consts::PI * radius * radius / 10_000.0;
    let target = (stems_per_ha * area_ha).round() as usize;
    let mut placed = 0;
    let mut attempts = 0;
    while placed < target && attempts < target * 8 {
        attempts += 1;
        let p = b.disk.centre_m + b.rng.in_disk(radius);
        if keep_clear(p) || !b.is_free(p, 0.9) {
            continue;
        }
        let h = b.rng.range(canopy_top_m[0], canopy_top_m[1]);
        let stem = b.rng.range(stem_radius_m[0], stem_radius_m[1]);
        let crown = b.rng.range(crown_radius_m[0], crown_radius_m[1]);
        let yaw = b.rng.angle();
        let frame = b.frame(p, yaw);
        let (size, parts) = objects::conifer(&frame, h, stem, crown);
        b.occupy(p, stem + 0.3);
        b.add("tree", EntityKind::Vegetation, &frame, size, None, parts);
        placed += 1;
    }
    placed
}

/// A broadleaf tree at `p`.
fn broadleaf_tree(b: &mut Builder, p: Vec2, height: [f32; 2]) {
    let h = b.rng.range(height[0], height[1]);
    let stem = b.rng.range(0.15, 0.3);
    let yaw = b.rng.angle();
    let frame = b.frame(p, yaw);
    let (size, parts) = objects::broadleaf(&frame, h, stem);
    b.occupy(p, stem + 0.4);
    b.add("tree", EntityKind::Vegetation, &frame, size, None, parts);
}

/// A standing victim at `p` whose lower `1 - nu` of the height is hidden by a closed ring
/// of rubble slabs; returns the victim's id (the ring is its own "rubble" entity).
fn occluded_victim(b: &mut Builder, p: Vec2, nu: f32, label: &str) -> u32 {
    let yaw = b.rng.angle();
    let frame = b.frame(p, yaw);
    let (size, parts) = objects::person(&frame);
    let id = b.add(label, EntityKind::Target, &frame, size, Some(nu), parts);
    let hidden = (1.0 - nu) * size.z;
    if hidden > 0.05 {
        let ring = occluding_ring(b, &frame, hidden);
        b.add(
            "rubble",
            EntityKind::Structure,
            &frame,
            Vec3::new(2.6, 2.6, hidden),
            None,
            ring,
        );
    }
    b.occupy(p, 1.6);
    id
}

/// Slabs standing in a closed ring around a frame's origin, `height` tall.
fn occluding_ring(b: &mut Builder, f: &Frame, height: f32) -> Vec<Part> {
    let n = 8;
    let radius = 0.62;
    let mut parts = Vec::with_capacity(n);
    for k in 0..n {
        let a = k as f32 / n as f32 * std::f32::consts::TAU + b.rng.range(-0.05, 0.05);
        let centre = Vec2::new(a.cos(), a.sin()) * radius;
        let half = Vec3::new(0.12, 0.36, 0.5 * (height + FOUNDATION_SINK_M));
        let rot = Quat::from_rotation_z(a) * Quat::from_rotation_y(b.rng.range(-0.08, 0.08));
        let material = if k % 2 == 0 {
            Material::Rubble
        } else {
            Material::Concrete
        };
        parts.push(f.cuboid_rot(
            Vec3::new(centre.x, centre.y, 0.5 * (height - FOUNDATION_SINK_M)),
            half,
            rot,
            material,
        ));
    }
    parts
}

/// Validates the ranges every tier shares, naming the preset file.
fn check(preset: &Preset, field: &str, r: [f32; 2], min: f32, max: f32) -> Result<()> {
    check_range(
        &preset.source.display().to_string(),
        &format!("params.{field}"),
        r,
        min,
        max,
    )
}

/// Validates an integer range.
fn check_n(preset: &Preset, field: &str, r: [usize; 2], max: usize) -> Result<()> {
    check_count(
        &preset.source.display().to_string(),
        &format!("params.{field}"),
        r,
        max,
    )
}
