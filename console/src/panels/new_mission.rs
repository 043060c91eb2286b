//! The new-mission dialog: tier, seed and method, and Start.

use egui::{Align2, Vec2 as UiVec2};

use heroic_engine::agent::Method;
use heroic_engine::scene::Tier;

use crate::panels::PanelCtx;
use crate::sim::SimCommand;
use crate::snapshot::MissionSpec;

/// The new-mission dialog's draft.
#[derive(Clone, Copy, Debug)]
pub struct NewMission {
    /// Whether the dialog is open.
    pub open: bool,
    /// The draft.
    pub spec: MissionSpec,
}

impl NewMission {
    /// Draws the dialog when open; Start asks for the drafted mission.
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        let mut start = None;
        let mut open = self.open;
        egui::Window::new("New mission")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .anchor(Align2::CENTER_CENTER, UiVec2::ZERO)
            .show(ui.ctx(), |ui| {
                egui::Grid::new("new-mission")
                    .num_columns(2)
                    .show(ui, |ui| {
                        ui.label("tier");
                        egui::ComboBox::from_id_salt("tier")
                            .selected_text(self.spec.tier.name())
                            .show_ui(ui, |ui| {
                                for t in Tier::ALL {
                                    ui.selectable_value(&mut self.spec.tier, t, t.name());
                                }
                            });
                        ui.end_row();
                        ui.label("seed");
                        ui.add(
                            egui::DragValue::new(&mut self.spec.seed).range(0..=u32::MAX as u64),
                        );
                        ui.end_row();
                        ui.label("method");
                        egui::ComboBox::from_id_salt("method")
                            .selected_text(self.spec.method.name())
                            .show_ui(ui, |ui| {
                                for m in Method::ALL {
                                    ui.selectable_value(&mut self.spec.method, m, m.name());
                                }
                            });
                        ui.end_row();
                    });
                if ui.button("Start").clicked() {
                    start = Some(self.spec);
                }
            });
        self.open = open && start.is_none();
        if let Some(spec) = start {
            ctx.send(SimCommand::New(spec));
        }
    }
}
