//! The 3D scene view: the project's own wgpu renderer draws the scene from an orbit camera
//! into an egui texture (only when the camera or the mission changes: the scene is static),
//! and the live state is painted over it by projecting world points through the same
//! camera: both robots, their trajectories, the R_max ring and sweep swath, leads,
//! blacklisted sites, committed targets and the operator's redirect target.

use std::sync::Arc;

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, Vec2 as UiVec2};
use glam::{Vec2, Vec3};

use heroic_engine::agent::Role;
use heroic_engine::camera::{project, CameraPose, Intrinsics};
use heroic_engine::render::{Gpu, RenderConfig, Renderer};
use heroic_engine::scene::terrain::TerrainField;

use crate::colours;
use crate::snapshot::{MissionInfo, RobotView};

/// Offscreen resolution of the view.
const VIEW_W: u32 = 960;
const VIEW_H: u32 = 600;
/// Vertical field of view, degrees.
const VIEW_FOV_DEG: f32 = 50.0;

/// Where the orbit camera is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// The point looked at, world frame, metres.
    pub target_m: Vec3,
    /// Azimuth of the eye around the target, radians.
    pub yaw_rad: f32,
    /// Elevation of the eye above the target, radians.
    pub pitch_rad: f32,
    /// Eye-to-target distance, metres.
    pub distance_m: f32,
}

impl Orbit {
    /// A view of the whole search disk from the south-west.
    pub fn overview(centre_m: Vec3, radius_m: f32) -> Self {
        Self {
            target_m: centre_m,
            yaw_rad: -2.2,
            pitch_rad: 0.75,
            distance_m: (radius_m * 2.4).clamp(30.0, 900.0),
        }
    }

    /// The camera pose (OpenCV frame) of this orbit.
    pub fn pose(&self) -> CameraPose {
        let (sp, cp) = self.pitch_rad.sin_cos();
        let (sy, cy) = self.yaw_rad.sin_cos();
        let eye = self.target_m + self.distance_m * Vec3::new(cp * cy, cp * sy, sp);
        CameraPose::from_yaw_decline(eye, self.yaw_rad + std::f32::consts::PI, self.pitch_rad)
    }
}

/// The view's intrinsics.
pub fn view_intrinsics() -> Intrinsics {
    let fy = 0.5 * VIEW_H as f32 / (0.5 * VIEW_FOV_DEG.to_radians()).tan();
    Intrinsics {
        width_px: VIEW_W,
        height_px: VIEW_H,
        fx_px: fy,
        fy_px: fy,
        cx_px: 0.5 * VIEW_W as f32,
        cy_px: 0.5 * VIEW_H as f32,
    }
}

/// The 3D view's state.
pub struct SceneView {
    gpu: Option<Gpu>,
    renderer: Option<Renderer>,
    texture: Option<egui::TextureHandle>,
    /// The orbit camera.
    pub orbit: Orbit,
    rendered: Option<(u64, Orbit)>,
    mission_id: u64,
    /// The mission's ground, for placing overlays (flat until a mission arrives).
    ground: TerrainField,
    error: Option<String>,
    /// Draw the sweep swath along the UAV's track.
    pub show_swath: bool,
}

impl SceneView {
    /// A view that renders on `gpu` (none: overlays only).
    pub fn new(gpu: Option<Gpu>) -> Self {
        Self {
            gpu,
            renderer: None,
            texture: None,
            orbit: Orbit::overview(Vec3::ZERO, 60.0),
            rendered: None,
            mission_id: 0,
            ground: TerrainField::default(),
            error: None,
            show_swath: true,
        }
    }

    /// Uploads a new mission's scene and resets the camera.
    pub fn set_mission(&mut self, info: &MissionInfo) {
        self.mission_id = info.id;
        self.ground = info.scene.terrain.field();
        let disk = &info.scene.search_disk;
        let ground = self.ground.height_at(disk.centre_m);
        self.orbit = Orbit::overview(disk.centre_m.extend(ground), disk.radius_m);
        self.rendered = None;
        self.renderer = None;
        self.error = None;
        if let Some(gpu) = &self.gpu {
            let config = RenderConfig {
                intrinsics: view_intrinsics(),
                ..RenderConfig::default()
            };
            match Renderer::new(&gpu.device, &gpu.queue, &info.scene, config) {
                Ok(r) => self.renderer = Some(r),
                Err(e) => self.error = Some(format!("3D view: {e}")),
            }
        }
    }

