//! The what-if window: both branches of a fork side by side on one synced timeline (the
//! fork point and the first divergence marked), each with its outcome and its events up to
//! the cursor, and both branches' trajectories on one top-down map.

use egui::{Align2, Color32, FontId, Pos2, RichText, Stroke, Vec2 as UiVec2};

use heroic_engine::mission::{Event, Outcome};

use crate::colours;
use crate::panels::timeline::mark_of;
use crate::panels::PanelCtx;
use crate::whatif::{BranchView, ForkView};

/// The fork window's state.
#[derive(Debug, Default)]
pub struct ForkWindow {
    /// Whether the window is open.
    pub open: bool,
    /// The synced cursor, sim seconds (`None`: at the divergence).
    pub cursor_s: Option<f32>,
    /// The fork last shown (a new one reopens the window at its divergence).
    shown_at_s: Option<f32>,
}

/// The outcome in a few words.
pub fn outcome_words(o: &Outcome) -> String {
    format!(
        "{} · T* {} · UGV {:.1} m from the victim",
        if o.success { "SUCCESS" } else { "FAILURE" },
        o.t_star_s.map_or("-".to_string(), |t| format!("{t:.1} s")),
        o.ugv_distance_m
    )
}

impl ForkWindow {
    /// Draws the window while a fork is there and the window is open.
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        let Some(fork) = ctx.state.fork.clone() else {
            return;
        };
        if self.shown_at_s != Some(fork.at_s) {
            self.shown_at_s = Some(fork.at_s);
            self.open = true;
            self.cursor_s = None;
        }
        let mut open = self.open;
        egui::Window::new("What-if fork")
            .open(&mut open)
            .default_size([900.0, 560.0])
            .show(ui.ctx(), |ui| self.body(ui, &fork));
        self.open = open;
    }

    fn body(&mut self, ui: &mut egui::Ui, fork: &ForkView) {
        let end_s = fork
            .branches
            .iter()
            .map(|b| b.outcome.ended_s)
            .fold(fork.at_s, f32::max);
        ui.label(format!(
            "At {:.1} s the operator says \"{}\". {}",
            fork.at_s,
            fork.text,
            match fork.divergence {
                Some(d) => format!(
                    "The branches share {} events and part at {:.1} s.",
                    d.index, d.t_s
                ),
                None => "The message changed nothing: the two logs are the same.".into(),
            }
        ));
        let mut cursor = self
            .cursor_s
            .unwrap_or(fork.divergence.map_or(fork.at_s, |d| d.t_s))
            .clamp(0.0, end_s);
        ui.add(
            egui::Slider::new(&mut cursor, 0.0..=end_s.max(1.0))
                .text("s (both branches)")
                .max_decimals(1),
        );
        self.cursor_s = Some(cursor);
        synced_timeline(ui, fork, cursor, end_s);
        ui.columns(2, |cols| {
            for (col, branch) in cols.iter_mut().zip(&fork.branches) {
                branch_column(col, branch, cursor);
            }
        });
        tracks_map(ui, fork, cursor);
    }
}

/// One row per branch: its marks, the fork point (yellow), the divergence (red) and the
/// cursor (white).
fn synced_timeline(ui: &mut egui::Ui, fork: &ForkView, cursor_s: f32, end_s: f32) {
    let (rect, _) = ui.allocate_exact_size(
        UiVec2::new(ui.available_width(), 44.0),
        egui::Sense::hover(),
    );
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, Color32::from_rgb(28, 30, 34));
    let span = end_s.max(1.0);
    let x_of = |t: f32| rect.left() + 4.0 + (rect.width() - 8.0) * (t / span).clamp(0.0, 1.0);
    for (row, branch) in fork.branches.iter().enumerate() {
        let top = rect.top() + 4.0 + row as f32 * 20.0;
        painter.text(
            Pos2::new(rect.left() + 6.0, top),
            Align2::LEFT_TOP,
            branch.name,
            FontId::proportional(9.0),
            Color32::GRAY,
        );
        for m in branch.events.iter().filter_map(mark_of) {
            let x = x_of(m.t_s);
            painter.line_segment(
                [Pos2::new(x, top + 6.0), Pos2::new(x, top + 18.0)],
                Stroke::new(if m.tall { 2.0 } else { 1.0 }, m.colour),
            );
        }
    }
    let vline = |t: f32, colour: Color32| {
        let x = x_of(t);
        painter.line_segment(
            [Pos2::new(x, rect.top()), Pos2::new(x, rect.bottom())],
            Stroke::new(2.0, colour),
        );
    };
    vline(fork.at_s, Color32::from_rgb(240, 200, 60));
    if let Some(d) = fork.divergence {
        vline(d.t_s, Color32::from_rgb(230, 60, 60));
    }
    vline(cursor_s, Color32::WHITE);
}

/// A branch: its outcome, then its events up to the cursor, newest first (heartbeats and
/// detector counts left out).
fn branch_column(ui: &mut egui::Ui, branch: &BranchView, cursor_s: f32) {
    ui.label(RichText::new(branch.name).strong());
    ui.label(
        RichText::new(outcome_words(&branch.outcome)).color(if branch.outcome.success {
            colours::SUCCESS
        } else {
            colours::WARNING
        }),
    );
    egui::ScrollArea::vertical()
        .id_salt(branch.name)
        .max_height(220.0)
        .show(ui, |ui| {
            for e in branch
                .events
                .iter()
                .rev()
                .filter(|e| e.t_s() <= cursor_s + 1e-3)
                .filter(|e| !matches!(e, Event::Detections { .. }))
                .filter(
                    |e| !matches!(e, Event::Message { text, .. } if text.starts_with("[POSITION]")),
                )
                .take(200)
            {
                let line = RichText::new(format!("{:7.1} s  {e}", e.t_s()))
                    .small()
                    .monospace();
                ui.add(egui::Label::new(line).truncate());
            }
        });
}

/// Both branches' paths on one top-down map, up to the cursor (the recorded branch thin,
/// the what-if branch thick; UAV and UGV in their colours).
fn tracks_map(ui: &mut egui::Ui, fork: &ForkView, cursor_s: f32) {
    let points: Vec<glam::Vec3> = fork
        .branches
        .iter()
        .flat_map(|b| b.tracks.iter().flatten().copied())
        .collect();
    if points.is_empty() {
        return;
    }
    let (min, max) = points.iter().fold(
        (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(p.truncate()), hi.max(p.truncate())),
    );
    let size = (max - min).max_element().max(1.0);
    let side = ui.available_width().min(260.0);
    let (rect, _) = ui.allocate_exact_size(UiVec2::splat(side), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, Color32::from_rgb(24, 26, 30));
    let to_screen = |p: glam::Vec3| {
        let q = (p.truncate() - min) / size;
        Pos2::new(
            rect.left() + 6.0 + q.x * (side - 12.0),
            rect.bottom() - 6.0 - q.y * (side - 12.0),
        )
    };
    let upto = cursor_s.max(0.0) as usize + 1;
    for (b, width) in fork.branches.iter().zip([1.0, 2.5]) {
        for (robot, track) in [
            heroic_engine::protocol::Sender::Uav,
            heroic_engine::protocol::Sender::Ugv,
        ]
        .iter()
        .zip(&b.tracks)
        {
            let line: Vec<Pos2> = track.iter().take(upto).map(|p| to_screen(*p)).collect();
            painter.add(egui::Shape::line(
                line,
                Stroke::new(width, colours::sender(*robot)),
            ));
        }
    }
}
