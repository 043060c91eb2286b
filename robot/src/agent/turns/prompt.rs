//! The words a language model is given at a turn: a [`Prompt`] of standing instructions
//! (the robot, the tool set, the answer form, what it may not do) and the turn's context
//! rendered as short lines. Small models read short prompts best, so every line is one
//! fact and numbers are rounded to what a planner needs.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::context::TurnContext;
use super::tools::TOOLS;
use crate::protocol::{format as message_text, Sender};

/// One turn's prompt.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Prompt {
    /// Standing instructions (the system message).
    pub system: String,
    /// The turn's context (the user message).
    pub user: String,
}

impl Prompt {
    /// A stable 64-bit hash of the prompt (FNV-1a over both texts), recorded with each
    /// model answer so a replay can tell whether it asked the same question.
    pub fn hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self.system.bytes().chain([0]).chain(self.user.bytes()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        h
    }
}

/// What each robot is, for the system message.
fn who(robot: Sender) -> &'static str {
    match robot {
        Sender::Uav => "the UAV, a drone that flies over the search disk with a downward camera",
        Sender::Ugv => "the UGV, a legged ground robot with a forward camera",
        Sender::Operator => "the operator",
    }
}

/// The prompt for `ctx`.
pub fn render(ctx: &TurnContext) -> Prompt {
    Prompt {
        system: system(ctx.robot),
        user: user(ctx),
    }
}

/// The standing instructions for `robot`.
fn system(robot: Sender) -> String {
    let mut s = format!(
        "You are the planner of {}. You and your partner robot search for a target named in \
         the mission. A fast reflex drives you, checks sites and declares the mission; you \
         choose where to search next and talk to your partner.\nTools:\n",
        who(robot)
    );
    for t in TOOLS {
        let args: Vec<String> = t
            .args
            .iter()
            .map(|a| match a.max_chars {
                None => format!("{}: number", a.name),
                Some(n) => format!("{}: text up to {n} chars", a.name),
            })
            .collect();
        let _ = writeln!(s, "- {}({}): {}", t.name, args.join(", "), t.description);
    }
    s.push_str(
        "Answer with exactly one JSON object and nothing else: \
         {\"tool\": NAME, \"args\": {...}, \"reason\": TEXT}. Coordinates are metres inside \
         the search disk. You cannot send CONVERGE, NOT FOUND or MISSION COMPLETE: the \
         reflex and its arrival gate do. Operator requests come first.",
    );
    s
}

/// The turn's context as lines.
fn user(c: &TurnContext) -> String {
    let mut s = String::new();
    let p = |v: glam::Vec2| format!("({:.0}, {:.0})", v.x, v.y);
    let _ = writeln!(s, "Time: {:.0} s. Mission: {}", c.t_s, c.mission.trim());
    let _ = writeln!(
        s,
        "Target: {}. Search disk: centre {}, radius {:.0} m.",
        c.goal,
        p(c.disk.0),
        c.disk.1
    );
    let _ = writeln!(
        s,
        "Scale law: UAV altitude {:.0} m, sweep spacing {:.0} m, UAV {}.",
        c.altitude_m,
        c.spacing_m,
        if c.blind {
            "cannot see the target from the air"
        } else {
            "can see the target from the air"
        }
    );
    let _ = writeln!(
        s,
        "You: {} at {}, role {:?}, reflex {}{}.",
        c.robot.name().to_uppercase(),
        p(c.position_m),
        c.role,
        c.reflex,
        if c.locked {
            " (it holds a target: moves wait)"
        } else {
            ""
        }
    );
    if let Some(h) = c.heading_to_m {
        let _ = writeln!(s, "Going to {}.", p(h));
    }
    if let Some(h) = c.hold_m {
        let _ = writeln!(s, "Holding at {} for the partner.", p(h));
    }
    let _ = writeln!(
        s,
        "Seen {:.0}% of the disk; {} partner leads queued.",
        100.0 * c.observed_share,
        c.leads_queued
    );
    for t in &c.tracks {
        let _ = writeln!(
            s,
            "Possible {} at {} (confidence {:.2}, {} views).",
            c.goal,
            p(t.position_m),
            t.confidence,
            t.rays
        );
    }
    if !c.blacklist_m.is_empty() {
        let sites: Vec<String> = c.blacklist_m.iter().map(|b| p(*b)).collect();
        let _ = writeln!(s, "Checked, nothing there: {}.", sites.join(", "));
    }
    if !c.objects.is_empty() {
        let objs: Vec<String> = (c.objects.iter().rev().take(6))
            .map(|o| format!("{} {}", o.label, p(o.position_m)))
            .collect();
        let _ = writeln!(s, "Objects seen: {}.", objs.join(", "));
    }
    match c.partner.position_m {
        Some(q) => {
            let _ = writeln!(s, "Partner last at {}.", p(q));
        }
        None => s.push_str("Partner position unknown.\n"),
    }
    for (t, text) in &c.partner.said {
        let _ = writeln!(s, "Partner said at {t:.0} s: {text}");
    }
    for m in &c.messages {
        let who = if m.sender == Sender::Operator {
            "OPERATOR"
        } else {
            "Partner"
        };
        let _ = writeln!(s, "{who} now: {}", message_text(m));
    }
    let _ = write!(s, "Turns left: {}. Your tool call:", c.turns_left);
    s
}
