//! Warehouse tier: 3-5 victims, 2-3 trapped in the bays of a 40x24 m collapsed warehouse
//! (front door blocked; the entries are a 1.2 m crack and a collapsed corner) and 1-2 in
//! rubble outside.

use glam::{Vec2, Vec3};
use serde::Deserialize;

use super::{
    check, check_n, check_value, choose_spawn, count, occluded_victim, outside_rubble,
    scatter_some, start,
};
use crate::error::{EngineError, Result};
use crate::scene::build::{slab, wall, Builder, Frame, Opening};
use crate::scene::objects::{box_walls, place, rubble_pile};
use crate::scene::{objects, EntityKind, Entry, GroundTruth, Material, Part, Preset, Scene, Tier};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    size_m: [f32; 2],
    wall_height_m: f32,
    victims: [usize; 2],
    victims_in_bays: [usize; 2],
    bays: usize,
    bay_depth_m: f32,
    crack_width_m: f32,
    /// Side of the square collapsed corner, metres.
    corner_m: f32,
    visible_fraction: [f32; 2],
    outside_rubble: [usize; 2],
    clutter: [usize; 2],
    vehicles: [usize; 2],
}

fn warehouse_parts(f: &Frame, p: &Params, crack_y: f32) -> Vec<Part> {
    let [length, width] = p.size_m;
    let (hx, hy) = (0.5 * length, 0.5 * width);
    let h = p.wall_height_m;
    let full = h + 1.0;
    let high_windows = |len: f32| -> Vec<Opening> {
        let mut o = Vec::new();
        let mut x = 6.0;
        while x < len - 6.0 {
            o.push(Opening::window(x, 2.0, 5.5, 6.6));
            x += 8.0;
        }
        o
    };
    let c = p.corner_m;
    let side0 = [Opening::door(crack_y, p.crack_width_m, full)];
    let mut side1 = high_windows(length - c);
    // The corner openings run past the walls' ends so no post is left standing.
    side1.push(Opening::door(length - 0.5 * c + 0.5, c + 1.0, full));
    let side2 = [Opening::door(0.5 * c - 0.5, c + 1.0, full)];
    let mut side3 = high_windows(length);
    side3.push(Opening::door(0.5 * length, 4.0, 4.5));
    let mut parts = box_walls(
        f,
        length,
        width,
        h,
        0.4,
        [&side0, &side1, &side2, &side3],
        Material::Concrete,
    );
    // The front door is blocked by fallen slabs.
    parts.push(f.cuboid(
        Vec3::new(0.0, -hy, 1.4),
        Vec3::new(2.4, 0.7, 1.7),
        Material::Concrete,
    ));
    // The roof, missing over the collapsed corner.
    parts.push(slab(
        f,
        Vec2::new(-hx + c, -hy),
        Vec2::new(hx, hy),
        h + 0.15,
        0.3,
        Material::Metal,
    ));
    parts.push(slab(
        f,
        Vec2::new(-hx, -hy),
        Vec2::new(-hx + c, hy - c),
        h + 0.15,
        0.3,
        Material::Metal,
    ));
    // Bay partitions along the back wall, open to the aisle.
    let bay_w = length / p.bays.max(1) as f32;
    for k in 1..p.bays {
        let x = -hx + k as f32 * bay_w;
        parts.extend(wall(
            f,
            Vec2::new(x, hy),
            Vec2::new(x, hy - p.bay_depth_m),
            4.0,
            0.3,
            &[],
            Material::Concrete,
        ));
    }
    parts
}

