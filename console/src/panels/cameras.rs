//! Both robots' camera feeds: the rendered colour (or the depth, colour-mapped) with the
//! detector's boxes: the goal class on a real target, goal-class phantoms and context
//! objects in three colours.

use egui::{Align2, Color32, FontId, Pos2, Rect, Stroke, StrokeKind, Vec2 as UiVec2};

use heroic_engine::mission::Mode;

use crate::colours;
use crate::panels::PanelCtx;
use crate::snapshot::{BoxKind, BoxView, CameraView};

/// Which picture a feed shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Layer {
    /// The colour frame.
    #[default]
    Colour,
    /// The depth frame, colour-mapped.
    Depth,
}

/// The feeds' textures and choices.
#[derive(Default)]
pub struct Cameras {
    colour: [Option<egui::TextureHandle>; 2],
    depth: [Option<egui::TextureHandle>; 2],
    boxes: [Vec<BoxView>; 2],
    size_px: [[usize; 2]; 2],
    t_s: [f32; 2],
    depth_max_m: f32,
    /// Colour or depth, per robot.
    pub layer: [Layer; 2],
}

fn upload(
    ctx: &egui::Context,
    slot: &mut Option<egui::TextureHandle>,
    name: &str,
    image: egui::ColorImage,
) {
    match slot {
        Some(t) => t.set(image, egui::TextureOptions::LINEAR),
        None => *slot = Some(ctx.load_texture(name, image, egui::TextureOptions::LINEAR)),
    }
}

impl Cameras {
    /// Takes new frames from a snapshot.
    pub fn update(&mut self, ctx: &egui::Context, views: Box<[CameraView; 2]>) {
        let [a, b] = *views;
        for (i, view) in [a, b].into_iter().enumerate() {
            self.size_px[i] = view.colour.size;
            self.t_s[i] = view.t_s;
            self.depth_max_m = view.depth_max_m;
            upload(
                ctx,
                &mut self.colour[i],
                &format!("camera-{i}"),
                view.colour,
            );
            upload(ctx, &mut self.depth[i], &format!("depth-{i}"), view.depth);
            self.boxes[i] = view.boxes;
        }
    }

    /// Forgets the last mission's frames.
    pub fn clear(&mut self) {
        self.boxes = Default::default();
        self.colour = Default::default();
        self.depth = Default::default();
    }

    /// The boxes on robot `i`'s last frame.
    pub fn boxes(&self, i: usize) -> &[BoxView] {
        &self.boxes[i]
    }

    /// Draws both feeds, stacked (lite mode has none to show).
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        ui.strong("Camera feeds");
        if ctx
            .state
            .info
            .as_ref()
            .is_some_and(|i| i.mode == Mode::Lite)
        {
            ui.label("Lite mode: the analytic detector has no rendered frames to show.");
            return;
        }
        legend(ui);
        for (i, name) in ["UAV", "UGV"].into_iter().enumerate() {
            self.feed_header(ui, i, name);
            self.feed(ui, i);
        }
    }

    /// Robot `i`'s name, its colour/depth choice and its box counts.
    fn feed_header(&mut self, ui: &mut egui::Ui, i: usize, name: &str) {
        ui.horizontal(|ui| {
            ui.label(egui::RichText::new(name).color(colours::ROBOTS[i]).strong());
            ui.selectable_value(&mut self.layer[i], Layer::Colour, "colour");
            ui.selectable_value(&mut self.layer[i], Layer::Depth, "depth");
            let goal = self.boxes[i]
                .iter()
                .filter(|b| b.kind != BoxKind::Other)
                .count();
            ui.label(
                egui::RichText::new(format!(
                    "t {:.0} s · {} boxes, {} goal-class",
                    self.t_s[i],
                    self.boxes[i].len(),
                    goal
                ))
                .small()
                .weak(),
            );
        });
    }

    /// Robot `i`'s picture with its boxes (and the depth scale on the depth layer).
    fn feed(&self, ui: &mut egui::Ui, i: usize) {
        let texture = match self.layer[i] {
            Layer::Colour => self.colour[i].as_ref(),
            Layer::Depth => self.depth[i].as_ref(),
        };
        let [w, h] = self.size_px[i];
        let width = ui.available_width();
        let height = if w > 0 {
            width * h as f32 / w as f32
        } else {
            width * 0.75
        };
        let (rect, _) = ui.allocate_exact_size(UiVec2::new(width, height), egui::Sense::hover());
        let painter = ui.painter_at(rect);
        super::picture(&painter, texture, rect);
        if texture.is_none() {
            painter.text(
                rect.center(),
                Align2::CENTER_CENTER,
                "waiting for the first frame",
                FontId::proportional(13.0),
                Color32::GRAY,
            );
        }
        if w > 0 {
            let s = width / w as f32;
            for b in &self.boxes[i] {
                draw_box(&painter, rect.min, s, b);
            }
        }
        if self.layer[i] == Layer::Depth {
            painter.text(
                rect.right_bottom() - UiVec2::new(4.0, 4.0),
                Align2::RIGHT_BOTTOM,
                format!(
                    "0 m (warm) … {:.0} m (cool), black: no return",
                    self.depth_max_m
                ),
                FontId::proportional(11.0),
                Color32::WHITE,
            );
        }
    }
}

/// The three box colours.
fn legend(ui: &mut egui::Ui) {
    ui.horizontal_wrapped(|ui| {
        for (colour, text) in [
            (colours::GOAL_BOX, "goal class"),
            (colours::PHANTOM_BOX, "phantom"),
            (colours::OTHER_BOX, "context object"),
        ] {
            let (swatch, _) = ui.allocate_exact_size(UiVec2::splat(10.0), egui::Sense::hover());
            ui.painter()
                .rect_stroke(swatch, 0.0, Stroke::new(2.0, colour), StrokeKind::Inside);
            ui.label(egui::RichText::new(text).small());
        }
    });
}

fn draw_box(painter: &egui::Painter, origin: Pos2, scale: f32, b: &BoxView) {
    let colour = match b.kind {
        BoxKind::Goal => colours::GOAL_BOX,
        BoxKind::Phantom => colours::PHANTOM_BOX,
        BoxKind::Other => colours::OTHER_BOX,
    };
    let [u0, v0, u1, v1] = b.rect_px;
    let rect = Rect::from_min_max(
        origin + UiVec2::new(u0, v0) * scale,
        origin + UiVec2::new(u1, v1) * scale,
    );
    painter.rect_stroke(rect, 0.0, Stroke::new(1.5, colour), StrokeKind::Outside);
    let text = match b.kind {
        BoxKind::Phantom => format!("{} {:.2} (phantom)", b.label, b.confidence),
        _ => format!("{} {:.2}", b.label, b.confidence),
    };
    painter.text(
        rect.left_top() - UiVec2::new(0.0, 1.0),
        Align2::LEFT_BOTTOM,
        text,
        FontId::proportional(10.0),
        colour,
    );
}
