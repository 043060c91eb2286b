//! The role and state panel: per robot its role, the scale law (blind bit, R_max,
//! altitude, spacing), the reflex state, its current target and the planner's activity.

use egui::RichText;
use glam::Vec2;

use heroic_engine::agent::Role;

use crate::colours;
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

/// A row of the panel: its name and how to read it off a robot.
type Row = (&'static str, fn(&RobotView) -> String);

/// Draws the panel.
pub fn ui(ui: &mut egui::Ui, robots: &[RobotView; 2]) {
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
            let rows: [Row; 12] = [
                ("role", |r| role_text(r.role).to_string()),
                ("blind bit", |r| {
                    if r.blind {
                        "1 (blind)".into()
                    } else {
                        "0".into()
                    }
                }),
                ("R_max", |r| format!("{:.1} m", r.r_max_m)),
                ("altitude a", |r| format!("{:.1} m", r.altitude_m)),
                ("spacing s", |r| format!("{:.1} m", r.spacing_m)),
                ("state", |r| r.state.to_string()),
                ("target", |r| {
                    if let Some(c) = r.committed_m {
                        format!("{} committed", point(Some(c)))
                    } else if let Some(o) = r.redirect_m {
                        format!("{} operator", point(Some(o)))
                    } else {
                        point(r.goal_m)
                    }
                }),
                ("hold", |r| match r.hold_times_s {
                    None => "-".into(),
                    Some((since, None)) => format!("{:.0} s, partner away", r.now_s - since),
                    Some((since, Some(p))) => format!(
                        "{:.0} s, partner on station {:.0} s",
                        r.now_s - since,
                        r.now_s - p
                    ),
                }),
                ("leads", |r| r.leads_m.len().to_string()),
                ("planner turns", |r| r.turns.to_string()),
                ("operator msgs", |r| match r.operator_pending {
                    0 => "-".into(),
                    n => format!("{n} waiting (reflex holds a target)"),
                }),
                ("last tool", |r| {
                    if r.last_tool.is_empty() {
                        "-".into()
                    } else {
                        r.last_tool.clone()
                    }
                }),
            ];
            for (name, value) in rows {
                ui.label(RichText::new(name).weak());
                for r in robots {
                    let text = value(r);
                    let rich = RichText::new(text).monospace().small();
                    let rich = if name == "role" && r.role != Some(Role::Ground) {
                        rich.color(colours::UAV).strong()
                    } else {
                        rich
                    };
                    ui.label(rich);
                }
                ui.end_row();
            }
        });
}