    fn render_if_needed(&mut self, ctx: &egui::Context) {
        let key = (self.mission_id, self.orbit);
        if self.rendered == Some(key) {
            return;
        }
        let Some(renderer) = self.renderer.as_mut() else {
            return;
        };
        match renderer.render(&[self.orbit.pose()]) {
            Ok(frames) => {
                if let Some(frame) = frames.first() {
                    let image = egui::ColorImage::from_rgba_unmultiplied(
                        [frame.width() as usize, frame.height() as usize],
                        &frame.colour_rgba8,
                    );
                    match &mut self.texture {
                        Some(t) => t.set(image, egui::TextureOptions::LINEAR),
                        None => {
                            self.texture = Some(ctx.load_texture(
                                "scene-view",
                                image,
                                egui::TextureOptions::LINEAR,
                            ));
                        }
                    }
                }
                self.rendered = Some(key);
            }
            Err(e) => {
                self.error = Some(format!("3D view: {e}"));
                self.rendered = Some(key);
            }
        }
    }

    /// Draws the view into the available space.
    pub fn ui(&mut self, ui: &mut egui::Ui, state: &ViewState<'_>) {
        ui.horizontal(|ui| {
            ui.strong("3D view");
            if ui.small_button("overview").clicked() {
                if let Some(info) = state.info {
                    let disk = &info.scene.search_disk;
                    let ground = self.ground.height_at(disk.centre_m);
                    self.orbit = Orbit::overview(disk.centre_m.extend(ground), disk.radius_m);
                }
            }
            if ui.small_button("follow UAV").clicked() {
                self.follow(state.robots[0].position_m, 45.0);
            }
            if ui.small_button("follow UGV").clicked() {
                self.follow(state.robots[1].position_m, 25.0);
            }
            ui.checkbox(&mut self.show_swath, "swath");
            ui.label(
                egui::RichText::new("drag: orbit · right-drag: pan · scroll: zoom")
                    .small()
                    .weak(),
            );
        });
        let avail = ui.available_size();
        let aspect = VIEW_W as f32 / VIEW_H as f32;
        let size = if avail.x / avail.y.max(1.0) > aspect {
            UiVec2::new(avail.y * aspect, avail.y)
        } else {
            UiVec2::new(avail.x, avail.x / aspect)
        };
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        self.handle_input(ui, &response);
        self.render_if_needed(ui.ctx());
        let painter = ui.painter_at(rect);
        let texture = self.texture.as_ref().filter(|_| self.renderer.is_some());
        super::picture(&painter, texture, rect);
        if let Some(e) = &self.error {
            painter.text(
                rect.left_top() + UiVec2::new(8.0, 8.0),
                Align2::LEFT_TOP,
                e,
                FontId::proportional(13.0),
                colours::ERROR,
            );
        }
        let projector = Projector {
            pose: self.orbit.pose(),
            intrinsics: view_intrinsics(),
            rect,
        };
        draw_overlays(&painter, &projector, &self.ground, state, self.show_swath);
    }

    fn follow(&mut self, p: Vec3, distance_m: f32) {
        self.orbit.target_m = p;
        self.orbit.distance_m = distance_m;
    }

    fn handle_input(&mut self, ui: &egui::Ui, response: &egui::Response) {
        let d = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Primary) {
            self.orbit.yaw_rad -= d.x * 0.008;
            self.orbit.pitch_rad = (self.orbit.pitch_rad + d.y * 0.006).clamp(0.08, 1.55);
        }
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            let pose = self.orbit.pose();
            let right = pose.world_from_camera.matrix3.x_axis;
            let forward = pose.forward();
            let forward_flat = Vec3::new(forward.x, forward.y, 0.0).normalize_or_zero();
            let k = self.orbit.distance_m * 0.0015;
            self.orbit.target_m += Vec3::from(right) * (-d.x * k) + forward_flat * (d.y * k);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.orbit.distance_m =
                    (self.orbit.distance_m * (-scroll * 0.003).exp()).clamp(4.0, 1500.0);
            }
        }
        if response.double_clicked() {
            self.orbit.pitch_rad = 1.5;
        }
    }
}

