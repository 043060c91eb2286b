//! The message log (tag colours, sender, sim time, a filter) and the operator's text box,
//! whose message both robots receive.

use egui::{Color32, RichText};

use heroic_engine::agent::AgentEvent;
use heroic_engine::mission::Event;
use heroic_engine::protocol::Sender;

use crate::colours;

/// The operator's longest message, in characters (the mission cuts longer text).
pub const OPERATOR_MAX_CHARS: usize = 500;

/// One line of the log, ready to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct LogLine {
    /// Sim time, seconds.
    pub t_s: f32,
    /// Who: "UAV", "UGV", "operator", "mission".
    pub who: String,
    /// The sender, where it is a message.
    pub sender: Option<Sender>,
    /// What kind of line.
    pub kind: LineKind,
    /// The text.
    pub text: String,
    /// Its colour.
    pub colour: Color32,
}

/// What a log line is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineKind {
    /// A protocol message.
    Message,
    /// A refused message.
    Rejected,
    /// An operator warning.
    Warning,
    /// An agent's decision (role change, gate, hold, tool).
    Decision,
    /// A victim found, the outcome.
    Outcome,
}

/// The line an event shows as, if any (detector counts are not logged).
pub fn line_of(event: &Event) -> Option<LogLine> {
    let t_s = event.t_s();
    Some(match event {
        Event::Message {
            from, tag, text, ..
        } => LogLine {
            t_s,
            who: from.to_string(),
            sender: Some(*from),
            kind: LineKind::Message,
            text: text.clone(),
            colour: if *from == Sender::Operator {
                colours::OPERATOR
            } else {
                colours::tag(*tag)
            },
        },
        Event::Rejected { to, reason, .. } => LogLine {
            t_s,
            who: to.to_string(),
            sender: None,
            kind: LineKind::Rejected,
            text: format!("rejected a message: {reason}"),
            colour: colours::ERROR,
        },
        Event::OperatorWarning { warning, .. } => LogLine {
            t_s,
            who: "console".into(),
            sender: None,
            kind: LineKind::Warning,
            text: format!("warning: {warning}"),
            colour: colours::WARNING,
        },
        Event::Agent {
            robot, decision, ..
        } => LogLine {
            t_s,
            who: robot.to_string(),
            sender: None,
            kind: LineKind::Decision,
            text: decision_text(decision),
            colour: Color32::from_gray(170),
        },
        Event::Verified {
            robot,
            site_m,
            verdict,
            ..
        } => LogLine {
            t_s,
            who: robot.to_string(),
            sender: None,
            kind: LineKind::Decision,
            text: format!(
                "verifier at ({:.1}, {:.1}): {verdict:?}",
                site_m.x, site_m.y
            ),
            colour: Color32::from_gray(170),
        },
        Event::VictimFound { id, primary, .. } => LogLine {
            t_s,
            who: "mission".into(),
            sender: None,
            kind: LineKind::Outcome,
            text: format!(
                "both robots co-arrived at victim {id}{}",
                if *primary { " (primary)" } else { "" }
            ),
            colour: colours::SUCCESS,
        },
        Event::Outcome { success, .. } => LogLine {
            t_s,
            who: "mission".into(),
            sender: None,
            kind: LineKind::Outcome,
            text: if *success {
                "mission succeeded".into()
            } else {
                "budget spent: mission failed".into()
            },
            colour: if *success {
                colours::SUCCESS
            } else {
                colours::ERROR
            },
        },
        Event::Detections { .. } => return None,
    })
}

