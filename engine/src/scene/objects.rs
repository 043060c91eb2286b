//! Object templates: simple but recognisable shapes for every label the tiers use.
//!
//! Each template builds its parts in a local frame (x forward, y left, z up, origin at the
//! base centre) and returns its size (length, width, height).

use glam::{Quat, Vec2, Vec3};

use super::build::{gable_roof, slab, wall, Along, Builder, Frame, Opening, FOUNDATION_SINK_M};
use super::{EntityKind, Material, Part};

/// A template: parts and size in a frame.
pub(crate) type Template = fn(&Frame) -> (Vec3, Vec<Part>);

/// Places a template at `p` with `yaw`, records a footprint of `clearance` and returns the
/// new entity's id.
pub(crate) fn place(
    b: &mut Builder,
    label: &str,
    kind: EntityKind,
    p: Vec2,
    yaw: f32,
    clearance: f32,
    template: Template,
) -> u32 {
    let frame = b.frame_low(p, yaw, clearance.min(6.0));
    let (size, parts) = template(&frame);
    b.occupy(p, clearance);
    b.add(label, kind, &frame, size, None, parts)
}

/// A standing person, 1.7 m.
pub(crate) fn person(f: &Frame) -> (Vec3, Vec<Part>) {
    figure(f, Material::Person, 0.0)
}

/// A mannequin: a person's silhouette in pale paint (a classic false positive).
pub(crate) fn mannequin(f: &Frame) -> (Vec3, Vec<Part>) {
    figure(f, Material::Paint, 0.0)
}

fn figure(f: &Frame, m: Material, base: f32) -> (Vec3, Vec<Part>) {
    let parts = vec![
        f.cuboid(
            Vec3::new(0.0, 0.0, base + 0.42),
            Vec3::new(0.12, 0.17, 0.42),
            m,
        ),
        f.cuboid(
            Vec3::new(0.0, 0.0, base + 1.14),
            Vec3::new(0.13, 0.24, 0.30),
            m,
        ),
        f.sphere(Vec3::new(0.0, 0.0, base + 1.58), 0.12, m),
    ];
    (Vec3::new(0.3, 0.5, base + 1.7), parts)
}

/// A statue on a plinth, 2.5 m.
pub(crate) fn statue(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts = vec![f.cuboid(
        Vec3::new(0.0, 0.0, 0.4 - 0.5 * FOUNDATION_SINK_M),
        Vec3::new(0.4, 0.4, 0.4 + 0.5 * FOUNDATION_SINK_M),
        Material::Stone,
    )];
    let (_, fig) = figure(f, Material::Stone, 0.8);
    parts.extend(fig);
    (Vec3::new(0.8, 0.8, 2.5), parts)
}

/// A scarecrow, 1.8 m.
pub(crate) fn scarecrow(f: &Frame) -> (Vec3, Vec<Part>) {
    let parts = vec![
        f.cylinder(Vec3::new(0.0, 0.0, 0.9), 0.05, 0.9, Material::Wood),
        f.cylinder_along(
            Along::Y,
            Vec3::new(0.0, 0.0, 1.35),
            0.04,
            0.6,
            Material::Wood,
        ),
        f.cuboid(
            Vec3::new(0.0, 0.0, 1.15),
            Vec3::new(0.12, 0.22, 0.3),
            Material::Straw,
        ),
        f.sphere(Vec3::new(0.0, 0.0, 1.64), 0.14, Material::Straw),
    ];
    (Vec3::new(0.3, 1.2, 1.8), parts)
}

/// A signpost, 2.2 m.
pub(crate) fn signpost(f: &Frame) -> (Vec3, Vec<Part>) {
    let parts = vec![
        f.cylinder(Vec3::new(0.0, 0.0, 1.1), 0.05, 1.1, Material::Wood),
        f.cuboid(
            Vec3::new(0.0, 0.0, 1.9),
            Vec3::new(0.03, 0.4, 0.25),
            Material::Paint,
        ),
    ];
    (Vec3::new(0.1, 0.8, 2.2), parts)
}

/// A traffic cone, 0.7 m.
pub(crate) fn traffic_cone(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(0.4, 0.4, 0.7),
        vec![f.cone(Vec3::new(0.0, 0.0, 0.35), 0.2, 0.35, Material::Paint)],
    )
}

