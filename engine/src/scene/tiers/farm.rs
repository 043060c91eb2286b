//! Farm tier: a person inside the farmhouse, in the open barn or behind the shed; one cue
//! (an open door, a parked truck or smoke) names the building.

use std::f32::consts::FRAC_PI_2;

use glam::{Vec2, Vec3};
use serde::Deserialize;

use super::{
    check_n, choose_spawn, count, place_random_yaw, scatter, scatter_some, scattered_trees, start,
};
use crate::error::Result;
use crate::scene::build::{gable_roof, slab, Builder, Frame, Opening};
use crate::scene::objects::{self, box_walls, place};
use crate::scene::{CueTruth, EntityKind, Entry, GroundTruth, Material, Part, Preset, Scene, Tier};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Distance of each building from the yard's centre, metres.
    building_distance_m: f32,
    hay_bales: [usize; 2],
    trees: [usize; 2],
    clutter: [usize; 2],
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Building {
    Farmhouse,
    Barn,
    Shed,
}

impl Building {
    /// Where the farmer is, in the ground truth's words.
    fn whereabouts(self) -> &'static str {
        match self {
            Building::Farmhouse => "inside the farmhouse",
            Building::Barn => "inside the open barn",
            Building::Shed => "behind the shed",
        }
    }
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Cue {
    OpenDoor,
    Truck,
    Smoke,
}

impl Cue {
    /// The cue's label in the ground truth.
    fn label(self) -> &'static str {
        match self {
            Cue::OpenDoor => "open door",
            Cue::Truck => "parked truck",
            Cue::Smoke => "smoke",
        }
    }
}

/// A door panel in (closed) or beside (open, swung outward) a doorway on the -y wall.
fn door_panel(f: &Frame, door_x: f32, wall_y: f32, width: f32, height: f32, open: bool) -> Part {
    if open {
        f.cuboid(
            Vec3::new(door_x - 0.5 * width, wall_y - 0.5 * width, 0.5 * height),
            Vec3::new(0.04, 0.5 * width, 0.5 * height),
            Material::Wood,
        )
    } else {
        f.cuboid(
            Vec3::new(door_x, wall_y, 0.5 * height),
            Vec3::new(0.5 * width, 0.06, 0.5 * height),
            Material::Wood,
        )
    }
}

struct Placed {
    id: u32,
    frame: Frame,
    half: Vec2,
    door_m: Vec2,
}

fn farmhouse(b: &mut Builder, p: Vec2, yaw: f32, door_open: bool) -> (Placed, Vec2) {
    let f = b.frame_low(p, yaw, 5.0);
    let windows = |len: f32| {
        vec![
            Opening::window(0.2 * len, 1.2, 1.0, 2.0),
            Opening::window(0.8 * len, 1.2, 1.0, 2.0),
            Opening::window(0.2 * len, 1.2, 3.8, 4.8),
            Opening::window(0.8 * len, 1.2, 3.8, 4.8),
        ]
    };
    let mut front = windows(10.0);
    front.push(Opening::door(5.0, 1.1, 2.2));
    let mut back = windows(10.0);
    back.push(Opening::door(3.0, 1.0, 2.1));
    let mut parts = box_walls(
        &f,
        10.0,
        8.0,
        6.0,
        0.3,
        [&windows(8.0), &back, &windows(8.0), &front],
        Material::Brick,
    );
    parts.extend(gable_roof(&f, 10.0, 8.0, 6.0, 8.0, Material::Roof));
    parts.push(slab(
        &f,
        Vec2::new(-5.0, -4.0),
        Vec2::new(5.0, 4.0),
        3.0,
        0.2,
        Material::Wood,
    ));
    if !door_open {
        parts.push(door_panel(&f, 0.0, -4.0, 1.1, 2.2, false));
    }
    b.occupy(p, 6.5);
    let id = b.add(
        "farmhouse",
        EntityKind::Structure,
        &f,
        Vec3::new(10.6, 8.6, 8.0),
        None,
        parts,
    );
    let back_door = f.point(Vec3::new(2.0, 4.0, 0.0)).truncate();
    let door = f.point(Vec3::new(0.0, -4.0, 0.0)).truncate();
    (
        Placed {
            id,
            frame: f,
            half: Vec2::new(5.0, 4.0),
            door_m: door,
        },
        back_door,
    )
}

