//! Belief heatmaps per robot over the search disk, north up: the posterior P(c), the
//! log-odds grid (negative evidence) and the bearing rays, each with a legend.

use egui::{Align2, Color32, FontId, Pos2, Rect, Stroke, Vec2 as UiVec2};
use glam::Vec2;

use crate::colours;
use crate::panels::PanelCtx;
use crate::snapshot::{BeliefView, RobotView};

/// Which belief layer the maps show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Layer {
    /// The normalized posterior.
    #[default]
    Posterior,
    /// The log-odds grid: negative evidence blue.
    Negative,
    /// Bearing rays of every track over the posterior.
    Rays,
}

struct Map {
    posterior: egui::TextureHandle,
    negative: egui::TextureHandle,
    view: BeliefView,
}

/// The heatmaps' textures and choices.
#[derive(Default)]
pub struct Heatmaps {
    maps: [Option<Map>; 2],
    /// The layer shown.
    pub layer: Layer,
    updates: u64,
}

impl Heatmaps {
    /// Takes new pictures from a snapshot.
    pub fn update(&mut self, ctx: &egui::Context, views: Box<[BeliefView; 2]>) {
        self.updates += 1;
        let [a, b] = *views;
        for (i, mut view) in [a, b].into_iter().enumerate() {
            let posterior = std::mem::take(&mut view.posterior);
            let negative = std::mem::take(&mut view.negative);
            let options = egui::TextureOptions::NEAREST;
            match &mut self.maps[i] {
                Some(map) => {
                    map.posterior.set(posterior, options);
                    map.negative.set(negative, options);
                    map.view = view;
                }
                None => {
                    self.maps[i] = Some(Map {
                        posterior: ctx.load_texture(format!("posterior-{i}"), posterior, options),
                        negative: ctx.load_texture(format!("negative-{i}"), negative, options),
                        view,
                    });
                }
            }
        }
    }

    /// Forgets the last mission's maps.
    pub fn clear(&mut self) {
        self.maps = Default::default();
    }

    /// How many times the maps were refreshed.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// The belief summary of robot `i` (for tests and the panel).
    pub fn view(&self, i: usize) -> Option<&BeliefView> {
        self.maps[i].as_ref().map(|m| &m.view)
    }

