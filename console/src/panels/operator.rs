//! The operator's text box: Send or Enter sends it to both robots or the one picked, as
//! urgent when ticked (it pre-empts the reflex's target; docs/PLANNER.md), and a warning
//! under the box says when the mission will adjust the text (a robot's tag, too long) or
//! did adjust the last one.

use egui::RichText;

use crate::colours;
use crate::panels::PanelCtx;
use crate::sim::SimCommand;
use heroic_engine::agent::turns::operator::{address_prefix, URGENT_PREFIX};
use heroic_engine::protocol::Sender;

/// The operator's longest message, in characters (the mission cuts longer text).
pub const OPERATOR_MAX_CHARS: usize = 500;

/// The operator box's state.
#[derive(Debug, Default)]
pub struct OperatorBox {
    /// The operator's draft.
    pub draft: String,
    /// The robot it goes to (`None`: both).
    pub to: Option<Sender>,
    /// Whether it pre-empts the reflex's motion target.
    pub urgent: bool,
}

/// The text sent for `draft` to `to`, urgent or not (the prefixes the robots read).
pub fn addressed(draft: &str, to: Option<Sender>, urgent: bool) -> String {
    let mut text = String::new();
    if urgent {
        text.push_str(URGENT_PREFIX);
    }
    if let Some(robot) = to {
        text.push_str(&address_prefix(robot));
    }
    text.push_str(draft.trim());
    text
}

impl OperatorBox {
    /// Draws the box; Send or Enter sends the draft to the robots picked.
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        ui.separator();
        let mut send = false;
        let label = ui
            .horizontal(|ui| {
                let label = ui.label(RichText::new("Operator message to").strong());
                ui.radio_value(&mut self.to, None, "both");
                ui.radio_value(&mut self.to, Some(Sender::Uav), "UAV");
                ui.radio_value(&mut self.to, Some(Sender::Ugv), "UGV");
                ui.checkbox(&mut self.urgent, "urgent").on_hover_text(
                    "pre-empt the robot's current lead or hold: the planner reads this at once",
                );
                label
            })
            .inner;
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
            let draft = std::mem::take(&mut self.draft);
            ctx.send(SimCommand::Operator(addressed(
                &draft,
                self.to,
                self.urgent,
            )));
            self.urgent = false;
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
    fn an_addressed_urgent_message_carries_the_prefixes_the_robots_read() {
        let text = addressed(" search the barn ", Some(Sender::Ugv), true);
        assert_eq!(text, "URGENT: to UGV: search the barn");
        let read = heroic_engine::agent::turns::operator::OperatorText::read(&text);
        assert!(read.urgent && read.to == Some(Sender::Ugv));
        assert_eq!(read.text, "search the barn");
        assert_eq!(addressed("x", None, false), "x");
    }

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
