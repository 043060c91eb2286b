//! Disaster (USAR) tier: a person inside a small 20x20 m collapsed house, 30-55% visible.

use glam::{Quat, Vec2, Vec3};
use serde::Deserialize;

use super::{
    check, check_n, choose_spawn, count, occluded_victim, outside_rubble, scatter_some,
    scattered_trees, start,
};
use crate::error::Result;
use crate::scene::build::{slab, wall, Builder, Frame, Opening};
use crate::scene::objects::rubble_pile;
use crate::scene::{EntityKind, Entry, GroundTruth, Material, Part, Preset, Scene, Tier};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    house_size_m: f32,
    wall_height_m: [f32; 2],
    visible_fraction: [f32; 2],
    /// The house centre lies within this fraction of R_s from the disk centre.
    house_offset_frac: f32,
    /// Chance that the brief states the visible fraction explicitly.
    explicit_visibility_chance: f32,
    inside_rubble: [usize; 2],
    outside_rubble: [usize; 2],
    vehicles: [usize; 2],
    trees: [usize; 2],
    clutter: [usize; 2],
}

/// What became of one 5 m stretch of the perimeter wall.
#[derive(Clone, Copy, PartialEq)]
enum Stretch {
    Standing,
    Broken,
    Breach,
    Door,
}

/// The collapsed house's walls and fallen roof slabs, in `f`; `victim_quadrant` keeps the
/// victim's room free of fallen slabs.
fn collapsed_house(
    b: &mut Builder,
    f: &Frame,
    size: f32,
    height: f32,
    victim_quadrant: (f32, f32),
) -> (Vec<Part>, Vec<Entry>) {
    let (mut parts, entries) = perimeter(b, f, size, height);
    parts.extend(partitions(b, f, 0.5 * size, height));
    fallen_roof(b, f, 0.5 * size, height, victim_quadrant, &mut parts);
    (parts, entries)
}

/// The perimeter wall in 5 m stretches, standing, broken or breached, one with the door
/// and one surely breached: its parts and its ways in.
fn perimeter(b: &mut Builder, f: &Frame, size: f32, height: f32) -> (Vec<Part>, Vec<Entry>) {
    let h = 0.5 * size;
    let corners = [
        Vec2::new(h, -h),
        Vec2::new(h, h),
        Vec2::new(-h, h),
        Vec2::new(-h, -h),
    ];
    let stretches_per_side = 4;
    let stretch_len = size / stretches_per_side as f32;
    let door_side = b.rng.range_usize(0, 3);
    let door_index = b.rng.range_usize(1, stretches_per_side - 2);
    let breach_side = (door_side + b.rng.range_usize(1, 3)) % 4;
    let breach_index = b.rng.range_usize(0, stretches_per_side - 1);
    let mut parts = Vec::new();
    let mut entries = Vec::new();
    for side in 0..4 {
        let a = corners[side];
        let c = corners[(side + 1) % 4];
        let dir = (c - a) / size;
        for k in 0..stretches_per_side {
            let state = if side == door_side && k == door_index {
                Stretch::Door
            } else if side == breach_side && k == breach_index {
                Stretch::Breach
            } else {
                let roll = b.rng.unit();
                if roll < 0.08 {
                    Stretch::Breach
                } else if roll < 0.45 {
                    Stretch::Broken
                } else {
                    Stretch::Standing
                }
            };
            let from = a + dir * (k as f32 * stretch_len - 0.2);
            let to = a + dir * ((k + 1) as f32 * stretch_len + 0.2);
            let wall_h = match state {
                Stretch::Broken => height * b.rng.range(0.3, 0.75),
                _ => height * b.rng.range(0.9, 1.0),
            };
            let openings = match state {
                Stretch::Door => vec![Opening::door(0.5 * stretch_len + 0.2, 1.3, 2.1)],
                _ => Vec::new(),
            };
            let mouth = f.point((a + dir * ((k as f32 + 0.5) * stretch_len)).extend(0.0));
            match state {
                Stretch::Door => entries.push(Entry::new("door", mouth.truncate())),
                Stretch::Breach => entries.push(Entry::new("breach", mouth.truncate())),
                _ => {}
            }
            if state != Stretch::Breach {
                parts.extend(wall(f, from, to, wall_h, 0.35, &openings, Material::Brick));
            }
        }
    }
    (parts, entries)
}