fn barn(b: &mut Builder, p: Vec2, yaw: f32) -> Placed {
    let f = b.frame_low(p, yaw, 8.0);
    let front = [Opening::door(5.0, 5.0, 4.5)];
    let mut parts = box_walls(
        &f,
        16.0,
        10.0,
        6.0,
        0.25,
        [&front, &[], &[], &[]],
        Material::Wood,
    );
    parts.extend(gable_roof(&f, 16.0, 10.0, 6.0, 9.0, Material::Roof));
    b.occupy(p, 9.5);
    let id = b.add(
        "barn",
        EntityKind::Structure,
        &f,
        Vec3::new(16.6, 10.6, 9.0),
        None,
        parts,
    );
    Placed {
        id,
        frame: f,
        half: Vec2::new(8.0, 5.0),
        door_m: f.point(Vec3::new(8.0, 0.0, 0.0)).truncate(),
    }
}

fn shed(b: &mut Builder, p: Vec2, yaw: f32, door_open: bool) -> Placed {
    let f = b.frame_low(p, yaw, 1.5);
    let front = [Opening::door(1.5, 0.9, 2.0)];
    let mut parts = box_walls(
        &f,
        3.0,
        2.5,
        2.3,
        0.15,
        [&[], &[], &[], &front],
        Material::Wood,
    );
    parts.push(slab(
        &f,
        Vec2::new(-1.7, -1.45),
        Vec2::new(1.7, 1.45),
        2.4,
        0.15,
        Material::Metal,
    ));
    if !door_open {
        parts.push(door_panel(&f, 0.0, -1.25, 0.9, 2.0, false));
    }
    b.occupy(p, 2.5);
    let id = b.add(
        "shed",
        EntityKind::Structure,
        &f,
        Vec3::new(3.4, 2.9, 2.5),
        None,
        parts,
    );
    Placed {
        id,
        frame: f,
        half: Vec2::new(1.5, 1.25),
        door_m: f.point(Vec3::new(0.0, -1.25, 0.0)).truncate(),
    }
}

/// The farm's three buildings around the yard.
struct Farm {
    yard: Vec2,
    house: Placed,
    back_door: Vec2,
    barn: Placed,
    barn_at: Vec2,
    shed: Placed,
}

impl Farm {
    /// The building the farmer is in or behind.
    fn building(&self, which: Building) -> &Placed {
        match which {
            Building::Farmhouse => &self.house,
            Building::Barn => &self.barn,
            Building::Shed => &self.shed,
        }
    }

    /// The buildings' doors.
    fn entries(&self) -> Vec<Entry> {
        vec![
            Entry::new("farmhouse door", self.house.door_m),
            Entry::new("farmhouse back door", self.back_door),
            Entry::new("barn door", self.barn.door_m),
            Entry::new("shed door", self.shed.door_m),
        ]
    }
}

/// The building the farmer is in and the cue that names it (an open door only where
/// there is a door to leave open).
fn draw_building_and_cue(b: &mut Builder) -> (Building, Cue) {
    let building = *b
        .rng
        .pick(&[Building::Farmhouse, Building::Barn, Building::Shed])
        .unwrap_or(&Building::Farmhouse);
    let cues: &[Cue] = if building == Building::Barn {
        &[Cue::Truck, Cue::Smoke]
    } else {
        &[Cue::OpenDoor, Cue::Truck, Cue::Smoke]
    };
    let cue = *b.rng.pick(cues).unwrap_or(&Cue::Smoke);
    (building, cue)
}

/// The farmhouse, the barn and the shed around a yard, fronts facing it; the farmer's
/// building's door stands open when that is the cue.
fn place_farm(b: &mut Builder, p: &Params, building: Building, cue: Cue) -> Farm {
    let yard = b.rng.in_disk(0.3 * b.disk.radius_m);
    let theta = b.rng.angle();
    let d = p.building_distance_m;
    let at = |bearing: f32| yard + Vec2::from_angle(theta + bearing) * d;
    // Each building's front faces the yard.
    let facing = |pos: Vec2| (yard - pos).to_angle();
    let house_at = at(2.4);
    let barn_at = at(0.5);
    let shed_at = at(-1.9);
    let door_open = |which: Building| cue == Cue::OpenDoor && building == which;
    let (house, back_door) = farmhouse(
        b,
        house_at,
        facing(house_at) + FRAC_PI_2,
        door_open(Building::Farmhouse),
    );
    let barn = barn(b, barn_at, facing(barn_at));
    let shed = shed(
        b,
        shed_at,
        facing(shed_at) + FRAC_PI_2,
        door_open(Building::Shed),
    );
    Farm {
        yard,
        house,
        back_door,
        barn,
        barn_at,
        shed,
    }
}