/// What the overlays show.
pub struct ViewState<'a> {
    /// The mission.
    pub info: Option<&'a Arc<MissionInfo>>,
    /// UAV then UGV.
    pub robots: &'a [RobotView; 2],
    /// Trajectories, UAV then UGV.
    pub tracks: &'a [Vec<Vec3>; 2],
}

/// World points to screen points through the orbit camera.
pub struct Projector {
    pose: CameraPose,
    intrinsics: Intrinsics,
    rect: Rect,
}

impl Projector {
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

fn draw_overlays(
    painter: &egui::Painter,
    pr: &Projector,
    ground: &TerrainField,
    state: &ViewState<'_>,
    swath: bool,
) {
    let [uav, ugv] = state.robots;
    if let Some(info) = state.info {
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
    // The UAV's sweep swath: a band of the sweep spacing along its ground track.
    if swath && uav.role == Some(Role::Searcher) && uav.spacing_m > 0.0 {
        let half = 0.5 * uav.spacing_m;
        let fill = colours::UAV.gamma_multiply(0.18);
        for w in state.tracks[0].windows(2) {
            let (a, b) = (w[0].truncate(), w[1].truncate());
            let along = (b - a).normalize_or_zero();
            if along == Vec2::ZERO {
                continue;
            }
            let side = along.perp() * half;
            let corners = [a + side, b + side, b - side, a - side];
            let screen: Option<Vec<Pos2>> = corners
                .iter()
                .map(|c| pr.screen(ground_point(ground, *c, 0.2)))
                .collect();
            if let Some(points) = screen {
                painter.add(Shape::convex_polygon(points, fill, Stroke::NONE));
            }
        }
    }
    // Trajectories.
    for (track, colour) in state.tracks.iter().zip(colours::ROBOTS) {
        polyline(painter, pr, track, Stroke::new(2.0, colour));
    }
    // The R_max ring: the ground the UAV's detector resolves from where it flies.
    if uav.role.is_some() {
        let ring = if uav.footprint_m > 0.5 {
            uav.footprint_m
        } else {
            2.0
        };
        ground_circle(
            painter,
            pr,
            ground,
            uav.position_m.truncate(),
            ring,
            Stroke::new(1.5, colours::UAV),
        );
    }
    for robot in state.robots {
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
        if let Some(c) = robot.committed_m {
            if let Some(p) = pr.screen(ground_point(ground, c, 0.5)) {
                painter.circle_stroke(p, 10.0, Stroke::new(2.5, colours::SUCCESS));
                painter.text(
                    p + UiVec2::new(12.0, 0.0),
                    Align2::LEFT_CENTER,
                    "committed",
                    FontId::proportional(12.0),
                    colours::SUCCESS,
                );
            }
        }
        if let Some(r) = robot.redirect_m {
            if let Some(p) = pr.screen(ground_point(ground, r, 0.5)) {
                cross(painter, p, 8.0, Stroke::new(3.0, colours::REDIRECT));
                painter.text(
                    p + UiVec2::new(10.0, 4.0),
                    Align2::LEFT_TOP,
                    "operator",
                    FontId::proportional(12.0),
                    colours::REDIRECT,
                );
            }
        }
    }
    // Each robot's current goal: a thin line from the robot.
    for (robot, colour) in state.robots.iter().zip(colours::ROBOTS) {
        if let Some(goal) = robot.goal_m {
            let from = robot.position_m;
            let to = ground_point(ground, goal, 0.5);
            if let (Some(a), Some(b)) = (pr.screen(from), pr.screen(to)) {
                painter.add(Shape::dashed_line(
                    &[a, b],
                    Stroke::new(1.5, colour.gamma_multiply(0.8)),
                    6.0,
                    4.0,
                ));
                painter.circle_stroke(b, 4.0, Stroke::new(1.5, colour));
            }
        }
    }
    if let Some(p) = pr.screen(ugv.position_m + Vec3::Z * 0.5) {
        marker(painter, p, colours::UGV, "UGV");
    }
    if let Some(p) = pr.screen(uav.position_m) {
        // A stalk down to the ground shows the UAV's height.
        if let Some(g) = pr.screen(ground_point(ground, uav.position_m.truncate(), 0.0)) {
            painter.line_segment([p, g], Stroke::new(1.0, colours::UAV.gamma_multiply(0.6)));
        }
        marker(painter, p, colours::UAV, "UAV");
    }
}