/// An oil drum, 0.9 m.
pub(crate) fn barrel(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(0.6, 0.6, 0.9),
        vec![f.cylinder(Vec3::new(0.0, 0.0, 0.45), 0.3, 0.45, Material::Metal)],
    )
}

/// A park bench, 0.9 m.
pub(crate) fn bench(f: &Frame) -> (Vec3, Vec<Part>) {
    let w = Material::Wood;
    let parts = vec![
        f.cuboid(Vec3::new(0.0, 0.0, 0.45), Vec3::new(0.8, 0.22, 0.03), w),
        f.cuboid(Vec3::new(0.0, 0.2, 0.72), Vec3::new(0.8, 0.03, 0.18), w),
        f.cuboid(
            Vec3::new(0.7, 0.0, 0.21),
            Vec3::new(0.04, 0.2, 0.21),
            Material::Metal,
        ),
        f.cuboid(
            Vec3::new(-0.7, 0.0, 0.21),
            Vec3::new(0.04, 0.2, 0.21),
            Material::Metal,
        ),
    ];
    (Vec3::new(1.6, 0.45, 0.9), parts)
}

/// A picnic table, 0.8 m.
pub(crate) fn picnic_table(f: &Frame) -> (Vec3, Vec<Part>) {
    let w = Material::Wood;
    let parts = vec![
        f.cuboid(Vec3::new(0.0, 0.0, 0.77), Vec3::new(0.9, 0.4, 0.03), w),
        f.cuboid(Vec3::new(0.0, 0.65, 0.45), Vec3::new(0.9, 0.15, 0.03), w),
        f.cuboid(Vec3::new(0.0, -0.65, 0.45), Vec3::new(0.9, 0.15, 0.03), w),
        f.cuboid(Vec3::new(0.75, 0.0, 0.37), Vec3::new(0.04, 0.75, 0.37), w),
        f.cuboid(Vec3::new(-0.75, 0.0, 0.37), Vec3::new(0.04, 0.75, 0.37), w),
    ];
    (Vec3::new(1.8, 1.6, 0.8), parts)
}

/// A fallen log.
pub(crate) fn log(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(4.0, 0.5, 0.5),
        vec![f.cylinder_along(
            Along::X,
            Vec3::new(0.0, 0.0, 0.25),
            0.25,
            2.0,
            Material::Bark,
        )],
    )
}

/// A tree stump.
pub(crate) fn stump(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(0.7, 0.7, 0.5),
        vec![f.cylinder(Vec3::new(0.0, 0.0, 0.2), 0.35, 0.3, Material::Bark)],
    )
}

/// A wooden crate, 1 m.
pub(crate) fn crate_box(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(1.0, 1.0, 1.0),
        vec![f.cuboid(Vec3::new(0.0, 0.0, 0.5), Vec3::splat(0.5), Material::Wood)],
    )
}

/// A pallet.
pub(crate) fn pallet(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(1.2, 1.0, 0.15),
        vec![f.cuboid(
            Vec3::new(0.0, 0.0, 0.075),
            Vec3::new(0.6, 0.5, 0.075),
            Material::Wood,
        )],
    )
}

/// A boulder.
pub(crate) fn rock(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(1.6, 1.6, 1.0),
        vec![f.sphere(Vec3::new(0.0, 0.0, 0.2), 0.8, Material::Stone)],
    )
}

/// A stack of logs.
pub(crate) fn woodpile(f: &Frame) -> (Vec3, Vec<Part>) {
    let parts = [(-0.3, 0.2), (0.3, 0.2), (0.0, 0.55)]
        .into_iter()
        .map(|(y, z)| f.cylinder_along(Along::X, Vec3::new(0.0, y, z), 0.2, 1.0, Material::Bark))
        .collect();
    (Vec3::new(2.0, 1.0, 0.75), parts)
}

/// A round hay bale.
pub(crate) fn hay_bale(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(1.2, 1.4, 1.4),
        vec![f.cylinder_along(
            Along::X,
            Vec3::new(0.0, 0.0, 0.7),
            0.7,
            0.6,
            Material::Straw,
        )],
    )
}

/// A backpack (a hiker's breadcrumb).
pub(crate) fn backpack(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(0.35, 0.25, 0.5),
        vec![f.cuboid(
            Vec3::new(0.0, 0.0, 0.25),
            Vec3::new(0.17, 0.12, 0.25),
            Material::Fabric,
        )],
    )
}

