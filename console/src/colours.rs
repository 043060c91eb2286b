//! The console's colours: one per robot, one per protocol tag, and the heatmaps' colour
//! maps (with the legends drawn from the same functions).

use egui::Color32;

use heroic_engine::protocol::{Sender, Tag};

/// The UAV's colour everywhere in the console.
pub const UAV: Color32 = Color32::from_rgb(90, 200, 250);
/// The UGV's colour.
pub const UGV: Color32 = Color32::from_rgb(250, 160, 60);
/// Both robots' colours, UAV first (the order of every per-robot array in the console).
pub const ROBOTS: [Color32; 2] = [UAV, UGV];
/// The operator's colour.
pub const OPERATOR: Color32 = Color32::from_rgb(240, 240, 240);
/// Warnings.
pub const WARNING: Color32 = Color32::from_rgb(250, 210, 70);
/// Errors and rejections.
pub const ERROR: Color32 = Color32::from_rgb(240, 80, 80);
/// Success.
pub const SUCCESS: Color32 = Color32::from_rgb(90, 220, 120);
/// Cells of the disk never observed.
pub const UNOBSERVED: Color32 = Color32::from_rgb(70, 70, 76);
/// Goal-class boxes on a real target.
pub const GOAL_BOX: Color32 = Color32::from_rgb(255, 60, 60);
/// Goal-class boxes where no target is.
pub const PHANTOM_BOX: Color32 = Color32::from_rgb(255, 220, 0);
/// Context-object boxes.
pub const OTHER_BOX: Color32 = Color32::from_rgb(120, 200, 255);
/// The operator's redirect target.
pub const REDIRECT: Color32 = Color32::from_rgb(255, 90, 255);
/// Leads.
pub const LEAD: Color32 = Color32::from_rgb(255, 235, 80);
/// Blacklisted sites.
pub const BLACKLIST: Color32 = Color32::from_rgb(150, 150, 150);

/// A sender's colour.
pub fn sender(s: Sender) -> Color32 {
    match s {
        Sender::Uav => UAV,
        Sender::Ugv => UGV,
        Sender::Operator => OPERATOR,
    }
}

/// A tag's colour in the log and on the timeline.
pub fn tag(t: Option<Tag>) -> Color32 {
    match t {
        None => OPERATOR,
        Some(Tag::Position) => Color32::from_rgb(140, 140, 150),
        Some(Tag::Lead) => LEAD,
        Some(Tag::Converge) => Color32::from_rgb(90, 220, 120),
        Some(Tag::NotFound) => Color32::from_rgb(240, 110, 90),
        Some(Tag::Unreached) => Color32::from_rgb(230, 140, 200),
        Some(Tag::Help) => Color32::from_rgb(255, 150, 40),
        Some(Tag::Guide) => Color32::from_rgb(120, 170, 255),
        Some(Tag::MissionComplete) => Color32::from_rgb(60, 255, 160),
        Some(Tag::Claim) => Color32::from_rgb(170, 150, 120),
        Some(Tag::Graph) => Color32::from_rgb(150, 200, 180),
    }
}

fn lerp(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
}

fn ramp(stops: &[[f32; 3]], t: f32) -> Color32 {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let n = stops.len() - 1;
    let x = t * n as f32;
    let i = (x.floor() as usize).min(n - 1);
    let c = lerp(stops[i], stops[i + 1], x - i as f32);
    Color32::from_rgb(c[0] as u8, c[1] as u8, c[2] as u8)
}

/// A sequential map for the posterior, 0 (dark blue) to 1 (yellow), close to viridis.
pub fn sequential(t: f32) -> Color32 {
    ramp(
        &[
            [68.0, 1.0, 84.0],
            [59.0, 82.0, 139.0],
            [33.0, 145.0, 140.0],
            [94.0, 201.0, 98.0],
            [253.0, 231.0, 37.0],
        ],
        t,
    )
}

/// A diverging map for log-odds: -1 (negative evidence, blue) through 0 (white) to +1
/// (positive, red). Values beyond are clamped.
pub fn diverging(t: f32) -> Color32 {
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    ramp(
        &[
            [33.0, 102.0, 172.0],
            [146.0, 197.0, 222.0],
            [235.0, 235.0, 235.0],
            [244.0, 165.0, 130.0],
            [178.0, 24.0, 43.0],
        ],
        0.5 * (t + 1.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_hit_their_ends_and_survive_nan() {
        assert_eq!(sequential(0.0), Color32::from_rgb(68, 1, 84));
        assert_eq!(sequential(1.0), Color32::from_rgb(253, 231, 37));
        assert_eq!(sequential(f32::NAN), sequential(0.0));
        assert_eq!(diverging(0.0), Color32::from_rgb(235, 235, 235));
        assert_eq!(diverging(-5.0), Color32::from_rgb(33, 102, 172));
        assert_eq!(diverging(5.0), Color32::from_rgb(178, 24, 43));
    }
}
