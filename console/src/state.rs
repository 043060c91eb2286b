//! The console's mirror of the mission: what the snapshots fold into (the clock, both
//! robots, the outcome, every event so far, the timeline's marks and the trajectories).
//! Panels read it through [`crate::panels::PanelCtx`]; [`ConsoleState::fold`] writes it, and
//! the shell echoes an asked speed ([`ConsoleState::ask_speed`]) until a snapshot confirms it.

use std::sync::Arc;

use glam::Vec3;

use heroic_engine::mission::{Event, Outcome};

use crate::panels::timeline::{mark_of, Mark};
use crate::snapshot::{BeliefView, CameraView, MissionInfo, RobotView, Snapshot};

/// The budget shown before a mission has started, seconds.
const DEFAULT_BUDGET_S: f32 = 900.0;

/// The console's state as of the last snapshot.
#[derive(Debug, Default)]
pub struct ConsoleState {
    /// The mission being shown.
    pub info: Option<Arc<MissionInfo>>,
    /// Sim time, seconds.
    pub t_s: f32,
    /// Whether the clock runs.
    pub playing: bool,
    /// The asked speed, sim seconds per wall second.
    pub speed: f32,
    /// The speed the simulation kept up lately, sim seconds per wall second.
    pub achieved_speed: f32,
    /// Both robots, UAV first.
    pub robots: [RobotView; 2],
    /// The outcome, once the mission has ended.
    pub outcome: Option<Outcome>,
    /// The last error, if a component failed.
    pub error: Option<String>,
    /// Every event received so far.
    pub events: Vec<Event>,
    /// The timeline's marks.
    pub marks: Vec<Mark>,
    /// Trajectories, UAV then UGV, world frame, metres.
    pub tracks: [Vec<Vec3>; 2],
    /// The last operator warning the mission gave.
    pub last_warning: Option<String>,
    /// The recording's state line (where it goes, or went, or why it stopped).
    pub recording: Option<String>,
    /// Whether a recording is open.
    pub recording_on: bool,
    /// The last what-if fork computed.
    pub fork: Option<Arc<crate::whatif::ForkView>>,
    /// The fork being computed, or why it failed.
    pub fork_status: Option<String>,
}

/// What a fold leaves for the panels: the new mission to reset for, where the new events
/// begin, and the pictures to upload.
#[derive(Debug, Default)]
pub struct Folded {
    /// Set when a new mission started.
    pub new_mission: Option<Arc<MissionInfo>>,
    /// The index in [`ConsoleState::events`] of the first event this fold added.
    pub first_new_event: usize,
    /// Camera feeds, when they changed.
    pub cameras: Option<Box<[CameraView; 2]>>,
    /// Belief pictures, when they changed.
    pub beliefs: Option<Box<[BeliefView; 2]>>,
}

impl ConsoleState {
    /// A state before the first snapshot, the clock as the console starts it.
    pub fn new(playing: bool, speed: f32) -> Self {
        Self {
            playing,
            speed,
            ..Self::default()
        }
    }

    /// Folds a snapshot in: a new mission clears the history first.
    pub fn fold(&mut self, snap: Snapshot) -> Folded {
        let new_mission = snap.mission;
        if let Some(info) = &new_mission {
            self.events.clear();
            self.marks.clear();
            self.tracks = Default::default();
            self.info = Some(Arc::clone(info));
        }
        self.t_s = snap.t_s;
        self.playing = snap.playing;
        self.speed = snap.speed;
        self.achieved_speed = snap.achieved_speed;
        self.robots = snap.robots;
        self.outcome = snap.outcome;
        self.error = snap.error;
        self.recording = snap.recording;
        self.recording_on = snap.recording_on;
        if let Some(fork) = snap.fork {
            self.fork = Some(fork);
        }
        if let Some(status) = snap.fork_status {
            self.fork_status = (!status.is_empty()).then_some(status);
        }
        for e in &snap.new_events {
            if let Event::OperatorWarning { warning, .. } = e {
                self.last_warning = Some(warning.clone());
            }
            if let Some(m) = mark_of(e) {
                self.marks.push(m);
            }
        }
        let first_new_event = self.events.len();
        self.events.extend(snap.new_events);
        for (track, new) in self.tracks.iter_mut().zip(snap.new_track) {
            track.extend(new);
        }
        Folded {
            new_mission,
            first_new_event,
            cameras: snap.cameras,
            beliefs: snap.beliefs,
        }
    }

    /// Shows `speed` as the asked speed at once (the next snapshot carries the simulation's).
    pub fn ask_speed(&mut self, speed: f32) {
        self.speed = speed;
    }

    /// The events the last fold added.
    pub fn new_events(&self, folded: &Folded) -> &[Event] {
        self.events
            .get(folded.first_new_event..)
            .unwrap_or_default()
    }

    /// The mission's budget (900 s before one has started), seconds.
    pub fn budget_s(&self) -> f32 {
        self.info.as_ref().map_or(DEFAULT_BUDGET_S, |i| i.budget_s)
    }

    /// Writes every event received so far as JSON lines to `path`.
    pub fn save_log(&self, path: &std::path::Path) -> std::io::Result<()> {
        use std::io::Write;
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        for e in &self.events {
            let line = serde_json::to_string(e).map_err(std::io::Error::other)?;
            writeln!(out, "{line}")?;
        }
        out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn warning(t_s: f32) -> Event {
        Event::OperatorWarning {
            t_s,
            warning: format!("at {t_s}"),
        }
    }

    #[test]
    fn a_fold_appends_events_marks_and_tracks() {
        let mut state = ConsoleState::new(false, 10.0);
        let folded = state.fold(Snapshot {
            t_s: 2.0,
            new_events: vec![warning(1.0), warning(2.0)],
            new_track: [vec![Vec3::X], Vec::new()],
            ..Snapshot::default()
        });
        assert_eq!(state.new_events(&folded).len(), 2);
        let folded = state.fold(Snapshot {
            t_s: 3.0,
            new_events: vec![warning(3.0)],
            ..Snapshot::default()
        });
        assert_eq!(state.new_events(&folded), [warning(3.0)]);
        assert_eq!(state.events.len(), 3);
        assert_eq!(state.last_warning.as_deref(), Some("at 3"));
        assert_eq!(state.marks.len(), 3);
        assert_eq!(state.tracks[0], [Vec3::X]);
        assert_eq!(state.budget_s(), DEFAULT_BUDGET_S);
    }
}