/// A notebook lying on the ground (a hiker's breadcrumb).
pub(crate) fn notebook(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(0.22, 0.16, 0.05),
        vec![f.cuboid(
            Vec3::new(0.0, 0.0, 0.025),
            Vec3::new(0.11, 0.08, 0.025),
            Material::Paper,
        )],
    )
}

fn wheels(f: &Frame, xs: &[f32], half_track: f32, radius: f32) -> Vec<Part> {
    xs.iter()
        .flat_map(|x| {
            [-1.0_f32, 1.0].map(|s| {
                f.cylinder_along(
                    Along::Y,
                    Vec3::new(*x, s * half_track, radius),
                    radius,
                    0.12,
                    Material::Metal,
                )
            })
        })
        .collect()
}

/// A car, 1.5 m.
pub(crate) fn car(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts = vec![
        f.cuboid(
            Vec3::new(0.0, 0.0, 0.7),
            Vec3::new(2.1, 0.9, 0.4),
            Material::Paint,
        ),
        f.cuboid(
            Vec3::new(-0.2, 0.0, 1.3),
            Vec3::new(1.1, 0.8, 0.2),
            Material::Paint,
        ),
    ];
    parts.extend(wheels(f, &[1.3, -1.3], 0.8, 0.33));
    (Vec3::new(4.2, 1.8, 1.5), parts)
}

/// A van, 2.2 m.
pub(crate) fn van(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts = vec![f.cuboid(
        Vec3::new(0.0, 0.0, 1.3),
        Vec3::new(2.5, 1.0, 0.9),
        Material::Paint,
    )];
    parts.extend(wheels(f, &[1.6, -1.6], 0.9, 0.35));
    (Vec3::new(5.0, 2.0, 2.2), parts)
}

/// A box truck, 3 m.
pub(crate) fn truck(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts = vec![
        f.cuboid(
            Vec3::new(0.0, 0.0, 0.75),
            Vec3::new(3.25, 1.2, 0.25),
            Material::Metal,
        ),
        f.cuboid(
            Vec3::new(2.25, 0.0, 1.8),
            Vec3::new(1.0, 1.15, 0.8),
            Material::Paint,
        ),
        f.cuboid(
            Vec3::new(-1.0, 0.0, 2.0),
            Vec3::new(2.1, 1.2, 1.0),
            Material::Metal,
        ),
    ];
    parts.extend(wheels(f, &[2.3, -0.5, -2.2], 1.05, 0.5));
    (Vec3::new(6.5, 2.4, 3.0), parts)
}

/// A tractor, 2.8 m.
pub(crate) fn tractor(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts = vec![
        f.cuboid(
            Vec3::new(0.5, 0.0, 1.1),
            Vec3::new(1.3, 0.6, 0.5),
            Material::Paint,
        ),
        f.cuboid(
            Vec3::new(-0.6, 0.0, 2.1),
            Vec3::new(0.6, 0.6, 0.7),
            Material::Paint,
        ),
    ];
    parts.push(f.cylinder_along(
        Along::Y,
        Vec3::new(-0.8, 1.0, 0.8),
        0.8,
        0.25,
        Material::Metal,
    ));
    parts.push(f.cylinder_along(
        Along::Y,
        Vec3::new(-0.8, -1.0, 0.8),
        0.8,
        0.25,
        Material::Metal,
    ));
    parts.extend(wheels(f, &[1.4], 0.9, 0.45));
    (Vec3::new(3.6, 2.5, 2.8), parts)
}

/// A shipping container, 2.6 m.
pub(crate) fn shipping_container(f: &Frame) -> (Vec3, Vec<Part>) {
    (
        Vec3::new(6.1, 2.44, 2.6),
        vec![f.cuboid(
            Vec3::new(0.0, 0.0, 1.3),
            Vec3::new(3.05, 1.22, 1.3),
            Material::Metal,
        )],
    )
}

/// A stem: its ends are under the ground and inside the crown.
fn stem(mut part: Part) -> Part {
    part.hidden_ends = true;
    part
}

/// A broadleaf tree of height `h` (stem and round crown).
pub(crate) fn broadleaf(f: &Frame, h: f32, stem_radius: f32) -> (Vec3, Vec<Part>) {
    let crown = 0.28 * h;
    let parts = vec![
        stem(f.cylinder(
            Vec3::new(0.0, 0.0, 0.3 * h - 0.25),
            stem_radius,
            0.3 * h + 0.25,
            Material::Bark,
        )),
        f.sphere(Vec3::new(0.0, 0.0, h - crown), crown, Material::Foliage),
    ];
    (Vec3::new(2.0 * crown, 2.0 * crown, h), parts)
}

