//! Hiker tier: a person 4 m off a trail end under a dense canopy (380-480 stems/ha), with
//! breadcrumbs (a backpack, a notebook) on the ground.

use glam::{Vec2, Vec3};
use serde::Deserialize;

use super::{
    check, check_n, choose_spawn, place_random_yaw, place_target, scatter_some, start, Canopy,
};
use crate::error::Result;
use crate::scene::build::Builder;
use crate::scene::objects;
use crate::scene::{EntityKind, GroundTruth, Material, Preset, Scene, Tier};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    #[serde(flatten)]
    canopy: Canopy,
    trail_length_m: [f32; 2],
    trail_width_m: f32,
    /// Distance of the person from the trail's end, metres.
    off_trail_m: f32,
    props: [usize; 2],
}

/// Distance from `p` to the polyline `points`.
fn distance_to_polyline(points: &[Vec2], p: Vec2) -> f32 {
    points
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(1e-6)).clamp(0.0, 1.0);
            p.distance(a + ab * t)
        })
        .fold(f32::INFINITY, f32::min)
}

/// The trail's points: from near the disk's edge, wandering inward in 3 m steps for a
/// drawn length; and that length, metres.
fn walk_trail(b: &mut Builder, p: &Params) -> (Vec<Vec2>, f32) {
    let r_s = b.disk.radius_m;
    let bearing = b.rng.angle();
    let mut points = vec![Vec2::from_angle(bearing) * (0.92 * r_s)];
    let mut heading = bearing + std::f32::consts::PI + b.rng.range(-0.5, 0.5);
    let length = b.rng.range(p.trail_length_m[0], p.trail_length_m[1]);
    let mut walked = 0.0;
    while walked < length {
        heading += b.rng.range(-0.35, 0.35);
        let last = *points.last().unwrap_or(&Vec2::ZERO);
        let mut next = last + Vec2::from_angle(heading) * 3.0;
        if next.length() > 0.85 * r_s {
            heading = (-last).to_angle() + b.rng.range(-0.3, 0.3);
            next = last + Vec2::from_angle(heading) * 3.0;
        }
        points.push(next);
        walked += 3.0;
    }
    (points, length)
}

/// The trail on the ground: a dirt strip per step, not solid.
fn lay_trail(b: &mut Builder, p: &Params, points: &[Vec2], length: f32) {
    let trail_frame = b.frame(points[0], 0.0);
    let trail_parts = points
        .windows(2)
        .map(|w| {
            let mid = 0.5 * (w[0] + w[1]);
            let d = w[1] - w[0];
            let f = b.frame(mid, d.to_angle());
            let mut part = f.cuboid(
                Vec3::new(0.0, 0.0, 0.015),
                Vec3::new(0.5 * d.length() + 0.3, 0.5 * p.trail_width_m, 0.015),
                Material::Dirt,
            );
            part.solid = false;
            part
        })
        .collect();
    b.add(
        "trail",
        EntityKind::Cue,
        &trail_frame,
        Vec3::new(length, p.trail_width_m, 0.03),
        None,
        trail_parts,
    );
}

/// Breadcrumbs back along the trail (whose last step runs along `dir`): the backpack
/// near its end, the notebook further.
fn breadcrumbs(b: &mut Builder, points: &[Vec2], dir: Vec2) {
    let along = |k_from_end: usize| points[points.len().saturating_sub(1 + k_from_end)];
    let backpack_at = along(b.rng.range_usize(2, 4)) + dir.perp() * b.rng.range(-0.8, 0.8);
    let cue = EntityKind::Cue;
    place_random_yaw(b, "backpack", cue, backpack_at, 0.6, objects::backpack);
    let notebook_at = along(b.rng.range_usize(5, 8)) + dir.perp() * b.rng.range(-0.8, 0.8);
    place_random_yaw(b, "notebook", cue, notebook_at, 0.5, objects::notebook);
}

pub(super) fn generate(preset: &Preset, seed: u64) -> Result<Scene> {
    let p: Params = preset.tier_params()?;
    p.canopy.check(preset)?;
    check(preset, "trail_length_m", p.trail_length_m, 5.0, 500.0)?;
    check_n(preset, "props", p.props, 200)?;
    let mut b = start(preset, seed);

    let (points, length) = walk_trail(&mut b, &p);
    let end = *points.last().unwrap_or(&Vec2::ZERO);
    let dir = (end - points[points.len().saturating_sub(2)]).normalize_or(Vec2::X);
    let side = if b.rng.chance(0.5) { 1.0 } else { -1.0 };
    let person_at = end + dir.perp() * (side * p.off_trail_m) + dir * b.rng.range(-1.0, 1.0);
    lay_trail(&mut b, &p, &points, length);

    let person = place_target(&mut b, "person", person_at, 1.5, objects::person);
    breadcrumbs(&mut b, &points, dir);

    let spawn = choose_spawn(&mut b, preset, person_at);
    let props = ["log", "stump", "rock"];
    scatter_some(&mut b, &props, p.props, EntityKind::Prop, 1.0);

    let corridor = 0.5 * p.trail_width_m + 0.8;
    let (density, stems) = p
        .canopy
        .plant(&mut b, &|q| distance_to_polyline(&points, q) < corridor);
    let truth = GroundTruth {
        target_ids: vec![person],
        primary_id: person,
        description: format!(
            "a hiker {:.0} m off the end of a {length:.0} m trail under {density:.0} stems/ha ({stems} stems)",
            p.off_trail_m
        ),
        cue: None,
        entries: Vec::new(),
    };
    let mission =
        "Find the hiker lost in the dense forest. Their trail, a backpack or a notebook may lead to them."
            .to_string();
    Ok(b.finish(Tier::Hiker, seed, mission, spawn, truth))
}
