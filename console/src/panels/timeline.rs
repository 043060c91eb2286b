//! The timeline under the console: the marks events leave on it (messages, role changes,
//! holds, vetoes, the outcome) from 0 to the budget, and the clock's cursor. A click or a
//! drag on it seeks there (back by re-running the mission from its inputs).

use egui::{Align2, Color32, FontId, Pos2, Stroke, Vec2 as UiVec2};

use heroic_engine::agent::AgentEvent;
use heroic_engine::mission::Event;

use crate::colours;
use crate::panels::log::line_of;
use crate::panels::PanelCtx;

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
        // Role changes, holds and vetoes: tall, in the robot's colour.
        Event::Agent {
            robot,
            decision:
                AgentEvent::RoleChanged { .. }
                | AgentEvent::HoldStarted { .. }
                | AgentEvent::OnStation { .. }
                | AgentEvent::Vetoed { .. },
            ..
        } => Some(Mark {
            t_s,
            colour: colours::sender(*robot),
            tall: true,
            text: format!("{robot}: {event}"),
        }),
        Event::VictimFound { .. } | Event::Outcome { .. } => line_of(event).map(|l| Mark {
            t_s,
            colour: l.colour,
            tall: true,
            text: l.text,
        }),
        _ => None,
    }
}

/// The timeline panel (it keeps no state of its own).
#[derive(Debug, Default)]
pub struct Timeline;

impl Timeline {
    /// Draws the timeline: 0 to the budget, the marks, and the clock's cursor.
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        let state = ctx.state;
        if let Some(t_s) = draw(ui, &state.marks, state.t_s, state.budget_s()) {
            ctx.send(crate::sim::SimCommand::Seek(t_s));
        }
    }
}

/// Draws the timeline; returns the time clicked (or dragged to), to seek there.
fn draw(ui: &mut egui::Ui, marks: &[Mark], t_s: f32, budget_s: f32) -> Option<f32> {
    let (rect, response) = ui.allocate_exact_size(
        UiVec2::new(ui.available_width(), 34.0),
        egui::Sense::click_and_drag(),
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
            response
                .clone()
                .on_hover_text(format!("{:.1} s: {}", m.t_s, m.text));
        }
    }
    let released = response.clicked() || response.drag_stopped();
    let pointer = response.interact_pointer_pos().filter(|_| released)?;
    let f = ((pointer.x - rect.left() - 6.0) / (rect.width() - 12.0)).clamp(0.0, 1.0);
    Some(f * budget)
}

#[cfg(test)]
mod tests {
    use super::*;
    use heroic_engine::agent::Role;
    use heroic_engine::protocol::Sender;

    #[test]
    fn heartbeats_leave_no_mark_and_role_changes_a_tall_one() {
        let heartbeat = Event::Message {
            t_s: 1.0,
            from: Sender::Uav,
            tag: None,
            text: "[POSITION] (1.0, 2.0) cruising".into(),
        };
        assert_eq!(mark_of(&heartbeat), None);
        let role = Event::Agent {
            t_s: 2.0,
            robot: Sender::Uav,
            decision: AgentEvent::RoleChanged { role: Role::Escort },
        };
        let mark = mark_of(&role).unwrap();
        assert!(mark.tall);
        assert_eq!(mark.text, "UAV: role -> Escort");
        let climbed = Event::Agent {
            t_s: 3.0,
            robot: Sender::Uav,
            decision: AgentEvent::Climbed { altitude_m: 9.0 },
        };
        assert_eq!(mark_of(&climbed), None);
    }
}