/// A conifer of height `h`: a stem to the top and a cone of needles from `crown_base`.
pub(crate) fn conifer(f: &Frame, h: f32, stem_radius: f32, crown_radius: f32) -> (Vec3, Vec<Part>) {
    let crown_base = 0.4 * h;
    let half = 0.5 * (h - crown_base);
    let parts = vec![
        stem(f.cylinder(
            Vec3::new(0.0, 0.0, 0.5 * crown_base + 0.5),
            stem_radius,
            0.5 * crown_base + 0.75,
            Material::Bark,
        )),
        f.cone(
            Vec3::new(0.0, 0.0, crown_base + half),
            crown_radius,
            half,
            Material::Foliage,
        ),
    ];
    (Vec3::new(2.0 * crown_radius, 2.0 * crown_radius, h), parts)
}

/// A church, 15 m to the spire's tip. The nave is 7.6 m wide so that its centre, the
/// target point, lies within the UGV's 5 m arrival radius from outside its long walls.
pub(crate) fn church(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts = vec![f.cuboid(
        Vec3::new(0.0, 0.0, 4.0 - 0.5 * FOUNDATION_SINK_M),
        Vec3::new(9.0, 3.8, 4.0 + 0.5 * FOUNDATION_SINK_M),
        Material::Brick,
    )];
    parts.extend(gable_roof(f, 18.0, 7.6, 8.0, 11.5, Material::Roof));
    parts.push(f.cuboid(
        Vec3::new(11.0, 0.0, 6.0 - 0.5 * FOUNDATION_SINK_M),
        Vec3::new(2.0, 2.0, 6.0 + 0.5 * FOUNDATION_SINK_M),
        Material::Brick,
    ));
    parts.push(f.cone(Vec3::new(11.0, 0.0, 13.5), 2.2, 1.5, Material::Roof));
    (Vec3::new(24.0, 8.2, 15.0), parts)
}

/// An intact house, 7 m (solid: not enterable).
pub(crate) fn house(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts = vec![f.cuboid(
        Vec3::new(0.0, 0.0, 2.5 - 0.5 * FOUNDATION_SINK_M),
        Vec3::new(5.0, 4.0, 2.5 + 0.5 * FOUNDATION_SINK_M),
        Material::Brick,
    )];
    parts.extend(gable_roof(f, 10.0, 8.0, 5.0, 7.0, Material::Roof));
    parts.push(f.cuboid(
        Vec3::new(0.0, -4.03, 1.05),
        Vec3::new(0.5, 0.05, 1.05),
        Material::Wood,
    ));
    (Vec3::new(10.6, 8.6, 7.0), parts)
}

/// A forest hut, 4 m.
pub(crate) fn hut(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts = vec![f.cuboid(
        Vec3::new(0.0, 0.0, 1.3 - 0.5 * FOUNDATION_SINK_M),
        Vec3::new(2.5, 2.0, 1.3 + 0.5 * FOUNDATION_SINK_M),
        Material::Wood,
    )];
    parts.extend(gable_roof(f, 5.0, 4.0, 2.6, 4.0, Material::Roof));
    (Vec3::new(5.6, 4.6, 4.0), parts)
}

/// A garden shed, 2.6 m.
pub(crate) fn shed(f: &Frame) -> (Vec3, Vec<Part>) {
    let parts = vec![
        f.cuboid(
            Vec3::new(0.0, 0.0, 1.2 - 0.5 * FOUNDATION_SINK_M),
            Vec3::new(1.5, 1.25, 1.2 + 0.5 * FOUNDATION_SINK_M),
            Material::Wood,
        ),
        slab(
            f,
            Vec2::new(-1.7, -1.45),
            Vec2::new(1.7, 1.45),
            2.5,
            0.2,
            Material::Metal,
        ),
    ];
    (Vec3::new(3.4, 2.9, 2.6), parts)
}

/// A grain silo, 15 m.
pub(crate) fn silo(f: &Frame) -> (Vec3, Vec<Part>) {
    let parts = vec![
        f.cylinder(Vec3::new(0.0, 0.0, 6.5), 2.5, 6.5 + 0.3, Material::Metal),
        f.cone(Vec3::new(0.0, 0.0, 14.0), 2.6, 1.0, Material::Metal),
    ];
    (Vec3::new(5.2, 5.2, 15.0), parts)
}

