//! What the simulation thread hands the UI: a copy of the mission's visible state, the
//! events and trajectory samples since the last hand-over, and (throttled) pictures ready
//! to upload. The UI reads snapshots; it never touches the mission.

use std::sync::Arc;

use egui::{Color32, ColorImage};
use glam::{Vec2, Vec3};

use heroic_engine::agent::{Method, Role};
use heroic_engine::mission::{Event, Mission, Mode, Outcome};
use heroic_engine::render::depth_colour;
use heroic_engine::scene::{Scene, Tier};

use crate::colours;

/// Which mission to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MissionSpec {
    /// The tier.
    pub tier: Tier,
    /// The generator seed.
    pub seed: u64,
    /// The method.
    pub method: Method,
}

impl Default for MissionSpec {
    fn default() -> Self {
        Self {
            tier: Tier::Disaster,
            seed: 7,
            method: Method::Heroic,
        }
    }
}

/// Facts about a mission that do not change while it runs.
#[derive(Clone, Debug)]
pub struct MissionInfo {
    /// Counts missions started in this console, from 1.
    pub id: u64,
    /// Tier, seed and method.
    pub spec: MissionSpec,
    /// The scene (the operator may see it; the agents cannot).
    pub scene: Arc<Scene>,
    /// The goal noun.
    pub goal: String,
    /// Full (rendered) or lite perception.
    pub mode: Mode,
    /// Budget, seconds.
    pub budget_s: f32,
}

/// One robot's state for the role panel and the 3D view.
#[derive(Clone, Debug, Default)]
pub struct RobotView {
    /// Body position, world frame, metres.
    pub position_m: Vec3,
    /// Heading, radians.
    pub heading_rad: f32,
    /// The role.
    pub role: Option<Role>,
    /// The law's blind bit.
    pub blind: bool,
    /// R_max, metres.
    pub r_max_m: f32,
    /// Cruise altitude, metres above ground.
    pub altitude_m: f32,
    /// Sweep spacing, metres.
    pub spacing_m: f32,
    /// Ground radius the detector covers from the cruise altitude, metres.
    pub footprint_m: f32,
    /// The reflex state (sweep, investigate, hold).
    pub state: &'static str,
    /// The current goal point.
    pub goal_m: Option<Vec2>,
    /// The operator's redirect target, while in force.
    pub redirect_m: Option<Vec2>,
    /// The committed target, while holding.
    pub committed_m: Option<Vec2>,
    /// Sim time of this view, seconds.
    pub now_s: f32,
    /// While holding: when the hold began, and since when the partner is on station.
    pub hold_times_s: Option<(f32, Option<f32>)>,
    /// Operator messages waiting for the planner.
    pub operator_pending: usize,
    /// Planner turns taken.
    pub turns: u32,
    /// The planner's last tool.
    pub last_tool: String,
    /// Committable leads (triangulated estimates).
    pub leads_m: Vec<Vec2>,
    /// Blacklisted sites.
    pub blacklist_m: Vec<Vec2>,
}

/// How a detection box is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxKind {
    /// The goal class, on a real target.
    Goal,
    /// The goal class where no target is (a phantom; known to the operator's view only).
    Phantom,
    /// Another class (context object).
    Other,
}

/// One box on a camera feed, in the frame's pixels.
#[derive(Clone, Debug)]
pub struct BoxView {
    /// (u0, v0, u1, v1), pixels.
    pub rect_px: [f32; 4],
    /// The label.
    pub label: String,
    /// The detector's confidence.
    pub confidence: f32,
    /// Goal, phantom or other.
    pub kind: BoxKind,
}

/// One robot's camera at its last reflex tick.
#[derive(Clone, Debug)]
pub struct CameraView {
    /// Colour, as rendered.
    pub colour: ColorImage,
    /// Depth, colour-mapped (near warm, far cool, no return black).
    pub depth: ColorImage,
    /// Metres at the far end of the depth colour map.
    pub depth_max_m: f32,
    /// The detector's boxes.
    pub boxes: Vec<BoxView>,
    /// When it was taken, sim seconds.
    pub t_s: f32,
}

/// One robot's belief, as pictures over the search disk (north up).
#[derive(Clone, Debug)]
pub struct BeliefView {
    /// Disk centre, metres.
    pub centre_m: Vec2,
    /// Disk radius, metres.
    pub radius_m: f32,
    /// The grid's south-west corner, metres.
    pub origin_m: Vec2,
    /// Grid extent (side x cell), metres.
    pub extent_m: f32,
    /// Posterior P(c), scaled to its maximum.
    pub posterior: ColorImage,
    /// The largest posterior cell value.
    pub posterior_max: f32,
    /// Log-odds (negative evidence blue, positive red, unobserved grey).
    pub negative: ColorImage,
    /// Bearing rays of every track: (origin, unit planar direction, confidence).
    pub rays: Vec<(Vec2, Vec2, f32)>,
    /// Share of the posterior mass in cells never observed.
    pub unobserved_share: f32,
    /// Share of the disk's cells observed at least once.
    pub observed_share: f32,
}

