//! The message log: every event's line (sim time, who, the event's words in its tag's
//! colour) under a filter by sender, kind and text.

use egui::{Color32, RichText};

use heroic_engine::mission::Event;
use heroic_engine::protocol::Sender;

use crate::colours;
use crate::panels::PanelCtx;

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

/// The line an event shows as, if any (detector counts are not logged). The text is the
/// event's own words ([`Event`]'s `Display`).
pub fn line_of(event: &Event) -> Option<LogLine> {
    let decision = Color32::from_gray(170);
    let (who, sender, kind, colour) = match event {
        Event::Message { from, tag, .. } => (
            from.to_string(),
            Some(*from),
            LineKind::Message,
            if *from == Sender::Operator {
                colours::OPERATOR
            } else {
                colours::tag(*tag)
            },
        ),
        Event::Rejected { to, .. } => (to.to_string(), None, LineKind::Rejected, colours::ERROR),
        Event::OperatorWarning { .. } => {
            ("console".into(), None, LineKind::Warning, colours::WARNING)
        }
        Event::Agent { robot, .. } | Event::Verified { robot, .. } => {
            (robot.to_string(), None, LineKind::Decision, decision)
        }
        Event::VictimFound { .. } => ("mission".into(), None, LineKind::Outcome, colours::SUCCESS),
        Event::Outcome { success, .. } => (
            "mission".into(),
            None,
            LineKind::Outcome,
            if *success {
                colours::SUCCESS
            } else {
                colours::ERROR
            },
        ),
        Event::Detections { .. } => return None,
    };
    Some(LogLine {
        t_s: event.t_s(),
        who,
        sender,
        kind,
        text: event.to_string(),
        colour,
    })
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
    /// Show `[POSITION]` heartbeats.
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

    /// Draws the filter and the lines, leaving room under them for the operator box
    /// ([`crate::panels::operator::OperatorBox`]).
    pub fn ui(&mut self, ui: &mut egui::Ui, _ctx: &PanelCtx<'_>) {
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
