//! The live state painted over the 3D view through the orbit camera: the search disk, the
//! UAV's sweep swath, both trajectories, the R_max ring, leads, blacklisted sites,
//! committed and operator targets, each robot's goal and the robots' markers.

use egui::{Align2, Color32, FontId, Pos2, Rect, Shape, Stroke, Vec2 as UiVec2};
use glam::{Vec2, Vec3};

use heroic_engine::agent::Role;
use heroic_engine::camera::{project, CameraPose, Intrinsics};
use heroic_engine::scene::terrain::TerrainField;

use crate::colours;
use crate::snapshot::RobotView;
use crate::state::ConsoleState;

/// Where the overlays are painted: the painter, the projector and the ground's heights.
pub struct Canvas<'a> {
    /// Paints into the view's rectangle.
    pub painter: &'a egui::Painter,
    /// World to screen.
    pub pr: &'a Projector,
    /// Ground heights, for points given on the ground.
    pub ground: &'a TerrainField,
}

/// Paints every overlay, back to front; `swath` shows the UAV's sweep swath.
pub fn draw_overlays(canvas: &Canvas<'_>, state: &ConsoleState, swath: bool) {
    let Canvas {
        painter,
        pr,
        ground,
    } = *canvas;
    let [uav, ugv] = &state.robots;
    if let Some(info) = &state.info {
        let disk = &info.scene.search_disk;
        ground_circle(
            painter,
            pr,
            ground,
            disk.centre_m,
            disk.radius_m,
            Stroke::new(1.0, Color32::from_white_alpha(140)),
        );
    }
    if swath {
        sweep_swath(canvas, uav, &state.tracks[0]);
    }
    // Trajectories.
    for (track, colour) in state.tracks.iter().zip(colours::ROBOTS) {
        polyline(painter, pr, track, Stroke::new(2.0, colour));
    }
    r_max_ring(canvas, uav);
    for robot in &state.robots {
        sites(canvas, robot);
    }
    // Each robot's current goal: a thin line from the robot.
    for (robot, colour) in state.robots.iter().zip(colours::ROBOTS) {
        goal_line(canvas, robot, colour);
    }
    robot_markers(canvas, uav, ugv);
}

/// The UAV's sweep swath: a band of the sweep spacing along its ground track.
fn sweep_swath(canvas: &Canvas<'_>, uav: &RobotView, track: &[Vec3]) {
    let Some(status) = uav.status.as_ref() else {
        return;
    };
    if !(status.role == Role::Searcher && status.law.sweep_spacing_m > 0.0) {
        return;
    }
    let half = 0.5 * status.law.sweep_spacing_m;
    let fill = colours::UAV.gamma_multiply(0.18);
    for w in track.windows(2) {
        let (a, b) = (w[0].truncate(), w[1].truncate());
        let along = (b - a).normalize_or_zero();
        if along == Vec2::ZERO {
            continue;
        }
        let side = along.perp() * half;
        let corners = [a + side, b + side, b - side, a - side];
        let screen: Option<Vec<Pos2>> = corners
            .iter()
            .map(|c| canvas.pr.screen(ground_point(canvas.ground, *c, 0.2)))
            .collect();
        if let Some(points) = screen {
            canvas
                .painter
                .add(Shape::convex_polygon(points, fill, Stroke::NONE));
        }
    }
}

/// The R_max ring: the ground the UAV's detector resolves from where it flies.
fn r_max_ring(canvas: &Canvas<'_>, uav: &RobotView) {
    let Some(status) = uav.status.as_ref() else {
        return;
    };
    let footprint_m = status.law.detectable_radius_m;
    let ring = if footprint_m > 0.5 { footprint_m } else { 2.0 };
    ground_circle(
        canvas.painter,
        canvas.pr,
        canvas.ground,
        uav.position_m.truncate(),
        ring,
        Stroke::new(1.5, colours::UAV),
    );
}

/// One robot's sites: its leads, its blacklist, its committed target and the operator's
/// redirect target.
fn sites(canvas: &Canvas<'_>, robot: &RobotView) {
    let Canvas {
        painter,
        pr,
        ground,
    } = *canvas;
    for lead in &robot.leads_m {
        if let Some(p) = pr.screen(ground_point(ground, *lead, 0.5)) {
            painter.add(Shape::convex_polygon(
                vec![
                    p + UiVec2::new(0.0, -6.0),
                    p + UiVec2::new(6.0, 0.0),
                    p + UiVec2::new(0.0, 6.0),
                    p + UiVec2::new(-6.0, 0.0),
                ],
                colours::LEAD,
                Stroke::new(1.0, Color32::BLACK),
            ));
        }
    }
    for site in &robot.blacklist_m {
        if let Some(p) = pr.screen(ground_point(ground, *site, 0.5)) {
            cross(painter, p, 5.0, Stroke::new(2.0, colours::BLACKLIST));
        }
    }
    let Some(status) = robot.status.as_ref() else {
        return;
    };
    if let Some(c) = status.committed_xy_m {
        if let Some(p) = pr.screen(ground_point(ground, c, 0.5)) {
            painter.circle_stroke(p, 10.0, Stroke::new(2.5, colours::SUCCESS));
            label(
                painter,
                p + UiVec2::new(12.0, 0.0),
                Align2::LEFT_CENTER,
                "committed",
                colours::SUCCESS,
            );
        }
    }
    if let Some(r) = status.redirect_xy_m {
        if let Some(p) = pr.screen(ground_point(ground, r, 0.5)) {
            cross(painter, p, 8.0, Stroke::new(3.0, colours::REDIRECT));
            label(
                painter,
                p + UiVec2::new(10.0, 4.0),
                Align2::LEFT_TOP,
                "operator",
                colours::REDIRECT,
            );
        }
    }
}