/// Checks the ranges of the warehouse's `[params]`.
fn check_params(preset: &Preset, p: &Params) -> Result<()> {
    // Length and width in either order (min and max would let a NaN through).
    for x in p.size_m {
        check_value(preset, "size_m", x, 10.0, 200.0)?;
    }
    check_value(preset, "wall_height_m", p.wall_height_m, 1.0, 50.0)?;
    check_value(preset, "bay_depth_m", p.bay_depth_m, 0.0, 200.0)?;
    check_value(preset, "crack_width_m", p.crack_width_m, 0.0, 200.0)?;
    check_value(preset, "corner_m", p.corner_m, 0.0, 200.0)?;
    check(preset, "visible_fraction", p.visible_fraction, 0.05, 1.0)?;
    if p.bays > 20 {
        return Err(EngineError::invalid(
            preset.source.display().to_string(),
            "params.bays",
            p.bays,
            "must be at most 20",
        ));
    }
    check_n(preset, "victims", p.victims, 20)?;
    check_n(preset, "victims_in_bays", p.victims_in_bays, p.bays.max(1))?;
    check_n(preset, "outside_rubble", p.outside_rubble, 100)?;
    check_n(preset, "clutter", p.clutter, 100)?;
    check_n(preset, "vehicles", p.vehicles, 100)
}

/// The warehouse as placed: its entity, where it stands and its half extents.
struct Site {
    id: u32,
    centre: Vec2,
    yaw: f32,
    hx: f32,
    hy: f32,
    /// The half diagonal of its footprint, metres.
    footprint: f32,
    /// Where the crack opens along its side, metres.
    crack_y: f32,
}

impl Site {
    /// A point of the warehouse's frame, planar, in the world.
    fn to_world(&self, q: Vec2) -> Vec2 {
        self.centre + Vec2::from_angle(self.yaw).rotate(q)
    }
}

/// The warehouse near the disk's centre, the blocked front door's rubble outside it and
/// the debris along the walls of the collapsed corner (the diagonal passage left clear).
fn place_warehouse(b: &mut Builder, p: &Params) -> Site {
    let [length, width] = p.size_m;
    let (hx, hy) = (0.5 * length, 0.5 * width);
    let footprint = Vec2::new(hx, hy).length();

    let centre = b.free_spot_in_disk(0.25, footprint).unwrap_or_default();
    let yaw = b.rng.angle();
    let frame = b.frame_low(centre, yaw, hx);
    let crack_y = b.rng.range(5.0, width - 5.0);
    let parts = warehouse_parts(&frame, p, crack_y);
    let id = b.add(
        "warehouse",
        EntityKind::Structure,
        &frame,
        Vec3::new(length, width, p.wall_height_m),
        None,
        parts,
    );
    let site = Site {
        id,
        centre,
        yaw,
        hx,
        hy,
        footprint,
        crack_y,
    };
    rubble_pile(b, site.to_world(Vec2::new(0.0, -hy - 2.0)), 2.0, 1.5, 18);
    let c = p.corner_m;
    rubble_pile(
        b,
        site.to_world(Vec2::new(-hx + 1.0, hy - c - 1.5)),
        1.2,
        1.0,
        10,
    );
    rubble_pile(
        b,
        site.to_world(Vec2::new(-hx + c + 1.5, hy - 1.0)),
        1.2,
        1.0,
        10,
    );
    site
}

/// How many victims lie in the bays and how many outside: at least one in the bays, at
/// most two outside.
fn victim_split(b: &mut Builder, p: &Params) -> (usize, usize) {
    let n_total = count(b, p.victims).max(1);
    let mut n_in = count(b, p.victims_in_bays)
        .min(n_total.saturating_sub(1))
        .max(1);
    if n_total - n_in > 2 {
        n_in = n_total - 2;
    }
    (n_in, n_total - n_in)
}

/// Up to `n_in` victims, each in its own shuffled bay with rubble beside it: their ids.
fn bay_victims(b: &mut Builder, p: &Params, site: &Site, n_in: usize) -> Vec<u32> {
    let [length, _] = p.size_m;
    let bay_w = length / p.bays.max(1) as f32;
    let mut bays: Vec<usize> = (0..p.bays).collect();
    b.rng.shuffle(&mut bays);
    let mut victims = Vec::new();
    for &bay in bays.iter().take(n_in) {
        let x_centre = -site.hx + (bay as f32 + 0.5) * bay_w;
        let mut spot = None;
        for _ in 0..50 {
            let q = Vec2::new(
                x_centre + b.rng.range(-0.3, 0.3) * bay_w,
                site.hy - b.rng.range(1.8, p.bay_depth_m - 1.5),
            );
            let w = site.to_world(q);
            if b.is_free(w, 1.5) {
                spot = Some(w);
                break;
            }
        }
        let Some(at) = spot else { continue };
        let nu = b.rng.range(p.visible_fraction[0], p.visible_fraction[1]);
        victims.push(occluded_victim(b, at, nu, "person"));
        // Rubble beside the victim in the bay.
        let beside = at + Vec2::from_angle(b.rng.angle()) * 2.4;
        rubble_pile(b, beside, 0.9, 1.0, 8);
    }
    victims
}

