//! The console's panels, one file each. Every panel has the one signature
//! `fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>)`: it reads the console's state
//! from [`PanelCtx`] and gives commands through [`PanelCtx::send`].

pub mod banner;
pub mod cameras;
pub mod context;
pub mod fork;
pub mod heatmaps;
pub mod log;
pub mod new_mission;
pub mod operator;
pub mod roles;
pub mod scene_view;
pub mod timeline;
pub mod top_bar;

pub use context::{CommandSink, PanelCtx, UiCommand};

/// Background of a picture that has not arrived yet.
pub const EMPTY_PICTURE: egui::Color32 = egui::Color32::from_rgb(30, 34, 40);

/// Draws a whole texture into `rect`, or the empty background without one.
pub fn picture(painter: &egui::Painter, texture: Option<&egui::TextureHandle>, rect: egui::Rect) {
    match texture {
        Some(t) => {
            let uv = egui::Rect::from_min_max(egui::Pos2::ZERO, egui::Pos2::new(1.0, 1.0));
            painter.image(t.id(), rect, uv, egui::Color32::WHITE);
        }
        None => {
            painter.rect_filled(rect, 0.0, EMPTY_PICTURE);
        }
    }
}
