//! Clock controls (play, pause, step, speed), the timeline with event marks, the outcome
//! banner and the new-mission dialog.

use egui::{Align2, Color32, FontId, Pos2, RichText, Stroke, Vec2 as UiVec2};

use heroic_engine::agent::{AgentEvent, Method};
use heroic_engine::mission::{Event, Outcome};
use heroic_engine::scene::Tier;

use crate::colours;
use crate::panels::log::{decision_text, line_of};
use crate::sim::SimCommand;
use crate::snapshot::MissionSpec;

/// What the top bar shows.
pub struct ClockState {
    /// Sim time, seconds.
    pub t_s: f32,
    /// Budget, seconds.
    pub budget_s: f32,
    /// Whether the clock runs.
    pub playing: bool,
    /// Speed the simulation kept up.
    pub achieved_speed: f32,
    /// UI frames per second.
    pub ui_fps: f32,
    /// Whether the mission has ended.
    pub done: bool,
}

/// The top bar; returns the commands the operator gave.
pub fn top_bar(
    ui: &mut egui::Ui,
    clock: &ClockState,
    speed: &mut f32,
    dialog_open: &mut bool,
    save_log: &mut bool,
    title: &str,
) -> Vec<SimCommand> {
    let mut out = Vec::new();
    ui.horizontal(|ui| {
        ui.heading("HEROIC");
        ui.label(RichText::new(title).strong());
        ui.separator();
        let (text, cmd) = if clock.playing {
            ("Pause", SimCommand::Pause)
        } else {
            ("Play", SimCommand::Play)
        };
        if ui
            .add_enabled(!clock.done, egui::Button::new(text))
            .on_hover_text("space")
            .clicked()
        {
            out.push(cmd);
        }
        if ui
            .add_enabled(!clock.done, egui::Button::new("Step 1 s"))
            .on_hover_text("pause and advance one reflex period (right arrow)")
            .clicked()
        {
            out.push(SimCommand::Step(1.0));
        }
        let slider = ui.add(
            egui::Slider::new(speed, 1.0..=50.0)
                .logarithmic(true)
                .text("× speed")
                .max_decimals(0),
        );
        if slider.changed() {
            out.push(SimCommand::Speed(*speed));
        }
        ui.separator();
        ui.label(
            RichText::new(format!("t = {:6.1} s / {:.0} s", clock.t_s, clock.budget_s)).monospace(),
        );
        if clock.playing {
            ui.label(
                RichText::new(format!("running {:.1}×", clock.achieved_speed))
                    .small()
                    .weak(),
            );
        }
        ui.label(
            RichText::new(format!("UI {:.0} fps", clock.ui_fps))
                .small()
                .weak(),
        );
        ui.separator();
        if ui.button("New mission…").clicked() {
            *dialog_open = true;
        }
        if ui
            .button("Save log")
            .on_hover_text("write the event log as JSON lines in the current directory")
            .clicked()
        {
            *save_log = true;
        }
    });
    out
}

/// The outcome (or error) banner, when there is one.
pub fn banner(ui: &mut egui::Ui, outcome: Option<&Outcome>, error: Option<&str>) {
    if let Some(e) = error {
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
    let Some(o) = outcome else {
        return;
    };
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

/// One mark on the timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// Sim time, seconds.
    pub t_s: f32,
    /// Colour.
    pub colour: Color32,
    /// Tall for role changes, holds and outcomes.
    pub tall: bool,
    /// Hover text.
    pub text: String,
}

/// The mark an event leaves on the timeline, if any.
pub fn mark_of(event: &Event) -> Option<Mark> {
    let t_s = event.t_s();
    match event {
        Event::Message { text, .. } if text.starts_with("[POSITION]") => None,
        Event::Message { .. } | Event::Rejected { .. } | Event::OperatorWarning { .. } => {
            line_of(event).map(|l| Mark {
                t_s,
                colour: l.colour,
                tall: false,
                text: format!("{} {}", l.who, l.text),
            })
        }
        Event::Agent {
            robot, decision, ..
        } => match decision {
            AgentEvent::RoleChanged { .. }
            | AgentEvent::HoldStarted { .. }
            | AgentEvent::Vetoed { .. } => Some(Mark {
                t_s,
                colour: colours::sender(*robot),
                tall: true,
                text: format!("{robot}: {}", decision_text(decision)),
            }),
            _ => None,
        },
        Event::VictimFound { .. } | Event::Outcome { .. } => line_of(event).map(|l| Mark {
            t_s,
            colour: l.colour,
            tall: true,
            text: l.text,
        }),
        _ => None,
    }
}

/// Draws the timeline: 0 to the budget, the marks, and the clock's cursor.
pub fn timeline(ui: &mut egui::Ui, marks: &[Mark], t_s: f32, budget_s: f32) {
    let (rect, response) = ui.allocate_exact_size(
        UiVec2::new(ui.available_width(), 34.0),
        egui::Sense::hover(),
    );
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, Color32::from_rgb(28, 30, 34));
    let budget = budget_s.max(1.0);
    let x_of = |t: f32| rect.left() + 6.0 + (rect.width() - 12.0) * (t / budget).clamp(0.0, 1.0);
    // Minute ticks.
    let mut minute = 0.0;
    while minute <= budget {
        let x = x_of(minute);
        painter.line_segment(
            [
                Pos2::new(x, rect.bottom() - 6.0),
                Pos2::new(x, rect.bottom()),
            ],
            Stroke::new(1.0, Color32::GRAY),
        );
        painter.text(
            Pos2::new(x + 2.0, rect.bottom() - 1.0),
            Align2::LEFT_BOTTOM,
            format!("{:.0}m", minute / 60.0),
            FontId::proportional(9.0),
            Color32::GRAY,
        );
        minute += 60.0;
    }
    for m in marks {
        let x = x_of(m.t_s);
        let top = if m.tall {
            rect.top() + 2.0
        } else {
            rect.top() + 12.0
        };
        painter.line_segment(
            [Pos2::new(x, top), Pos2::new(x, rect.bottom() - 8.0)],
            Stroke::new(if m.tall { 2.0 } else { 1.0 }, m.colour),
        );
    }
    let x = x_of(t_s);
    painter.line_segment(
        [Pos2::new(x, rect.top()), Pos2::new(x, rect.bottom())],
        Stroke::new(2.0, Color32::WHITE),
    );
    if let Some(pointer) = response.hover_pos() {
        let nearest = marks
            .iter()
            .min_by(|a, b| {
                (x_of(a.t_s) - pointer.x)
                    .abs()
                    .total_cmp(&(x_of(b.t_s) - pointer.x).abs())
            })
            .filter(|m| (x_of(m.t_s) - pointer.x).abs() < 6.0);
        if let Some(m) = nearest {
            response.on_hover_text(format!("{:.1} s: {}", m.t_s, m.text));
        }
    }
}

/// The new-mission dialog's draft.
#[derive(Clone, Copy, Debug)]
pub struct NewMission {
    /// Whether the dialog is open.
    pub open: bool,
    /// The draft.
    pub spec: MissionSpec,
}

impl NewMission {
    /// Draws the dialog when open; returns the mission to start.
    pub fn ui(&mut self, ctx: &egui::Context) -> Option<MissionSpec> {
        let mut start = None;
        let mut open = self.open;
        egui::Window::new("New mission")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .anchor(Align2::CENTER_CENTER, UiVec2::ZERO)
            .show(ctx, |ui| {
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
        start
    }
}
