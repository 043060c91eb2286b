//! The banners under the top bar: a component's error (the mission pauses, the log is
//! kept) and the mission's outcome.

use egui::{Color32, RichText};

use heroic_engine::mission::Outcome;

use crate::panels::PanelCtx;

/// The banner panel (it keeps no state of its own).
#[derive(Debug, Default)]
pub struct Banner;

impl Banner {
    /// Draws the error banner and the outcome banner, each when there is one.
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        if let Some(e) = ctx.state.error.as_deref() {
            error_banner(ui, e);
        }
        if let Some(o) = ctx.state.outcome.as_ref() {
            outcome_banner(ui, o);
        }
    }
}

/// A component failed: what, and that the log is kept.
fn error_banner(ui: &mut egui::Ui, e: &str) {
    egui::Frame::new()
        .fill(Color32::from_rgb(90, 20, 20))
        .inner_margin(6.0)
        .show(ui, |ui| {
            ui.label(RichText::new(e).color(Color32::WHITE).strong());
            ui.label(
                RichText::new("The message log and the state so far are kept.")
                    .color(Color32::WHITE),
            );
        });
}

/// Success with T* and the final distances, or the budget spent.
fn outcome_banner(ui: &mut egui::Ui, o: &Outcome) {
    let (fill, text) = if o.success {
        (
            Color32::from_rgb(20, 80, 40),
            format!(
                "SUCCESS: both robots held the victim's radii for the dwell; T* = {:.1} s \
                 (UAV {:.1} m, UGV {:.1} m from the victim)",
                o.t_star_s.unwrap_or(o.ended_s),
                o.uav_distance_m,
                o.ugv_distance_m
            ),
        )
    } else {
        (
            Color32::from_rgb(90, 50, 10),
            format!(
                "NOT FOUND within the {:.0} s budget (UAV {:.1} m, UGV {:.1} m from the victim)",
                o.ended_s, o.uav_distance_m, o.ugv_distance_m
            ),
        )
    };
    egui::Frame::new()
        .fill(fill)
        .inner_margin(6.0)
        .show(ui, |ui| {
            ui.label(RichText::new(text).color(Color32::WHITE).strong());
        });
}