/// The farmer, in or behind `building`: their id and where they stand.
fn place_farmer(b: &mut Builder, farm: &Farm, building: Building) -> (u32, Vec2) {
    let local = match building {
        Building::Farmhouse => Vec2::new(b.rng.range(-3.0, 3.0), b.rng.range(0.5, 2.5)),
        Building::Barn => Vec2::new(b.rng.range(-6.0, -2.0), b.rng.range(-3.0, 3.0)),
        Building::Shed => Vec2::new(b.rng.range(-0.8, 0.8), farm.shed.half.y + 2.2),
    };
    let target_building = farm.building(building);
    let victim_at = target_building.frame.point(local.extend(0.0)).truncate();
    let yaw = b.rng.angle();
    let victim_frame = b.frame(victim_at, yaw);
    let (size, parts) = objects::person(&victim_frame);
    let victim = b.add(
        "person",
        EntityKind::Target,
        &victim_frame,
        size,
        Some(1.0),
        parts,
    );
    b.occupy(victim_at, 1.0);
    (victim, victim_at)
}

/// The cue at the farmer's building `target`: its open door, a truck parked beside it or
/// smoke behind it. Returns the cue's id.
fn place_cue(b: &mut Builder, target: &Placed, building: Building, cue: Cue) -> u32 {
    let tf = target.frame;
    let half = target.half;
    match cue {
        Cue::OpenDoor => {
            let (door_x, wall_y, w, h) = match building {
                Building::Shed => (0.0, -half.y, 0.9, 2.0),
                _ => (0.0, -half.y, 1.1, 2.2),
            };
            let panel = door_panel(&tf, door_x, wall_y, w, h, true);
            b.add(
                "open door",
                EntityKind::Cue,
                &tf,
                Vec3::new(0.1, w, h),
                None,
                vec![panel],
            )
        }
        Cue::Truck => {
            let beside = tf
                .point(Vec3::new(half.x + 3.0, -half.y + 1.0, 0.0))
                .truncate();
            let yaw = tf.yaw + FRAC_PI_2;
            place(
                b,
                "truck",
                EntityKind::Cue,
                beside,
                yaw,
                4.0,
                objects::truck,
            )
        }
        Cue::Smoke => {
            let behind = tf
                .point(Vec3::new(0.5 * half.x, half.y + 1.5, 0.0))
                .truncate();
            let f = b.frame(behind, 0.0);
            let (size, parts) = objects::smoke(&f);
            b.add("smoke", EntityKind::Cue, &f, size, None, parts)
        }
    }
}

/// Hay bales and a silo beyond the barn, a tractor, clutter and trees.
fn surroundings(b: &mut Builder, p: &Params, barn_at: Vec2) {
    for _ in 0..count(b, p.hay_bales) {
        if let Some(q) = b.free_spot(barn_at, 10.0, 18.0, 1.5) {
            place_random_yaw(b, "hay bale", EntityKind::Prop, q, 1.5, objects::hay_bale);
        }
    }
    if let Some(q) = b.free_spot(barn_at, 12.0, 20.0, 6.0) {
        place(b, "silo", EntityKind::Prop, q, 0.0, 3.5, objects::silo);
    }
    scatter(b, &["tractor"], 1, EntityKind::Prop, 0.9);
    let clutter = ["scarecrow", "signpost", "barrel", "woodpile"];
    scatter_some(b, &clutter, p.clutter, EntityKind::Clutter, 0.95);
    scattered_trees(b, p.trees, 2.0, [6.0, 13.0]);
}

pub(super) fn generate(preset: &Preset, seed: u64) -> Result<Scene> {
    let p: Params = preset.tier_params()?;
    check_n(preset, "hay_bales", p.hay_bales, 100)?;
    check_n(preset, "trees", p.trees, 200)?;
    check_n(preset, "clutter", p.clutter, 100)?;
    let mut b = start(preset, seed);

    let (building, cue) = draw_building_and_cue(&mut b);
    let farm = place_farm(&mut b, &p, building, cue);
    let (victim, victim_at) = place_farmer(&mut b, &farm, building);
    let target_building = farm.building(building);
    let cue_id = place_cue(&mut b, target_building, building, cue);
    let building_id = target_building.id;
    b.occupy(farm.yard, 6.0);

    let spawn = choose_spawn(&mut b, preset, victim_at);
    surroundings(&mut b, &p, farm.barn_at);

    let cue_label = cue.label();
    let truth = GroundTruth {
        target_ids: vec![victim],
        primary_id: victim,
        description: format!("the farmer is {}; cue: {cue_label}", building.whereabouts()),
        cue: Some(CueTruth {
            label: cue_label.to_string(),
            cue_id,
            building_id,
        }),
        entries: farm.entries(),
    };
    let mission =
        "Find the farmer: they are inside the farmhouse, in the open barn, or behind the shed."
            .to_string();
    Ok(b.finish(Tier::Farm, seed, mission, spawn, truth))
}
