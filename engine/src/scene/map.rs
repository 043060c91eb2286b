//! A top-down map of a scene that a person can read: structures, stems and canopy,
//! objects, targets, cues, entries, spawn and the search disk, with a legend.

use std::path::Path;

use glam::{Mat3, Vec2, Vec3};

use super::{EntityKind, Material, Part, Scene, Shape};
use crate::draw::{wrap, Canvas, Rgba};
use crate::error::Result;

/// Side of the square map area, pixels.
const MAP_PX: u32 = 1000;
/// Width of the legend panel, pixels.
const PANEL_PX: u32 = 330;

const WHITE: Rgba = Rgba::rgb(240, 240, 240);
const TARGET: Rgba = Rgba::rgb(255, 40, 60);
const CUE: Rgba = Rgba::rgb(255, 220, 40);
const CLUTTER: Rgba = Rgba::rgb(255, 140, 0);
const SPAWN: Rgba = Rgba::rgb(60, 150, 255);
const ENTRY: Rgba = Rgba::rgb(0, 230, 230);

/// The map colour of a material.
pub fn material_colour(m: Material) -> Rgba {
    Rgba(m.colour_srgb())
}

/// World (x east, y north) to map pixels (north up).
struct View {
    half_m: f32,
    px_per_m: f32,
}

impl View {
    fn px(&self, p: Vec2) -> Vec2 {
        Vec2::new(
            (p.x + self.half_m) * self.px_per_m,
            (self.half_m - p.y) * self.px_per_m,
        )
    }
}

/// The planar outline of a part: a circle (centre, radius) for upright round shapes,
/// otherwise the convex hull of its projected box corners.
enum Footprint {
    Circle(Vec2, f32),
    Polygon(Vec<Vec2>),
}

fn footprint(part: &Part) -> Footprint {
    let axis_z = Mat3::from_quat(part.rotation).z_axis;
    let upright = axis_z.z.abs() > 0.95;
    match part.shape {
        Shape::Sphere { radius_m } => return Footprint::Circle(part.centre_m.truncate(), radius_m),
        Shape::Cylinder { radius_m, .. } | Shape::Cone { radius_m, .. } if upright => {
            return Footprint::Circle(part.centre_m.truncate(), radius_m);
        }
        _ => {}
    }
    let half = part.shape.half_extents_m();
    let m = Mat3::from_quat(part.rotation);
    let mut corners = Vec::with_capacity(8);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let local = Vec3::new(sx * half.x, sy * half.y, sz * half.z);
                corners.push((part.centre_m + m * local).truncate());
            }
        }
    }
    Footprint::Polygon(convex_hull(corners))
}