/// Interior partitions with doorways, in a house of half side `h`: one across the house,
/// one half-wall.
fn partitions(b: &mut Builder, f: &Frame, h: f32, height: f32) -> Vec<Part> {
    let part_h = height * b.rng.range(0.6, 1.0);
    let d1 = b.rng.range(2.0, 7.0);
    let d2 = b.rng.range(13.0, 18.0);
    let mut parts = wall(
        f,
        Vec2::new(-h, 0.0),
        Vec2::new(h, 0.0),
        part_h,
        0.25,
        &[Opening::door(d1, 1.3, 2.0), Opening::door(d2, 1.3, 2.0)],
        Material::Brick,
    );
    let x = b.rng.range(-3.0, 3.0);
    parts.extend(wall(
        f,
        Vec2::new(x, 0.0),
        Vec2::new(x, h),
        part_h,
        0.25,
        &[Opening::door(b.rng.range(2.0, 8.0), 1.3, 2.0)],
        Material::Brick,
    ));
    parts
}

/// Fallen roof slabs, in a house of half side `h`, lean from a wall top to the floor,
/// away from the victim's room; the victim's room keeps part of its roof.
fn fallen_roof(
    b: &mut Builder,
    f: &Frame,
    h: f32,
    height: f32,
    victim_quadrant: (f32, f32),
    parts: &mut Vec<Part>,
) {
    for (sx, sy) in [(1.0_f32, 1.0_f32), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
        let centre = Vec2::new(sx * 0.5 * h, sy * 0.5 * h);
        if (sx, sy) == victim_quadrant {
            if b.rng.chance(0.6) {
                let lo = Vec2::new(sx.min(0.0) * h, sy.min(0.0) * h);
                let hi = Vec2::new(sx.max(0.0) * h, sy.max(0.0) * h);
                let shrink = (hi - lo) * 0.2;
                let (lo, hi) = if sx > 0.0 {
                    (lo + Vec2::new(shrink.x, 0.0), hi)
                } else {
                    (lo, hi - Vec2::new(shrink.x, 0.0))
                };
                parts.push(slab(f, lo, hi, height - 0.15, 0.25, Material::Concrete));
            }
            continue;
        }
        if !b.rng.chance(0.8) {
            continue;
        }
        let len = b.rng.range(5.0, 7.5);
        let tilt = ((height - 0.4) / len).clamp(-0.95, 0.95).asin();
        let yaw = b.rng.angle();
        let rot = Quat::from_rotation_z(yaw) * Quat::from_rotation_y(-tilt);
        let mid_z = 0.5 * (height - 0.4) + 0.2;
        parts.push(f.cuboid_rot(
            centre.extend(mid_z),
            Vec3::new(0.5 * len, b.rng.range(2.0, 3.2), 0.14),
            rot,
            Material::Concrete,
        ));
    }
}

/// Rubble piles inside the house of half side `half` standing in `frame`, as many as
/// drawn from the inclusive range `piles` (a pile on a taken spot is left out).
fn inside_rubble(b: &mut Builder, piles: [usize; 2], frame: &Frame, half: f32) {
    let (house_at, yaw) = (frame.origin.truncate(), frame.yaw);
    for _ in 0..count(b, piles) {
        let q = Vec2::new(
            b.rng.range(-half + 1.5, half - 1.5),
            b.rng.range(-half + 1.5, half - 1.5),
        );
        let at = house_at + Vec2::from_angle(yaw).rotate(q);
        if b.is_free(at, 1.5) {
            let r = b.rng.range(1.0, 2.0);
            let n = b.rng.range_usize(8, 16);
            rubble_pile(b, at, r, 1.2, n);
        }
    }
}