/// Crates, pallets and barrels in the aisle.
fn aisle_props(b: &mut Builder, p: &Params, site: &Site) {
    let (hx, hy, c) = (site.hx, site.hy, p.corner_m);
    for _ in 0..b.rng.range_usize(4, 9) {
        let q = Vec2::new(
            b.rng.range(-hx + c + 1.0, hx - 2.0),
            b.rng.range(-hy + 1.5, hy - p.bay_depth_m - 1.5),
        );
        let w = site.to_world(q);
        if b.is_free(w, 1.2) {
            let label = *b
                .rng
                .pick(&["crate", "pallet", "barrel"])
                .unwrap_or(&"crate");
            let t = match label {
                "pallet" => objects::pallet,
                "barrel" => objects::barrel,
                _ => objects::crate_box,
            };
            let y = site.yaw + b.rng.range(-0.2, 0.2);
            place(b, label, EntityKind::Prop, w, y, 1.0, t);
        }
    }
}

/// Up to `n_out` victims in rubble outside the warehouse, added to `victims`.
fn outside_victims(b: &mut Builder, p: &Params, n_out: usize, victims: &mut Vec<u32>) {
    for _ in 0..n_out {
        let Some(at) = b.free_spot_in_disk(0.9, 3.5) else {
            continue;
        };
        let nu = b.rng.range(p.visible_fraction[0], p.visible_fraction[1]);
        let pile_at = at + Vec2::from_angle(b.rng.angle()) * 1.8;
        rubble_pile(b, pile_at, 1.6, 1.4, 16);
        victims.push(occluded_victim(b, at, nu, "person"));
    }
}

pub(super) fn generate(preset: &Preset, seed: u64) -> Result<Scene> {
    let p: Params = preset.tier_params()?;
    check_params(preset, &p)?;
    let mut b = start(preset, seed);
    let site = place_warehouse(&mut b, &p);
    let (n_in, n_out) = victim_split(&mut b, &p);
    let mut victims = bay_victims(&mut b, &p, &site, n_in);
    aisle_props(&mut b, &p, &site);
    b.occupy(site.centre, site.footprint + 1.0);
    outside_victims(&mut b, &p, n_out, &mut victims);

    let spawn = choose_spawn(&mut b, preset, site.centre);
    outside_rubble(&mut b, p.outside_rubble);
    let vehicles = ["truck", "van", "shipping container"];
    scatter_some(&mut b, &vehicles, p.vehicles, EntityKind::Prop, 0.95);
    let clutter = ["mannequin", "barrel", "traffic cone", "signpost"];
    scatter_some(&mut b, &clutter, p.clutter, EntityKind::Clutter, 0.95);

    let warehouse = site.id;
    let primary = victims.first().copied().unwrap_or(warehouse);
    let found = victims.len();
    let mission =
        format!("Find the {found} workers trapped in and around the collapsed warehouse.");
    let (hx, hy) = (site.hx, site.hy);
    let truth = GroundTruth {
        target_ids: victims,
        primary_id: primary,
        description: format!(
            "{n_in} victims in the warehouse bays (entity {warehouse}), {n_out} in rubble outside"
        ),
        cue: None,
        entries: vec![
            Entry::new("crack", site.to_world(Vec2::new(hx, -hy + site.crack_y))),
            Entry::new("collapsed corner", site.to_world(Vec2::new(-hx, hy))),
            Entry::new("blocked door", site.to_world(Vec2::new(0.0, -hy))),
        ],
    };
    Ok(b.finish(Tier::Warehouse, seed, mission, spawn, truth))
}