/// An agent decision in words.
pub fn decision_text(d: &AgentEvent) -> String {
    match d {
        AgentEvent::RoleChanged { role } => format!("role -> {role:?}"),
        AgentEvent::LeadTaken { site_m, source } => {
            format!(
                "investigating ({:.1}, {:.1}) from {source}",
                site_m.x, site_m.y
            )
        }
        AgentEvent::Gate {
            site_m,
            passed,
            reason,
        } => format!(
            "gate at ({:.1}, {:.1}) {}: {reason}",
            site_m.x,
            site_m.y,
            if *passed { "passed" } else { "failed" }
        ),
        AgentEvent::HoldStarted { site_m } => {
            format!("committed hold at ({:.1}, {:.1})", site_m.x, site_m.y)
        }
        AgentEvent::HoldMoved {
            site_m,
            bearing_rad,
        } => format!(
            "hold at ({:.1}, {:.1}) moved to bearing {:.0} deg",
            site_m.x,
            site_m.y,
            bearing_rad.to_degrees()
        ),
        AgentEvent::Vetoed { site_m, reason } => {
            format!(
                "hold at ({:.1}, {:.1}) vetoed: {reason}",
                site_m.x, site_m.y
            )
        }
        AgentEvent::PlannerTool { tool, detail } => format!("planner: {tool} ({detail})"),
        AgentEvent::Climbed { altitude_m } => format!("climbed to {altitude_m:.1} m"),
        AgentEvent::WedgeEscape { from_m, to_m } => format!(
            "wedged at ({:.1}, {:.1}): retracing to ({:.1}, {:.1})",
            from_m.x, from_m.y, to_m.x, to_m.y
        ),
        AgentEvent::Trapped { at_m } => {
            format!("trapped at ({:.1}, {:.1}): standing still", at_m.x, at_m.y)
        }
        AgentEvent::SweepPointAbandoned { point_m } => {
            format!("gave up sweep point ({:.1}, {:.1})", point_m.x, point_m.y)
        }
        AgentEvent::NuLowered { visible_fraction } => {
            format!("lowered nu to {visible_fraction:.2}")
        }
    }
}

/// The log's filter.
#[derive(Clone, Debug)]
pub struct Filter {
    /// Case-insensitive text to find.
    pub text: String,
    /// Show the UAV's messages.
    pub uav: bool,
    /// Show the UGV's messages.
    pub ugv: bool,
    /// Show the operator's messages.
    pub operator: bool,
    /// Show [POSITION] heartbeats.
    pub heartbeats: bool,
    /// Show agent decisions.
    pub decisions: bool,
    /// Show rejections and warnings.
    pub problems: bool,
}

impl Default for Filter {
    fn default() -> Self {
        Self {
            text: String::new(),
            uav: true,
            ugv: true,
            operator: true,
            heartbeats: false,
            decisions: true,
            problems: true,
        }
    }
}

impl Filter {
    /// Whether a line passes.
    pub fn passes(&self, line: &LogLine) -> bool {
        let kind_ok = match line.kind {
            LineKind::Message => match line.sender {
                Some(Sender::Uav) => self.uav,
                Some(Sender::Ugv) => self.ugv,
                Some(Sender::Operator) | None => self.operator,
            },
            LineKind::Rejected | LineKind::Warning => self.problems,
            LineKind::Decision => self.decisions,
            LineKind::Outcome => true,
        };
        let heartbeat = line.text.starts_with("[POSITION]");
        kind_ok
            && (self.heartbeats || !heartbeat)
            && (self.text.is_empty()
                || line
                    .text
                    .to_lowercase()
                    .contains(&self.text.trim().to_lowercase())
                || line.who.to_lowercase() == self.text.trim().to_lowercase())
    }
}

/// The log panel's state.
#[derive(Default)]
pub struct Log {
    lines: Vec<LogLine>,
    /// The filter.
    pub filter: Filter,
    /// The operator's draft.
    pub draft: String,
}

impl Log {
    /// Appends the lines of new events.
    pub fn extend(&mut self, events: &[Event]) {
        self.lines.extend(events.iter().filter_map(line_of));
    }

    /// Forgets the last mission's lines.
    pub fn clear(&mut self) {
        self.lines.clear();
    }

    /// Every line, unfiltered.
    pub fn lines(&self) -> &[LogLine] {
        &self.lines
    }

