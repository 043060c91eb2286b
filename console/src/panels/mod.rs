//! The console's panels, one file each.

pub mod cameras;
pub mod controls;
pub mod heatmaps;
pub mod log;
pub mod roles;
pub mod scene_view;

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
