//! Reading a snapshot off the running mission (on the simulation thread): the robots'
//! status, the camera feeds with their boxes told apart by the operator's ground truth, and
//! the beliefs as pictures.

use egui::{Color32, ColorImage};
use glam::Vec2;

use heroic_engine::agent::AgentStatus;
use heroic_engine::belief::Belief;
use heroic_engine::mission::Mission;
use heroic_engine::render::depth_colour;

use super::{BeliefView, BoxKind, BoxView, CameraView, RobotView};
use crate::colours;

/// The robots' state from the mission, UAV first.
pub fn robot_views(mission: &Mission) -> [RobotView; 2] {
    let agents = mission.agents();
    std::array::from_fn(|i| {
        let agent = &agents[i];
        let (position_m, heading_rad) = if i == 0 {
            (mission.uav().position_m, mission.uav().yaw_rad)
        } else {
            (mission.ugv().position_m, mission.ugv().heading_rad)
        };
        RobotView {
            position_m,
            heading_rad,
            status: Some(AgentStatus::of(agent)),
            leads_m: agent
                .belief
                .leads()
                .iter()
                .filter_map(|t| t.position_m().map(|p| p.truncate()))
                .collect(),
            blacklist_m: agent.belief.blacklist.sites().to_vec(),
        }
    })
}

/// The camera feeds of the last reflex tick (full mode), with boxes told apart.
pub fn camera_views(mission: &Mission) -> Option<Box<[CameraView; 2]>> {
    let frames = mission.last_frames();
    if frames.len() < 2 {
        return None;
    }
    let targets = &mission.scene().truth.target_ids;
    let goal = mission.goal();
    let t_s = mission.t_s();
    let views: [CameraView; 2] = std::array::from_fn(|i| {
        let frame = &frames[i];
        let (w, h) = (frame.width() as usize, frame.height() as usize);
        let colour = ColorImage::from_rgba_unmultiplied([w, h], &frame.colour_rgba8);
        let depth_max_m = 80.0;
        let depth = ColorImage::new(
            [w, h],
            frame
                .depth_m
                .iter()
                .map(|z| {
                    if *z <= 0.0 || !z.is_finite() {
                        Color32::BLACK
                    } else {
                        let [r, g, b, _] = depth_colour((z / depth_max_m).min(1.0)).0;
                        Color32::from_rgb(r, g, b)
                    }
                })
                .collect(),
        );
        let boxes = mission.last_detections()[i]
            .iter()
            .map(|d| {
                let b = d.bbox;
                let kind = if d.label != goal {
                    BoxKind::Other
                } else if box_shows_any(frame, [b.u0, b.v0, b.u1, b.v1], targets) {
                    BoxKind::Goal
                } else {
                    BoxKind::Phantom
                };
                BoxView {
                    rect_px: [b.u0, b.v0, b.u1, b.v1],
                    label: d.label.clone(),
                    confidence: d.confidence,
                    kind,
                }
            })
            .collect();
        CameraView {
            colour,
            depth,
            depth_max_m,
            boxes,
            t_s,
        }
    });
    Some(Box::new(views))
}

/// Whether any pixel inside the box shows one of `ids` (the operator's ground truth).
fn box_shows_any(frame: &heroic_engine::render::Frame, rect: [f32; 4], ids: &[u32]) -> bool {
    let (w, h) = (frame.width() as f32, frame.height() as f32);
    let u0 = rect[0].clamp(0.0, w) as u32;
    let u1 = rect[2].clamp(0.0, w) as u32;
    let v0 = rect[1].clamp(0.0, h) as u32;
    let v1 = rect[3].clamp(0.0, h) as u32;
    (v0..v1).any(|v| (u0..u1).any(|u| frame.id_at(u, v).is_some_and(|id| ids.contains(&id))))
}

/// Where `p` falls on a log scale from `max / 1000` (0) to `max` (1).
pub fn log_scale(p: f32, max: f32) -> f32 {
    let positive = |x: f32| x.is_finite() && x > 0.0;
    if !positive(max) || !positive(p) {
        return 0.0;
    }
    (1.0 + (p / max).log10() / POSTERIOR_DECADES).clamp(0.0, 1.0)
}

/// Decades of posterior the heatmap shows.
pub const POSTERIOR_DECADES: f32 = 3.0;

/// Both robots' beliefs as pictures.
pub fn belief_views(mission: &Mission) -> Box<[BeliefView; 2]> {
    Box::new(std::array::from_fn(|i| {
        belief_view(&mission.agents()[i].belief)
    }))
}

/// One robot's belief as pictures, with its coverage shares.
fn belief_view(belief: &Belief) -> BeliefView {
    let grid = &belief.grid;
    let side = grid.side();
    let (centre_m, radius_m) = grid.disk();
    let cell_m = if side > 1 {
        grid.cell_centre(1).x - grid.cell_centre(0).x
    } else {
        1.0
    };
    let origin_m = grid.cell_centre(0) - Vec2::splat(0.5 * cell_m);
    let posterior = grid.posterior();
    let posterior_max = posterior.iter().copied().fold(0.0_f32, f32::max);
    let inside = grid.inside();
    let observed = grid.observed();
    let log_odds = grid.log_odds();
    // Log scale over three decades below the maximum: ruled-out ground, untouched
    // ground and evidence stay apart.
    let posterior_img = disk_picture(side, inside, &|k| {
        colours::sequential(log_scale(posterior[k], posterior_max))
    });
    let negative_img = disk_picture(side, inside, &|k| {
        if observed[k] || log_odds[k] != 0.0 {
            colours::diverging(log_odds[k] / 4.0)
        } else {
            colours::UNOBSERVED
        }
    });
    let unobserved_share = posterior
        .iter()
        .zip(observed)
        .filter(|(_, o)| !**o)
        .map(|(p, _)| p)
        .sum();
    let disk_cells = inside.iter().filter(|c| **c).count().max(1);
    let seen = inside
        .iter()
        .zip(observed)
        .filter(|(i, o)| **i && **o)
        .count();
    BeliefView {
        observed_share: seen as f32 / disk_cells as f32,
        centre_m,
        radius_m,
        origin_m,
        extent_m: side as f32 * cell_m,
        posterior: posterior_img,
        posterior_max,
        negative: negative_img,
        rays: heroic_engine::record::sample::bearing_rays(belief),
        unobserved_share,
    }
}

/// A `side` x `side` picture of the grid, north up (row 0 of a picture is grid row
/// side-1), with `cell` colouring the cells inside the disk and the rest transparent.
fn disk_picture(side: usize, inside: &[bool], cell: &dyn Fn(usize) -> Color32) -> ColorImage {
    let mut pixels = Vec::with_capacity(side * side);
    for row in 0..side {
        let j = side - 1 - row;
        for i in 0..side {
            let k = j * side + i;
            pixels.push(if inside[k] {
                cell(k)
            } else {
                Color32::TRANSPARENT
            });
        }
    }
    ColorImage::new([side, side], pixels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_scale_spans_three_decades() {
        assert_eq!(log_scale(1e-3, 1e-3), 1.0);
        assert!((log_scale(1e-4, 1e-3) - 2.0 / 3.0).abs() < 1e-5);
        assert_eq!(log_scale(1e-9, 1e-3), 0.0);
        assert_eq!(log_scale(0.0, 1e-3), 0.0);
        assert_eq!(log_scale(1.0, 0.0), 0.0);
        assert_eq!(log_scale(f32::NAN, 1.0), 0.0);
    }
}