    /// Draws the filter and the lines; the operator box is drawn by [`Log::operator_ui`].
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        ui.strong("Message log");
        ui.horizontal(|ui| {
            let label = ui.label("filter");
            ui.add(
                egui::TextEdit::singleline(&mut self.filter.text)
                    .hint_text("text or sender")
                    .desired_width(140.0),
            )
            .labelled_by(label.id);
            if ui.small_button("clear").clicked() {
                self.filter.text.clear();
            }
        });
        ui.horizontal_wrapped(|ui| {
            let f = &mut self.filter;
            ui.checkbox(&mut f.uav, "UAV");
            ui.checkbox(&mut f.ugv, "UGV");
            ui.checkbox(&mut f.operator, "operator");
            ui.checkbox(&mut f.heartbeats, "heartbeats");
            ui.checkbox(&mut f.decisions, "decisions");
            ui.checkbox(&mut f.problems, "rejections");
        });
        let shown: Vec<&LogLine> = self
            .lines
            .iter()
            .filter(|l| self.filter.passes(l))
            .collect();
        let row_h = ui.text_style_height(&egui::TextStyle::Small) + 4.0;
        egui::ScrollArea::vertical()
            .id_salt("log")
            .stick_to_bottom(true)
            .auto_shrink([false, false])
            .max_height(ui.available_height() - 86.0)
            .show_rows(ui, row_h, shown.len(), |ui, range| {
                for line in &shown[range] {
                    ui.horizontal(|ui| {
                        ui.label(
                            RichText::new(format!("{:>6.1}", line.t_s))
                                .small()
                                .monospace()
                                .weak(),
                        );
                        let who_colour = line.sender.map_or(Color32::GRAY, colours::sender);
                        ui.label(RichText::new(&line.who).small().color(who_colour).strong());
                        ui.add(
                            egui::Label::new(RichText::new(&line.text).small().color(line.colour))
                                .truncate(),
                        )
                        .on_hover_text(&line.text);
                    });
                }
            });
    }

    /// The operator box: returns the text to send when the operator pressed Send or Enter,
    /// with a warning shown under the box for text the mission will adjust.
    pub fn operator_ui(&mut self, ui: &mut egui::Ui, last_warning: Option<&str>) -> Option<String> {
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
        let draft = self.draft.trim();
        let chars = draft.chars().count();
        let hint = if draft.starts_with('[') {
            Some("looks like a robot tag: it will be sent as plain operator text".to_string())
        } else if chars > OPERATOR_MAX_CHARS {
            Some(format!(
                "{chars} characters: only the first {OPERATOR_MAX_CHARS} will be sent"
            ))
        } else {
            None
        };
        if let Some(h) = hint {
            ui.label(RichText::new(h).small().color(colours::WARNING));
        } else if let Some(w) = last_warning {
            ui.label(RichText::new(w).small().color(colours::WARNING));
        }
        if !send {
            return None;
        }
        let text = std::mem::take(&mut self.draft);
        Some(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(from: Sender, text: &str) -> LogLine {
        line_of(&Event::Message {
            t_s: 1.0,
            from,
            tag: None,
            text: text.into(),
        })
        .unwrap()
    }

    #[test]
    fn filter_hides_heartbeats_and_finds_text() {
        let f = Filter::default();
        assert!(!f.passes(&message(Sender::Uav, "[POSITION] (1.0, 2.0) cruising")));
        assert!(f.passes(&message(Sender::Uav, "[LEAD] (1.0, 2.0) person")));
        let f = Filter {
            text: "barn".into(),
            ..Filter::default()
        };
        assert!(f.passes(&message(Sender::Operator, "search the Barn first")));
        assert!(!f.passes(&message(Sender::Operator, "search the shed first")));
        let f = Filter {
            ugv: false,
            ..Filter::default()
        };
        assert!(!f.passes(&message(Sender::Ugv, "[LEAD] (1.0, 2.0) person")));
    }

    #[test]
    fn detector_counts_are_not_logged() {
        assert!(line_of(&Event::Detections {
            t_s: 0.0,
            robot: Sender::Uav,
            goal: 1,
            other: 2
        })
        .is_none());
    }
}
