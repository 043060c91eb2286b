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
                    .show(ui, |ui| self.draft_ui(ui));
                if ui.button("Start").clicked() {
                    start = Some(self.spec);
                }
            });
        self.open = open && start.is_none();
        if let Some(spec) = start {
            ctx.send(SimCommand::New(spec));
        }
    }

    /// The draft's rows: tier, seed, method.
    fn draft_ui(&mut self, ui: &mut egui::Ui) {
        choice(ui, "tier", &mut self.spec.tier, Tier::ALL, Tier::name);
        ui.label("seed");
        ui.add(egui::DragValue::new(&mut self.spec.seed).range(0..=u32::MAX as u64));
        ui.end_row();
        choice(
            ui,
            "method",
            &mut self.spec.method,
            Method::ALL,
            Method::name,
        );
    }
}

/// A grid row: `label` and a combo box choosing `value` among `all`, each shown by `name`.
fn choice<T: Copy + PartialEq, const N: usize>(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut T,
    all: [T; N],
    name: fn(T) -> &'static str,
) {
    ui.label(label);
    egui::ComboBox::from_id_salt(label)
        .selected_text(name(*value))
        .show_ui(ui, |ui| {
            for option in all {
                ui.selectable_value(value, option, name(option));
            }
        });
    ui.end_row();
}