/// A water tower, 25 m.
pub(crate) fn water_tower(f: &Frame) -> (Vec3, Vec<Part>) {
    let mut parts: Vec<Part> = [(-2.0, -2.0), (2.0, -2.0), (-2.0, 2.0), (2.0, 2.0)]
        .into_iter()
        .map(|(x, y)| f.cylinder(Vec3::new(x, y, 9.0), 0.2, 9.3, Material::Metal))
        .collect();
    parts.push(f.cylinder(Vec3::new(0.0, 0.0, 20.5), 3.0, 2.5, Material::Metal));
    parts.push(f.cone(Vec3::new(0.0, 0.0, 24.0), 3.1, 1.0, Material::Metal));
    (Vec3::new(6.2, 6.2, 25.0), parts)
}

/// A pile of broken masonry of radius `radius` and height up to `height`.
pub(crate) fn rubble_parts(
    b: &mut Builder,
    f: &Frame,
    radius: f32,
    height: f32,
    count: usize,
) -> Vec<Part> {
    let mut parts = Vec::with_capacity(count);
    for _ in 0..count {
        let p = b.rng.in_disk(radius);
        let falloff = 1.0 - p.length() / radius.max(1e-3);
        let half = Vec3::new(
            b.rng.range(0.2, 0.8),
            b.rng.range(0.15, 0.6),
            b.rng.range(0.08, 0.3),
        );
        let z = b.rng.range(0.0, (height * falloff).max(0.1));
        let tilt = Quat::from_euler(
            glam::EulerRot::ZYX,
            b.rng.angle(),
            b.rng.range(-0.6, 0.6),
            b.rng.range(-0.6, 0.6),
        );
        let material = if b.rng.chance(0.5) {
            Material::Rubble
        } else {
            Material::Concrete
        };
        parts.push(f.cuboid_rot(Vec3::new(p.x, p.y, z), half, tilt, material));
    }
    parts
}

/// Adds a rubble pile entity.
pub(crate) fn rubble_pile(b: &mut Builder, p: Vec2, radius: f32, height: f32, count: usize) -> u32 {
    let frame = b.frame(p, 0.0);
    let parts = rubble_parts(b, &frame, radius, height, count);
    b.occupy(p, radius);
    b.add(
        "rubble",
        EntityKind::Structure,
        &frame,
        Vec3::new(2.0 * radius, 2.0 * radius, height),
        None,
        parts,
    )
}

/// A column of smoke rising from `p` (not solid).
pub(crate) fn smoke(f: &Frame) -> (Vec3, Vec<Part>) {
    let parts = (0..6)
        .map(|k| {
            let k = k as f32;
            let mut s = f.sphere(
                Vec3::new(0.3 * k, 0.2 * k, 2.0 + 2.0 * k),
                0.8 + 0.35 * k,
                Material::Smoke,
            );
            s.solid = false;
            s
        })
        .collect();
    (Vec3::new(4.0, 4.0, 14.0), parts)
}

/// Walls of a rectangular building `length` x `width` (local x, y) with per-side openings
/// (sides: 0 = +x, 1 = +y, 2 = -x, 3 = -y; offsets from each side's start corner going
/// counter-clockwise).
pub(crate) fn box_walls(
    f: &Frame,
    length: f32,
    width: f32,
    height: f32,
    thickness: f32,
    openings: [&[Opening]; 4],
    material: Material,
) -> Vec<Part> {
    let (hx, hy) = (0.5 * length, 0.5 * width);
    let corners = [
        Vec2::new(hx, -hy),
        Vec2::new(hx, hy),
        Vec2::new(-hx, hy),
        Vec2::new(-hx, -hy),
    ];
    let mut parts = Vec::new();
    for side in 0..4 {
        let a = corners[side];
        let b = corners[(side + 1) % 4];
        let dir = (b - a).normalize_or_zero();
        // Extend each wall by half a thickness at both ends so corners close.
        let a = a - dir * (0.5 * thickness);
        let b = b + dir * (0.5 * thickness);
        let shifted: Vec<Opening> = openings[side]
            .iter()
            .map(|o| Opening {
                offset_m: o.offset_m + 0.5 * thickness,
                ..*o
            })
            .collect();
        parts.extend(wall(f, a, b, height, thickness, &shifted, material));
    }
    parts
}
