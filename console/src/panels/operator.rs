//! The operator's text box, whose message both robots receive: Send or Enter sends it, and
//! a warning under the box says when the mission will adjust the text (a robot's tag, too
//! long) or did adjust the last one.

use egui::RichText;

use crate::colours;
use crate::panels::PanelCtx;
use crate::sim::SimCommand;

/// The operator's longest message, in characters (the mission cuts longer text).
pub const OPERATOR_MAX_CHARS: usize = 500;

/// The operator box's state.
#[derive(Debug, Default)]
pub struct OperatorBox {
    /// The operator's draft.
    pub draft: String,
}

impl OperatorBox {
    /// Draws the box; Send or Enter sends the draft to both robots.
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        ui.separator();
        let label = ui.label(RichText::new("Operator message to both robots").strong());
        let mut send = false;
        ui.horizontal(|ui| {
            let edit = ui
                .add(
                    egui::TextEdit::singleline(&mut self.draft)
                        .hint_text("e.g. search the north-east corner first")
                        .desired_width(ui.available_width() - 56.0),
                )
                .labelled_by(label.id);
            if edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                send = true;
            }
            if ui.button("Send").clicked() {
                send = true;
            }
        });
        let what_if = ui
            .add_enabled(!self.draft.trim().is_empty(), egui::Button::new("What-if at this time…"))
            .on_hover_text(
                "fork the mission here: the recorded branch and one where this message is sent now, both to their end, side by side",
            );
        if what_if.clicked() {
            ctx.send(SimCommand::Fork {
                at_s: ctx.state.t_s,
                text: std::mem::take(&mut self.draft),
            });
        }
        if let Some(h) = draft_hint(&self.draft) {
            ui.label(RichText::new(h).small().color(colours::WARNING));
        } else if let Some(w) = ctx.state.last_warning.as_deref() {
            ui.label(RichText::new(w).small().color(colours::WARNING));
        }
        if send {
            ctx.send(SimCommand::Operator(std::mem::take(&mut self.draft)));
        }
    }
}

/// What the mission will change about `draft`, said before it is sent.
fn draft_hint(draft: &str) -> Option<String> {
    let draft = draft.trim();
    let chars = draft.chars().count();
    if draft.starts_with('[') {
        Some("looks like a robot tag: it will be sent as plain operator text".to_string())
    } else if chars > OPERATOR_MAX_CHARS {
        Some(format!(
            "{chars} characters: only the first {OPERATOR_MAX_CHARS} will be sent"
        ))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hint_warns_of_tags_and_length_only() {
        assert!(
            draft_hint("  [CONVERGE] (0, 0) come here").is_some_and(|h| h.contains("robot tag"))
        );
        assert!(draft_hint(&"x".repeat(501)).is_some_and(|h| h.contains("500")));
        assert_eq!(draft_hint(&"x".repeat(500)), None);
        assert_eq!(draft_hint("search the barn first"), None);
    }
}
