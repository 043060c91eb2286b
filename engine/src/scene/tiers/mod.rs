//! One generator per tier, and what they share: the disk, terrain, spawn rule, clutter,
//! trees and occluded victims.

mod disaster;
mod farm;
mod forest;
mod hiker;
mod standard;
mod warehouse;

use glam::{Quat, Vec2, Vec3};
use serde::Deserialize;

use super::build::{Builder, Frame, FOUNDATION_SINK_M};
use super::objects::{self, place, rubble_pile, Template};
use super::preset::{check_count, check_range, Preset};
use super::{EntityKind, Material, Part, Scene, SearchDisk, Spawn, Terrain, Tier};
use crate::error::{EngineError, Result};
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
            place_random_yaw(b, label, kind, p, c, t);
        }
    }
}

/// [`scatter`]s a count of objects drawn from the inclusive range `r`.
fn scatter_some(b: &mut Builder, labels: &[&str], r: [usize; 2], kind: EntityKind, frac: f32) {
    let n = count(b, r);
    scatter(b, labels, n, kind, frac);
}

/// A count drawn from an inclusive `[lo, hi]` range.
fn count(b: &mut Builder, r: [usize; 2]) -> usize {
    b.rng.range_usize(r[0], r[1])
}

/// [`place`]s an object at `p` under a random heading; returns its id.
fn place_random_yaw(
    b: &mut Builder,
    label: &str,
    kind: EntityKind,
    p: Vec2,
    clearance: f32,
    template: Template,
) -> u32 {
    let yaw = b.rng.angle();
    place(b, label, kind, p, yaw, clearance, template)
}

/// A target in the open: placed at `p` under a random heading, fully visible; returns
/// its id.
fn place_target(b: &mut Builder, label: &str, p: Vec2, clearance: f32, template: Template) -> u32 {
    let id = place_random_yaw(b, label, EntityKind::Target, p, clearance, template);
    if let Some(e) = b.entities.last_mut() {
        e.visible_fraction = Some(1.0);
    }
    id
}

/// Piles of rubble scattered over the disk, as many as drawn from the inclusive range
/// `piles` (a pile that finds no free spot is left out).
fn outside_rubble(b: &mut Builder, piles: [usize; 2]) {
    for _ in 0..count(b, piles) {
        if let Some(at) = b.free_spot_in_disk(0.95, 3.0) {
            let radius = b.rng.range(1.5, 3.0);
            let n = b.rng.range_usize(10, 22);
            rubble_pile(b, at, radius, 1.4, n);
        }
    }
}

/// Broadleaf trees `height` tall scattered over the disk, each `clearance_m` from
/// earlier placements, as many as drawn from the inclusive range `r`.
fn scattered_trees(b: &mut Builder, r: [usize; 2], clearance_m: f32, height: [f32; 2]) {
    for _ in 0..count(b, r) {
        if let Some(at) = b.free_spot_in_disk(1.0, clearance_m) {
            broadleaf_tree(b, at, height);
        }
    }
}

/// A conifer canopy's ranges, as the forest and hiker presets give them in `[params]`.
#[derive(Debug, Deserialize)]
struct Canopy {
    /// Stem density, drawn per seed between sparse and dense, stems per hectare.
    stems_per_ha: [f32; 2],
    /// Height of the crowns' tops, metres.
    canopy_top_m: [f32; 2],
    /// Stem radius, metres.
    stem_radius_m: [f32; 2],
    /// Crown radius, metres.
    crown_radius_m: [f32; 2],
    /// How far beyond the disk the stand reaches, metres.
    margin_m: f32,
}

impl Canopy {
    /// Validates the ranges, naming the preset file.
    fn check(&self, preset: &Preset) -> Result<()> {
        check(preset, "stems_per_ha", self.stems_per_ha, 0.0, 2000.0)?;
        check(preset, "canopy_top_m", self.canopy_top_m, 5.0, 60.0)?;
        check(preset, "stem_radius_m", self.stem_radius_m, 0.05, 1.5)?;
        check(preset, "crown_radius_m", self.crown_radius_m, 0.5, 10.0)?;
        check_value(preset, "margin_m", self.margin_m, 0.0, 100.0)
    }

    /// Draws the stand's density and plants it ([`conifer_stand`]), keeping clear of
    /// `keep_clear`: the density, stems per hectare, and how many stems stand.
    fn plant(&self, b: &mut Builder, keep_clear: &dyn Fn(Vec2) -> bool) -> (f32, usize) {
        let density = b.rng.range(self.stems_per_ha[0], self.stems_per_ha[1]);
        (density, conifer_stand(b, self, density, keep_clear))
    }
}

/// A conifer stand of `canopy` over the disk (plus its margin) at `stems_per_ha`, keeping
/// clear of earlier placements and of `keep_clear` (a predicate on planar points).
fn conifer_stand(
    b: &mut Builder,
    canopy: &Canopy,
    stems_per_ha: f32,
    keep_clear: &dyn Fn(Vec2) -> bool,
) -> usize {
    let radius = b.disk.radius_m + canopy.margin_m;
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
        let h = b.rng.range(canopy.canopy_top_m[0], canopy.canopy_top_m[1]);
        let stem = b
            .rng
            .range(canopy.stem_radius_m[0], canopy.stem_radius_m[1]);
        let crown = b
            .rng
            .range(canopy.crown_radius_m[0], canopy.crown_radius_m[1]);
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

/// Validates one number of the tier's `[params]`: finite, in `[min, max]`.
fn check_value(preset: &Preset, field: &str, x: f32, min: f32, max: f32) -> Result<()> {
    if !(min..=max).contains(&x) {
        return Err(EngineError::invalid(
            preset.source.display().to_string(),
            format!("params.{field}"),
            x,
            format!("must be between {min} and {max}"),
        ));
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    const FOREST: &str = include_str!("../../../../scenes/forest.toml");

    fn generate(text: &str) -> Result<Scene> {
        let preset = Preset::parse(text, Path::new("forest.toml"))?;
        Scene::generate_with(&preset, 0)
    }

    /// The canopy's ranges sit flat in `[params]` beside the tier's own; a name neither
    /// knows, or a missing one, is still an error naming it.
    #[test]
    fn canopy_params_are_read_flat_and_checked_by_name() {
        assert!(generate(FOREST).is_ok());
        let extra = FOREST.replace("props = [6, 12]", "props = [6, 12]\nstems_per_acre = 3.0");
        let err = generate(&extra).unwrap_err().to_string();
        assert!(err.contains("unknown field `stems_per_acre`"), "{err}");
        let missing = FOREST.replace("canopy_top_m = [24.0, 30.0]\n", "");
        let err = generate(&missing).unwrap_err().to_string();
        assert!(err.contains("missing field `canopy_top_m`"), "{err}");
        let reversed = FOREST.replace("crown_radius_m = [2.2, 3.6]", "crown_radius_m = [3.6, 2.2]");
        let err = generate(&reversed).unwrap_err().to_string();
        assert!(err.contains("params.crown_radius_m"), "{err}");
    }
}