    /// Draws both maps side by side with the legend under them.
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        let robots = &ctx.state.robots;
        ui.horizontal(|ui| {
            ui.strong("Belief");
            ui.selectable_value(&mut self.layer, Layer::Posterior, "posterior");
            ui.selectable_value(&mut self.layer, Layer::Negative, "negative evidence");
            ui.selectable_value(&mut self.layer, Layer::Rays, "rays");
        });
        let legend_h = 34.0;
        let avail = ui.available_size();
        let side = ((avail.x - 12.0) / 2.0)
            .min(avail.y - legend_h - 18.0)
            .max(40.0);
        ui.horizontal(|ui| {
            for (i, name) in ["UAV", "UGV"].into_iter().enumerate() {
                ui.vertical(|ui| {
                    let colour = colours::ROBOTS[i];
                    let summary = self.maps[i].as_ref().map_or(String::new(), |m| {
                        format!(
                            " · {:.0}% of the disk seen · {} rays · {:.0}% of P unseen",
                            100.0 * m.view.observed_share,
                            m.view.rays.len(),
                            100.0 * m.view.unobserved_share
                        )
                    });
                    ui.label(
                        egui::RichText::new(format!("{name}{summary}"))
                            .color(colour)
                            .small(),
                    );
                    let (rect, _) =
                        ui.allocate_exact_size(UiVec2::splat(side), egui::Sense::hover());
                    self.draw_map(ui, rect, i, robots);
                });
            }
        });
        self.legend(ui);
    }

    fn draw_map(&self, ui: &egui::Ui, rect: Rect, i: usize, robots: &[RobotView; 2]) {
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 2.0, Color32::from_rgb(24, 26, 30));
        let Some(map) = &self.maps[i] else {
            painter.text(
                rect.center(),
                Align2::CENTER_CENTER,
                "no belief yet",
                FontId::proportional(12.0),
                Color32::GRAY,
            );
            return;
        };
        let v = &map.view;
        let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
        let (texture, tint) = match self.layer {
            Layer::Posterior => (&map.posterior, Color32::WHITE),
            Layer::Negative => (&map.negative, Color32::WHITE),
            Layer::Rays => (&map.posterior, Color32::from_gray(110)),
        };
        painter.image(texture.id(), rect, uv, tint);
        // World metres to the map: x east, y north (up).
        let to_screen = |p: Vec2| {
            let f = (p - v.origin_m) / v.extent_m.max(1e-3);
            Pos2::new(
                rect.left() + f.x * rect.width(),
                rect.bottom() - f.y * rect.height(),
            )
        };
        let px_per_m = rect.width() / v.extent_m.max(1e-3);
        painter.circle_stroke(
            to_screen(v.centre_m),
            v.radius_m * px_per_m,
            Stroke::new(1.0, Color32::from_white_alpha(120)),
        );
        if self.layer == Layer::Rays {
            let reach = 2.0 * v.radius_m;
            for (origin, dir, confidence) in &v.rays {
                let a = to_screen(*origin);
                let b = to_screen(*origin + *dir * reach);
                let alpha = (40.0 + 200.0 * confidence.clamp(0.0, 1.0)) as u8;
                painter.line_segment(
                    [a, b],
                    Stroke::new(1.0, Color32::from_rgba_unmultiplied(255, 235, 80, alpha)),
                );
            }
        }
        for lead in &robots[i].leads_m {
            painter.circle_stroke(to_screen(*lead), 4.0, Stroke::new(1.5, colours::LEAD));
        }
        for (robot, colour) in robots.iter().zip(colours::ROBOTS) {
            painter.circle_filled(to_screen(robot.position_m.truncate()), 3.5, colour);
        }
    }

    fn legend(&self, ui: &mut egui::Ui) {
        let (rect, _) = ui.allocate_exact_size(
            UiVec2::new(ui.available_width().min(360.0), 30.0),
            egui::Sense::hover(),
        );
        let painter = ui.painter_at(rect);
        let bar = Rect::from_min_size(rect.min, UiVec2::new(rect.width(), 10.0));
        let n = 64;
        for k in 0..n {
            let t = k as f32 / (n - 1) as f32;
            let colour = match self.layer {
                Layer::Posterior | Layer::Rays => colours::sequential(t),
                Layer::Negative => colours::diverging(2.0 * t - 1.0),
            };
            let x0 = bar.left() + bar.width() * k as f32 / n as f32;
            let x1 = bar.left() + bar.width() * (k + 1) as f32 / n as f32;
            painter.rect_filled(
                Rect::from_min_max(Pos2::new(x0, bar.top()), Pos2::new(x1, bar.bottom())),
                0.0,
                colour,
            );
        }
        let max = self
            .maps
            .iter()
            .flatten()
            .map(|m| m.view.posterior_max)
            .fold(0.0_f32, f32::max);
        let (left, mid, right) = match self.layer {
            Layer::Posterior => (
                format!("{:.1e} or less", max / 1000.0),
                "posterior P(c), log scale".to_string(),
                format!("{max:.1e} (max)"),
            ),
            Layer::Negative => (
                "log-odds -4 (ruled out)".to_string(),
                "0 prior · grey unobserved".to_string(),
                "+4 (evidence)".to_string(),
            ),
            Layer::Rays => (
                "posterior (dimmed)".to_string(),
                "yellow: bearing rays, brighter = more confident".to_string(),
                String::new(),
            ),
        };
        let y = bar.bottom() + 2.0;
        let font = FontId::proportional(10.5);
        let c = Color32::LIGHT_GRAY;
        painter.text(
            Pos2::new(bar.left(), y),
            Align2::LEFT_TOP,
            left,
            font.clone(),
            c,
        );
        painter.text(
            Pos2::new(bar.center().x, y),
            Align2::CENTER_TOP,
            mid,
            font.clone(),
            c,
        );
        painter.text(Pos2::new(bar.right(), y), Align2::RIGHT_TOP, right, font, c);
    }
}
