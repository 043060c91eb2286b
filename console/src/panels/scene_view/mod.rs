//! The 3D scene view: the project's own wgpu renderer draws the scene from an orbit camera
//! into an egui texture (only when the camera or the mission changes: the scene is static),
//! and the live state is painted over it by projecting world points through the same
//! camera ([`overlays`]): both robots, their trajectories, the R_max ring and sweep swath,
//! leads, blacklisted sites, committed targets and the operator's redirect target.

pub mod overlays;

use egui::{Align2, FontId, Sense, Vec2 as UiVec2};
use glam::Vec3;

use heroic_engine::camera::{CameraPose, Intrinsics};
use heroic_engine::render::{Gpu, RenderConfig, Renderer};
use heroic_engine::scene::terrain::TerrainField;

use crate::colours;
use crate::panels::PanelCtx;
use crate::snapshot::MissionInfo;
use overlays::{draw_overlays, Canvas, Projector};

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
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        let state = ctx.state;
        ui.horizontal(|ui| {
            ui.strong("3D view");
            if ui.small_button("overview").clicked() {
                if let Some(info) = &state.info {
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
        let projector = Projector::new(self.orbit.pose(), view_intrinsics(), rect);
        let canvas = Canvas {
            painter: &painter,
            pr: &projector,
            ground: &self.ground,
        };
        draw_overlays(&canvas, state, self.show_swath);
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
