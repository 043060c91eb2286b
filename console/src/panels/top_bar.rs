//! The top bar: the mission's title, the clock controls (play, pause, step, speed), the
//! clock and frame rate, the new-mission and save-log buttons, and the shell's last notice.

use egui::RichText;

use heroic_engine::mission::Mode;

use crate::panels::{PanelCtx, UiCommand};
use crate::sim::SimCommand;
use crate::state::ConsoleState;

/// The top bar's state.
#[derive(Debug, Default)]
pub struct TopBar {
    /// A line from the shell under the bar (where the log was saved), if any.
    pub notice: Option<String>,
}

impl TopBar {
    /// Draws the bar and the notice under it.
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        let state = ctx.state;
        let done = state.outcome.is_some();
        ui.horizontal(|ui| {
            ui.heading("HEROIC");
            ui.label(RichText::new(title(state)).strong());
            ui.separator();
            let (text, cmd) = if state.playing {
                ("Pause", SimCommand::Pause)
            } else {
                ("Play", SimCommand::Play)
            };
            if ui
                .add_enabled(!done, egui::Button::new(text))
                .on_hover_text("space")
                .clicked()
            {
                ctx.send(cmd);
            }
            if ui
                .add_enabled(!done, egui::Button::new("Step 1 s"))
                .on_hover_text("pause and advance one reflex period (right arrow)")
                .clicked()
            {
                ctx.send(SimCommand::Step(1.0));
            }
            speed_slider(ui, ctx);
            ui.separator();
            clock(ui, ctx);
            ui.separator();
            if ui.button("New mission…").clicked() {
                ctx.send(UiCommand::OpenNewMission);
            }
            let recording = state.recording_on;
            if ui
                .selectable_label(recording, if recording { "● Recording" } else { "Record" })
                .on_hover_text("record the mission (.rrd where built with Rerun, and the .events log `heroic replay` reads)")
                .clicked()
            {
                ctx.send(SimCommand::Record(!recording));
            }
            if ui
                .button("Save log")
                .on_hover_text("write the event log as JSON lines in the current directory")
                .clicked()
            {
                ctx.send(UiCommand::SaveLog);
            }
        });
        if let Some(n) = &self.notice {
            ui.label(RichText::new(n).small());
        }
        if let Some(r) = &state.recording {
            ui.label(RichText::new(r).small());
        }
        if let Some(f) = &state.fork_status {
            ui.label(RichText::new(f).small());
        }
    }
}

/// The mission in one line: tier, seed, method, mode and the goal noun.
fn title(state: &ConsoleState) -> String {
    state.info.as_ref().map_or("starting…".to_string(), |i| {
        let replay = i
            .replay
            .as_ref()
            .map(|p| format!("replay of {} · ", p.display()))
            .unwrap_or_default();
        format!(
            "{replay}{} · seed {} · {} · {} mode · find: {}",
            i.spec.tier.name(),
            i.spec.seed,
            i.spec.method.name(),
            if i.mode == Mode::Full { "full" } else { "lite" },
            i.goal
        )
    })
}

/// The speed slider, 1× to 50×; a change asks the simulation for the new speed.
fn speed_slider(ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
    let mut speed = ctx.state.speed;
    let slider = ui.add(
        egui::Slider::new(&mut speed, 1.0..=50.0)
            .logarithmic(true)
            .text("× speed")
            .max_decimals(0),
    );
    if slider.changed() {
        ctx.send(SimCommand::Speed(speed));
    }
}

/// Sim time against the budget, the speed kept up while running, and the UI's frame rate.
fn clock(ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
    let state = ctx.state;
    ui.label(
        RichText::new(format!(
            "t = {:6.1} s / {:.0} s",
            state.t_s,
            state.budget_s()
        ))
        .monospace(),
    );
    if state.playing {
        ui.label(
            RichText::new(format!("running {:.1}×", state.achieved_speed))
                .small()
                .weak(),
        );
    }
    ui.label(
        RichText::new(format!("UI {:.0} fps", ctx.ui_fps))
            .small()
            .weak(),
    );
}
