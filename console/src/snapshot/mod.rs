//! What the simulation thread hands the UI: a copy of the mission's visible state, the
//! events and trajectory samples since the last hand-over, and (throttled) pictures ready
//! to upload. The UI reads snapshots; it never touches the mission. The types live here;
//! [`extract`] reads them off a running mission.

pub mod extract;

use std::sync::Arc;

use egui::ColorImage;
use glam::{Vec2, Vec3};

use heroic_engine::agent::{AgentStatus, Method};
use heroic_engine::mission::{Event, Mode, Outcome};
use heroic_engine::scene::{Scene, Tier};

pub use extract::{belief_views, camera_views, log_scale, robot_views, POSTERIOR_DECADES};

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
    /// The recording replayed, when this is a replay.
    pub replay: Option<std::path::PathBuf>,
}

/// One robot's state for the role panel, the heatmaps and the 3D view.
#[derive(Clone, Debug, Default)]
pub struct RobotView {
    /// Body position, world frame, metres.
    pub position_m: Vec3,
    /// Heading, radians.
    pub heading_rad: f32,
    /// The agent's status; `None` before the first snapshot.
    pub status: Option<AgentStatus>,
    /// Committable leads (triangulated estimates), world frame x and y, metres.
    pub leads_m: Vec<Vec2>,
    /// Blacklisted sites, world frame x and y, metres.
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
    /// The recording's state line (where it goes, or went, or why it stopped).
    pub recording: Option<String>,
    /// Whether a recording is open.
    pub recording_on: bool,
    /// A what-if fork that finished computing.
    pub fork: Option<std::sync::Arc<crate::whatif::ForkView>>,
    /// The fork's progress line: `Some("")` clears it.
    pub fork_status: Option<String>,
}

impl Snapshot {
    /// Folds an older snapshot the UI never took into this one, so nothing is lost; when
    /// this one starts a new mission, the older one's events, tracks and pictures were the
    /// previous mission's and are dropped (they must not open the new mission's log).
    pub fn absorb_older(&mut self, older: Snapshot) {
        if self.mission.is_some() {
            return;
        }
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
        if self.fork.is_none() {
            self.fork = older.fork;
        }
        if self.fork_status.is_none() {
            self.fork_status = older.fork_status;
        }
    }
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

    /// A snapshot that starts a new mission drops the older one's events: they were the
    /// previous mission's (a cycle run publishes the end of one and starts the next).
    #[test]
    fn a_new_missions_snapshot_drops_the_previous_missions_tail() {
        let scene = Scene::generate(Tier::Forest, 1).unwrap_or_else(|e| panic!("{e}"));
        let info = MissionInfo {
            id: 2,
            spec: MissionSpec::default(),
            scene: Arc::new(scene),
            goal: "hut".into(),
            mode: Mode::Lite,
            budget_s: 900.0,
            replay: None,
        };
        let older = Snapshot {
            new_events: vec![message(899.0)],
            ..Snapshot::default()
        };
        let mut newer = Snapshot {
            mission: Some(Arc::new(info)),
            new_events: vec![message(1.0)],
            ..Snapshot::default()
        };
        newer.absorb_older(older);
        let times: Vec<f32> = newer.new_events.iter().map(Event::t_s).collect();
        assert_eq!(times, [1.0]);
    }
}