/// Andrew's monotone chain.
fn convex_hull(mut points: Vec<Vec2>) -> Vec<Vec2> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    points.dedup_by(|a, b| a.distance_squared(*b) < 1e-10);
    if points.len() < 3 {
        return points;
    }
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<Vec2> = Vec::with_capacity(points.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Whether a part is a roof: a thin slab or roof plane high up.
fn is_roof(part: &Part, top_m: f32) -> bool {
    let thin = match part.shape {
        Shape::Cuboid { half_extents_m } => half_extents_m.min_element() < 0.2,
        _ => false,
    };
    (thin || part.material == Material::Roof) && top_m > 2.2
}

/// Draws the map of `scene`.
pub fn render(scene: &Scene) -> Result<Canvas> {
    let mut canvas = Canvas::new(MAP_PX + PANEL_PX, MAP_PX, Rgba::rgb(24, 26, 30))?;
    let half_m = scene.terrain.half_extent_m;
    let view = View {
        half_m,
        px_per_m: MAP_PX as f32 / (2.0 * half_m),
    };
    draw_terrain(&mut canvas, scene, &view);
    draw_disk(&mut canvas, scene, &view);
    draw_parts(&mut canvas, scene, &view);
    draw_markers(&mut canvas, scene, &view);
    draw_targets(&mut canvas, scene, &view);
    draw_entries_and_spawn(&mut canvas, scene, &view);
    draw_scale_and_north(&mut canvas, &view);
    legend(&mut canvas, scene);
    Ok(canvas)
}

/// The terrain, shaded by height.
fn draw_terrain(canvas: &mut Canvas, scene: &Scene, view: &View) {
    let half_m = view.half_m;
    let amplitude: f32 = scene
        .terrain
        .waves
        .iter()
        .map(|w| w.amplitude_m)
        .sum::<f32>()
        .max(0.1);
    let block = 4;
    for by in (0..MAP_PX).step_by(block) {
        for bx in (0..MAP_PX).step_by(block) {
            let p = Vec2::new(
                (bx as f32 + 2.0) / view.px_per_m - half_m,
                half_m - (by as f32 + 2.0) / view.px_per_m,
            );
            let h = scene.terrain.height_at(p) / amplitude;
            let c = material_colour(Material::Ground).shade(0.85 + 0.15 * h);
            canvas.rect(bx as f32, by as f32, block as f32, block as f32, c);
        }
    }
}

/// The search disk.
fn draw_disk(canvas: &mut Canvas, scene: &Scene, view: &View) {
    let disk_c = view.px(scene.search_disk.centre_m);
    let disk_r = scene.search_disk.radius_m * view.px_per_m;
    canvas.circle(disk_c, disk_r, Rgba([255, 255, 255, 18]));
    canvas.ring(disk_c, disk_r, WHITE.with_alpha(200), 2.0);
}

/// Every part's footprint, lowest top first so roofs cover walls and canopy covers stems.
fn draw_parts(canvas: &mut Canvas, scene: &Scene, view: &View) {
    let mut parts: Vec<(&Part, f32)> = scene
        .entities
        .iter()
        .flat_map(|e| e.parts.iter())
        .map(|p| (p, p.world_aabb().1.z))
        .collect();
    parts.sort_by(|a, b| {
        let translucent = |p: &Part, top: f32| {
            matches!(p.material, Material::Foliage | Material::Smoke) || is_roof(p, top)
        };
        translucent(a.0, a.1)
            .cmp(&translucent(b.0, b.1))
            .then(a.1.total_cmp(&b.1))
    });
    for (part, top) in parts {
        let mut colour = material_colour(part.material).shade(0.75 + 0.5 * (top / 12.0).min(1.0));
        if part.material == Material::Foliage {
            colour = colour.with_alpha(110);
        } else if part.material == Material::Smoke {
            colour = colour.with_alpha(90);
        } else if is_roof(part, top) {
            // Roofs are see-through so the walls, bays and victims below stay readable.
            colour = colour.with_alpha(70);
        }
        match footprint(part) {
            Footprint::Circle(c, r) => {
                canvas.circle(view.px(c), (r * view.px_per_m).max(1.0), colour)
            }
            Footprint::Polygon(points) => {
                let px: Vec<Vec2> = points.iter().map(|p| view.px(*p)).collect();
                canvas.polygon(&px, colour);
            }
        }
    }
}

/// Rings and labels on clutter and cues.
fn draw_markers(canvas: &mut Canvas, scene: &Scene, view: &View) {
    for e in &scene.entities {
        let at = view.px(e.position_xy());
        match e.kind {
            EntityKind::Clutter => {
                canvas.ring(at, 6.0, CLUTTER, 2.0);
                canvas.label(at.x + 8.0, at.y - 4.0, &e.label, 1, CLUTTER);
            }
            EntityKind::Cue => {
                canvas.ring(at, 9.0, CUE, 2.5);
                canvas.label(at.x + 11.0, at.y - 4.0, &e.label, 1, CUE);
            }
            _ => {}
        }
    }
}

/// Rings and labels on the targets, with their visible fractions.
fn draw_targets(canvas: &mut Canvas, scene: &Scene, view: &View) {
    for e in scene.targets() {
        let at = view.px(e.position_xy());
        let r = (0.5 * e.size_m.truncate().max_element() * view.px_per_m).max(10.0) + 4.0;
        canvas.ring(at, r, TARGET, 3.0);
        let primary = e.id == scene.truth.primary_id && scene.truth.target_ids.len() > 1;
        let text = match (e.visible_fraction, primary) {
            (Some(nu), true) if nu < 1.0 => format!("{} {:.0}% (primary)", e.label, nu * 100.0),
            (Some(nu), false) if nu < 1.0 => format!("{} {:.0}%", e.label, nu * 100.0),
            (_, true) => format!("{} (primary)", e.label),
            _ => e.label.clone(),
        };
        canvas.label(at.x + r + 3.0, at.y - 4.0, &text, 2, TARGET);
    }
}

/// The ways into the structures, and the spawn with the team's heading.
fn draw_entries_and_spawn(canvas: &mut Canvas, scene: &Scene, view: &View) {
    for entry in &scene.truth.entries {
        let at = view.px(entry.position_m);
        canvas.circle(at, 5.0, ENTRY);
        canvas.label(at.x + 8.0, at.y + 6.0, &entry.label, 1, ENTRY);
    }
    let spawn = view.px(scene.spawn.ugv_m);
    let dir = Vec2::from_angle(scene.spawn.heading_rad);
    let dir_px = Vec2::new(dir.x, -dir.y);
    let tri = [
        spawn + dir_px * 14.0,
        spawn + dir_px.perp() * 9.0 - dir_px * 8.0,
        spawn - dir_px.perp() * 9.0 - dir_px * 8.0,
    ];
    canvas.polygon(&tri, SPAWN);
    canvas.label(spawn.x + 14.0, spawn.y + 8.0, "spawn", 2, SPAWN);
}

/// The scale bar and the north arrow.
fn draw_scale_and_north(canvas: &mut Canvas, view: &View) {
    let half_m = view.half_m;
    let bar_m = if half_m > 60.0 { 20.0 } else { 10.0 };
    let bar_px = bar_m * view.px_per_m;
    let y = MAP_PX as f32 - 30.0;
    canvas.rect(20.0, y, bar_px, 6.0, WHITE);
    canvas.label(20.0, y - 20.0, &format!("{bar_m:.0} m"), 2, WHITE);
    canvas.polygon(
        &[
            Vec2::new(960.0, 20.0),
            Vec2::new(950.0, 45.0),
            Vec2::new(970.0, 45.0),
        ],
        WHITE,
    );
    canvas.text(954.0, 50.0, "N", 2, WHITE);
}

fn legend(canvas: &mut Canvas, scene: &Scene) {
    let x0 = MAP_PX as f32 + 16.0;
    let mut y = 16.0;
    canvas.text(
        x0,
        y,
        &format!("HEROIC {} seed {}", scene.tier, scene.seed),
        2,
        WHITE,
    );
    y += 28.0;
    canvas.text(x0, y, "MISSION:", 1, Rgba::rgb(180, 180, 180));
    y += 12.0;
    for line in wrap(&scene.mission, 48) {
        canvas.text(x0, y, &line, 1, WHITE);
        y += 11.0;
    }
    y += 8.0;
    canvas.text(x0, y, "GROUND TRUTH:", 1, Rgba::rgb(180, 180, 180));
    y += 12.0;
    for line in wrap(&scene.truth.description, 48) {
        canvas.text(x0, y, &line, 1, TARGET);
        y += 11.0;
    }
    y += 8.0;
    let stems = scene
        .entities
        .iter()
        .filter(|e| e.kind == EntityKind::Vegetation)
        .count();
    for line in [
        format!("search disk R_s = {:.0} m", scene.search_disk.radius_m),
        format!("{} entities, {} trees", scene.entities.len(), stems),
        format!(
            "map {:.0} x {:.0} m, north up",
            2.0 * scene.terrain.half_extent_m,
            2.0 * scene.terrain.half_extent_m
        ),
    ] {
        canvas.text(x0, y, &line, 1, WHITE);
        y += 12.0;
    }
    y += 10.0;
    let markers: [(&str, Rgba); 6] = [
        ("target (victim)", TARGET),
        ("cue", CUE),
        ("clutter (confusable)", CLUTTER),
        ("entry", ENTRY),
        ("spawn", SPAWN),
        ("search disk", WHITE),
    ];
    for (name, c) in markers {
        canvas.ring(Vec2::new(x0 + 6.0, y + 4.0), 5.0, c, 2.0);
        canvas.text(x0 + 18.0, y, name, 1, WHITE);
        y += 14.0;
    }
    y += 8.0;
    let mut used: Vec<Material> = Vec::new();
    for part in scene.entities.iter().flat_map(|e| &e.parts) {
        if !used.contains(&part.material) {
            used.push(part.material);
        }
    }
    for m in used {
        canvas.rect(x0, y, 12.0, 9.0, material_colour(m));
        canvas.text(
            x0 + 18.0,
            y + 1.0,
            &format!("{m:?}").to_lowercase(),
            1,
            WHITE,
        );
        y += 13.0;
    }
}

/// Draws the map and writes it as a PNG.
pub fn save_png(scene: &Scene, path: &Path) -> Result<()> {
    render(scene)?.save_png(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square() {
        let hull = convex_hull(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(0.5, 0.5),
        ]);
        assert_eq!(hull.len(), 4);
    }
}