/// The mission brief: by chance it states the victim's visible fraction `nu`, rounded
/// to 5%.
fn brief(b: &mut Builder, p: &Params, nu: f32) -> String {
    if b.rng.chance(p.explicit_visibility_chance) {
        let pct = ((nu * 100.0 / 5.0).round() * 5.0) as u32;
        format!("A person is trapped inside the collapsed house, about {pct}% visible under the rubble. Find them.")
    } else {
        "Find the person trapped in the collapsed house.".to_string()
    }
}

pub(super) fn generate(preset: &Preset, seed: u64) -> Result<Scene> {
    let p: Params = preset.tier_params()?;
    check(preset, "wall_height_m", p.wall_height_m, 1.0, 6.0)?;
    check(preset, "visible_fraction", p.visible_fraction, 0.05, 1.0)?;
    for (name, r) in [
        ("inside_rubble", p.inside_rubble),
        ("outside_rubble", p.outside_rubble),
        ("vehicles", p.vehicles),
        ("trees", p.trees),
        ("clutter", p.clutter),
    ] {
        check_n(preset, name, r, 100)?;
    }
    let mut b = start(preset, seed);
    let size = p.house_size_m.clamp(8.0, 40.0);
    let half = 0.5 * size;

    let house_at = b
        .free_spot_in_disk(p.house_offset_frac.clamp(0.0, 0.9), 0.75 * size)
        .unwrap_or_default();
    let yaw = b.rng.angle();
    let frame = b.frame_low(house_at, yaw, half);
    let quadrant = (
        if b.rng.chance(0.5) { 1.0 } else { -1.0 },
        if b.rng.chance(0.5) { 1.0 } else { -1.0 },
    );
    let height = b.rng.range(p.wall_height_m[0], p.wall_height_m[1]);
    let (house_parts, entries) = collapsed_house(&mut b, &frame, size, height, quadrant);
    let house_id = b.add(
        "collapsed house",
        EntityKind::Structure,
        &frame,
        Vec3::new(size, size, height),
        None,
        house_parts,
    );

    // The victim stands in its room, clear of the walls; rubble hides its lower part.
    let local = Vec2::new(
        quadrant.0 * b.rng.range(2.5, half - 2.5),
        quadrant.1 * b.rng.range(2.5, half - 2.5),
    );
    let victim_at = house_at + Vec2::from_angle(yaw).rotate(local);
    let nu = b.rng.range(p.visible_fraction[0], p.visible_fraction[1]);
    let victim = occluded_victim(&mut b, victim_at, nu, "person");
    b.occupy(victim_at, 2.5);

    inside_rubble(&mut b, p.inside_rubble, &frame, half);
    b.occupy(house_at, 0.75 * size);
    let spawn = choose_spawn(&mut b, preset, victim_at);

    outside_rubble(&mut b, p.outside_rubble);
    scatter_some(&mut b, &["car", "van"], p.vehicles, EntityKind::Prop, 0.95);
    let clutter = ["mannequin", "signpost", "barrel", "traffic cone"];
    scatter_some(&mut b, &clutter, p.clutter, EntityKind::Clutter, 0.95);
    scattered_trees(&mut b, p.trees, 1.5, [6.0, 12.0]);

    let mission = brief(&mut b, &p, nu);
    let truth = GroundTruth {
        target_ids: vec![victim],
        primary_id: victim,
        description: format!(
            "a person {:.0}% visible inside the collapsed house (entity {house_id})",
            nu * 100.0
        ),
        cue: None,
        entries,
    };
    Ok(b.finish(Tier::Disaster, seed, mission, spawn, truth))
}