/// The UI's view of the simulation, handed over at most once per UI frame.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// The last command sequence number the simulation has carried out.
    pub acked: u64,
    /// Set when a new mission starts; the UI resets its history.
    pub mission: Option<Arc<MissionInfo>>,
    /// Sim time, seconds.
    pub t_s: f32,
    /// Whether the clock runs.
    pub playing: bool,
    /// The asked speed, sim seconds per wall second.
    pub speed: f32,
    /// The speed the simulation kept up over the last second.
    pub achieved_speed: f32,
    /// UAV then UGV.
    pub robots: [RobotView; 2],
    /// Events since the last hand-over.
    pub new_events: Vec<Event>,
    /// Trajectory samples (once per sim second) since the last hand-over, UAV then UGV.
    pub new_track: [Vec<Vec3>; 2],
    /// Camera feeds, when they changed.
    pub cameras: Option<Box<[CameraView; 2]>>,
    /// Belief pictures, when they changed.
    pub beliefs: Option<Box<[BeliefView; 2]>>,
    /// The outcome, once ended.
    pub outcome: Option<Outcome>,
    /// The last error, if a component failed (the mission pauses; the log is kept).
    pub error: Option<String>,
}

impl Snapshot {
    /// Folds an older snapshot the UI never took into this one, so nothing is lost.
    pub fn absorb_older(&mut self, older: Snapshot) {
        let mut events = older.new_events;
        events.append(&mut self.new_events);
        self.new_events = events;
        for (mine, theirs) in self.new_track.iter_mut().zip(older.new_track) {
            let mut track = theirs;
            track.append(mine);
            *mine = track;
        }
        if self.mission.is_none() {
            self.mission = older.mission;
        }
        if self.cameras.is_none() {
            self.cameras = older.cameras;
        }
        if self.beliefs.is_none() {
            self.beliefs = older.beliefs;
        }
        if self.error.is_none() {
            self.error = older.error;
        }
    }
}

/// The robots' state from the mission.
pub fn robot_views(mission: &Mission) -> [RobotView; 2] {
    let agents = mission.agents();
    std::array::from_fn(|i| {
        let agent = &agents[i];
        let law = agent.law();
        let (position_m, heading_rad) = if i == 0 {
            (mission.uav().position_m, mission.uav().yaw_rad)
        } else {
            (mission.ugv().position_m, mission.ugv().heading_rad)
        };
        RobotView {
            position_m,
            heading_rad,
            role: Some(agent.role()),
            blind: law.blind,
            r_max_m: law.r_max_m,
            altitude_m: law.altitude_m,
            spacing_m: law.sweep_spacing_m,
            footprint_m: law.detectable_radius_m,
            state: agent.state_name(),
            goal_m: agent.goal_m(),
            redirect_m: agent.redirect_m(),
            committed_m: agent.committed_m(),
            now_s: mission.t_s(),
            hold_times_s: agent.hold_times_s(),
            operator_pending: agent.operator_pending(),
            turns: agent.turns(),
            last_tool: agent.last_tool().to_string(),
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
        let belief = &mission.agents()[i].belief;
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
        // Row 0 of a picture is north: grid row side-1.
        let picture = |cell: &dyn Fn(usize) -> Color32| {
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
        };
        // Log scale over three decades below the maximum: ruled-out ground, untouched
        // ground and evidence stay apart.
        let posterior_img =
            picture(&|k| colours::sequential(log_scale(posterior[k], posterior_max)));
        let negative_img = picture(&|k| {
            if observed[k] || log_odds[k] != 0.0 {
                colours::diverging(log_odds[k] / 4.0)
            } else {
                colours::UNOBSERVED
            }
        });
        let rays = belief
            .rays
            .tracks()
            .iter()
            .flat_map(|t| t.rays.iter())
            .filter_map(|r| {
                let d = r.direction.truncate();
                (d.length_squared() > 1e-6)
                    .then(|| (r.origin_m.truncate(), d.normalize(), r.confidence))
            })
            .collect();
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
            rays,
            unobserved_share,
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(t_s: f32) -> Event {
        Event::OperatorWarning {
            t_s,
            warning: format!("at {t_s}"),
        }
    }

    #[test]
    fn an_unread_snapshot_is_folded_into_the_next_in_order() {
        let older = Snapshot {
            new_events: vec![message(1.0), message(2.0)],
            new_track: [vec![Vec3::X], vec![Vec3::Y]],
            error: Some("first failure".into()),
            ..Snapshot::default()
        };
        let mut newer = Snapshot {
            new_events: vec![message(3.0)],
            new_track: [vec![Vec3::Z], Vec::new()],
            ..Snapshot::default()
        };
        newer.absorb_older(older);
        let times: Vec<f32> = newer.new_events.iter().map(Event::t_s).collect();
        assert_eq!(times, [1.0, 2.0, 3.0]);
        assert_eq!(newer.new_track[0], [Vec3::X, Vec3::Z]);
        assert_eq!(newer.new_track[1], [Vec3::Y]);
        assert_eq!(newer.error.as_deref(), Some("first failure"));
    }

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
