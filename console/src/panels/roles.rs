//! The role and state panel: per robot its role, the scale law (blind bit, R_max,
//! altitude, spacing), the reflex state, its current target, the partner link (up or
//! silent, and the age of the partner's last message) and the planner's activity.

use egui::RichText;
use glam::Vec2;

use heroic_engine::agent::status::HoldTimes;
use heroic_engine::agent::{AgentStatus, LinkStatus, Role};

use crate::colours;
use crate::panels::PanelCtx;
use crate::snapshot::RobotView;

fn point(p: Option<Vec2>) -> String {
    p.map_or("-".into(), |p| format!("({:.1}, {:.1})", p.x, p.y))
}

/// A role in words.
pub fn role_text(role: Option<Role>) -> &'static str {
    match role {
        Some(Role::Searcher) => "searcher",
        Some(Role::Triage) => "aerial triage",
        Some(Role::Escort) => "escort",
        Some(Role::Ground) => "ground searcher",
        None => "-",
    }
}

/// The partner link in words: up or silent, and the age of the partner's last message.
pub fn link_text(link: &LinkStatus, now_s: f32) -> String {
    let age = link.last_heard_s.map_or("never heard".to_string(), |t| {
        format!("heard {:.0} s ago", now_s - t)
    });
    match (link.silent, link.relaying) {
        (false, _) => format!("up, {age}"),
        (true, false) => format!("SILENT, {age}"),
        (true, true) => format!("SILENT, {age}; relay leg"),
    }
}

/// One robot as the rows read it: its status, its view, and the sim time.
struct Shown<'a> {
    status: &'a AgentStatus,
    view: &'a RobotView,
    now_s: f32,
}

/// A row of the panel: its name and how to read it off a robot.
type Row = (&'static str, fn(&Shown<'_>) -> String);

/// The panel's rows, top to bottom.
const ROWS: [Row; 13] = [
    ("role", |r| role_text(Some(r.status.role)).to_string()),
    ("blind bit", |r| {
        if r.status.law.blind {
            "1 (blind)".into()
        } else {
            "0".into()
        }
    }),
    ("R_max", |r| format!("{:.1} m", r.status.law.r_max_m)),
    ("altitude a", |r| {
        format!("{:.1} m", r.status.law.altitude_m)
    }),
    ("spacing s", |r| {
        format!("{:.1} m", r.status.law.sweep_spacing_m)
    }),
    ("state", |r| r.status.reflex_state.to_string()),
    ("target", |r| {
        let s = r.status;
        if let Some(c) = s.committed_xy_m {
            format!("{} committed", point(Some(c)))
        } else if let Some(o) = s.redirect_xy_m {
            format!("{} operator", point(Some(o)))
        } else {
            point(s.goal_xy_m)
        }
    }),
    ("hold", |r| match r.status.hold {
        None => "-".into(),
        Some(HoldTimes {
            since_s,
            partner_on_station_since_s: None,
        }) => format!("{:.0} s, partner away", r.now_s - since_s),
        Some(HoldTimes {
            since_s,
            partner_on_station_since_s: Some(p),
        }) => format!(
            "{:.0} s, partner on station {:.0} s",
            r.now_s - since_s,
            r.now_s - p
        ),
    }),
    ("partner link", |r| link_text(&r.status.link, r.now_s)),
    ("leads", |r| r.view.leads_m.len().to_string()),
    ("planner turns", |r| {
        match (&r.status.reflex_only, r.status.turn_in_flight) {
            (Some(_), _) => format!("{} (reflex-only: backend given up)", r.status.planner_turns),
            (None, Some((turn, asked_s))) => format!(
                "{} (turn {turn} out {:.0} s)",
                r.status.planner_turns,
                r.now_s - asked_s
            ),
            (None, None) => r.status.planner_turns.to_string(),
        }
    }),
    ("operator msgs", |r| match r.status.operator_pending {
        0 => "-".into(),
        n if r.status.turn_in_flight.is_some() => format!("{n} waiting (a turn is out)"),
        n => format!("{n} waiting (reflex holds a target)"),
    }),
    ("last tool", |r| {
        if r.status.last_tool.is_empty() {
            "-".into()
        } else {
            r.status.last_tool.clone()
        }
    }),
];

/// The role and state panel (it keeps no state of its own).
#[derive(Debug, Default)]
pub struct Roles;

impl Roles {
    /// Draws the panel: a row per quantity, a column per robot ("-" before the first
    /// snapshot).
    pub fn ui(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        let robots = &ctx.state.robots;
        let now_s = ctx.state.t_s;
        ui.strong("Roles and state");
        egui::Grid::new("roles")
            .num_columns(3)
            .striped(true)
            .spacing([10.0, 2.0])
            .show(ui, |ui| {
                ui.label("");
                ui.label(RichText::new("UAV").color(colours::UAV).strong());
                ui.label(RichText::new("UGV").color(colours::UGV).strong());
                ui.end_row();
                for (name, value) in ROWS {
                    ui.label(RichText::new(name).weak());
                    for view in robots {
                        let role = view.status.as_ref().map(|s| s.role);
                        let text = view.status.as_ref().map_or("-".into(), |status| {
                            value(&Shown {
                                status,
                                view,
                                now_s,
                            })
                        });
                        let rich = RichText::new(text).monospace().small();
                        let silent = view.status.as_ref().is_some_and(|s| s.link.silent);
                        let rich = if name == "role" && role != Some(Role::Ground) {
                            rich.color(colours::UAV).strong()
                        } else if name == "partner link" && silent {
                            rich.color(colours::WARNING).strong()
                        } else {
                            rich
                        };
                        ui.label(rich);
                    }
                    ui.end_row();
                }
            });
    }
}