/// A robot's current goal: a dashed line from the robot to a ring on the ground.
fn goal_line(canvas: &Canvas<'_>, robot: &RobotView, colour: Color32) {
    let Some(goal) = robot.status.as_ref().and_then(|s| s.goal_xy_m) else {
        return;
    };
    let from = robot.position_m;
    let to = ground_point(canvas.ground, goal, 0.5);
    if let (Some(a), Some(b)) = (canvas.pr.screen(from), canvas.pr.screen(to)) {
        canvas.painter.add(Shape::dashed_line(
            &[a, b],
            Stroke::new(1.5, colour.gamma_multiply(0.8)),
            6.0,
            4.0,
        ));
        canvas
            .painter
            .circle_stroke(b, 4.0, Stroke::new(1.5, colour));
    }
}

/// Both robots' markers, the UAV's with a stalk down to the ground that shows its height.
fn robot_markers(canvas: &Canvas<'_>, uav: &RobotView, ugv: &RobotView) {
    let Canvas {
        painter,
        pr,
        ground,
    } = *canvas;
    if let Some(p) = pr.screen(ugv.position_m + Vec3::Z * 0.5) {
        marker(painter, p, colours::UGV, "UGV");
    }
    if let Some(p) = pr.screen(uav.position_m) {
        if let Some(g) = pr.screen(ground_point(ground, uav.position_m.truncate(), 0.0)) {
            painter.line_segment([p, g], Stroke::new(1.0, colours::UAV.gamma_multiply(0.6)));
        }
        marker(painter, p, colours::UAV, "UAV");
    }
}

/// A small label beside a site.
fn label(painter: &egui::Painter, at: Pos2, anchor: Align2, text: &str, colour: Color32) {
    painter.text(at, anchor, text, FontId::proportional(12.0), colour);
}

/// World points to screen points through the orbit camera.
pub struct Projector {
    pose: CameraPose,
    intrinsics: Intrinsics,
    rect: Rect,
}

impl Projector {
    /// A projector through `pose` and `intrinsics` onto `rect`.
    pub fn new(pose: CameraPose, intrinsics: Intrinsics, rect: Rect) -> Self {
        Self {
            pose,
            intrinsics,
            rect,
        }
    }

    /// The screen point of a world point, if in front of the camera.
    pub fn screen(&self, p: Vec3) -> Option<Pos2> {
        let (px, _) = project(&self.pose, &self.intrinsics, p)?;
        let s = self.rect.width() / self.intrinsics.width_px as f32;
        let q = self.rect.min + UiVec2::new(px.x * s, px.y * s);
        // Far outside the view: not worth a segment (and keeps tessellation sane).
        self.rect.expand(2000.0).contains(q).then_some(q)
    }
}

fn ground_point(ground: &TerrainField, p: Vec2, lift_m: f32) -> Vec3 {
    p.extend(ground.height_at(p) + lift_m)
}

fn polyline(painter: &egui::Painter, pr: &Projector, points: &[Vec3], stroke: Stroke) {
    for w in points.windows(2) {
        if let (Some(a), Some(b)) = (pr.screen(w[0]), pr.screen(w[1])) {
            painter.line_segment([a, b], stroke);
        }
    }
}

fn ground_circle(
    painter: &egui::Painter,
    pr: &Projector,
    ground: &TerrainField,
    centre: Vec2,
    radius_m: f32,
    stroke: Stroke,
) {
    let n = 64;
    let points: Vec<Vec3> = (0..=n)
        .map(|k| {
            let a = k as f32 / n as f32 * std::f32::consts::TAU;
            ground_point(ground, centre + radius_m * Vec2::new(a.cos(), a.sin()), 0.3)
        })
        .collect();
    polyline(painter, pr, &points, stroke);
}

fn marker(painter: &egui::Painter, at: Pos2, colour: Color32, text: &str) {
    painter.circle_filled(at, 6.0, colour);
    painter.circle_stroke(at, 6.0, Stroke::new(1.5, Color32::BLACK));
    painter.text(
        at + UiVec2::new(9.0, -9.0),
        Align2::LEFT_BOTTOM,
        text,
        FontId::proportional(13.0),
        colour,
    );
}

fn cross(painter: &egui::Painter, at: Pos2, r: f32, stroke: Stroke) {
    painter.line_segment([at - UiVec2::splat(r), at + UiVec2::splat(r)], stroke);
    painter.line_segment([at + UiVec2::new(-r, r), at + UiVec2::new(r, -r)], stroke);
}
