//! The console's state and its layout. [`ConsoleApp::ui`] draws one frame into any egui
//! `Ui` (the eframe window or a kittest harness); the mission runs on the simulation thread.

use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::Vec3;

use heroic_engine::mission::{Event, Mode, Outcome};
use heroic_engine::render::Gpu;

use crate::frame_times::{FrameSummary, FrameTimes};
use crate::panels::cameras::Cameras;
use crate::panels::controls::{self, ClockState, Mark, NewMission};
use crate::panels::heatmaps::Heatmaps;
use crate::panels::log::Log;
use crate::panels::roles;
use crate::panels::scene_view::{SceneView, ViewState};
use crate::sim::{Sim, SimCommand, SimOptions};
use crate::snapshot::{BeliefView, CameraView, MissionInfo, MissionSpec, RobotView, Snapshot};

/// The operator console.
pub struct ConsoleApp {
    sim: Sim,
    info: Option<Arc<MissionInfo>>,
    t_s: f32,
    playing: bool,
    speed: f32,
    achieved_speed: f32,
    robots: [RobotView; 2],
    outcome: Option<Outcome>,
    error: Option<String>,
    events: Vec<Event>,
    marks: Vec<Mark>,
    tracks: [Vec<Vec3>; 2],
    last_warning: Option<String>,
    notice: Option<String>,
    last_sent: u64,
    scene_view: SceneView,
    cameras: Cameras,
    heatmaps: Heatmaps,
    log: Log,
    new_mission: NewMission,
    frame_times: FrameTimes,
    report: Option<Box<dyn FnMut(FrameSummary)>>,
    /// Pictures taken from a snapshot outside a frame, uploaded at the next frame.
    pending_cameras: Option<Box<[CameraView; 2]>>,
    pending_beliefs: Option<Box<[BeliefView; 2]>>,
}

impl ConsoleApp {
    /// A console on `spec`. With a device (the window's own, shared), the mission runs in
    /// full mode and the 3D view renders; without one, lite mode and overlays only.
    pub fn new(spec: MissionSpec, gpu: Option<Gpu>, options: SimOptions) -> Self {
        let sim = Sim::spawn(spec, gpu.clone(), options);
        Self {
            sim,
            info: None,
            t_s: 0.0,
            playing: options.playing,
            speed: options.speed,
            achieved_speed: 0.0,
            robots: Default::default(),
            outcome: None,
            error: None,
            events: Vec::new(),
            marks: Vec::new(),
            tracks: Default::default(),
            last_warning: None,
            notice: None,
            last_sent: 0,
            scene_view: SceneView::new(gpu),
            cameras: Cameras::default(),
            heatmaps: Heatmaps::default(),
            log: Log::default(),
            new_mission: NewMission { open: false, spec },
            frame_times: FrameTimes::new(Duration::from_secs(5)),
            report: None,
            pending_cameras: None,
            pending_beliefs: None,
        }
    }

    /// Calls `report` with a frame-time summary every five seconds.
    pub fn on_frame_report(&mut self, report: impl FnMut(FrameSummary) + 'static) {
        self.report = Some(Box::new(report));
    }

    /// Sends a command to the simulation (what the buttons do).
    pub fn command(&mut self, command: SimCommand) {
        self.last_sent = self.sim.send(command);
    }

    /// Waits until the simulation has carried out every command sent so far and takes
    /// its snapshot (tests and scripted runs); false on timeout.
    pub fn sync(&mut self, timeout: Duration) -> bool {
        let done = self.sim.wait_for(self.last_sent, timeout);
        self.pull(None);
        done
    }

    /// The mission being shown.
    pub fn mission(&self) -> Option<&Arc<MissionInfo>> {
        self.info.as_ref()
    }

    /// Sim time of the last snapshot, seconds.
    pub fn t_s(&self) -> f32 {
        self.t_s
    }

    /// Both robots as last seen, UAV first.
    pub fn robots(&self) -> &[RobotView; 2] {
        &self.robots
    }

    /// Every event received so far.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// The log panel (its lines and filter).
    pub fn log(&self) -> &Log {
        &self.log
    }

    /// The heatmaps panel.
    pub fn heatmaps(&self) -> &Heatmaps {
        &self.heatmaps
    }

    /// The camera feeds panel.
    pub fn cameras(&self) -> &Cameras {
        &self.cameras
    }

    /// The outcome, once the mission has ended.
    pub fn outcome(&self) -> Option<&Outcome> {
        self.outcome.as_ref()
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

    fn save_log_here(&mut self) {
        let Some(info) = self.info.as_ref() else {
            return;
        };
        let name = format!(
            "heroic-{}-{}-{}-events.jsonl",
            info.spec.tier.name(),
            info.spec.seed,
            info.spec.method.name()
        );
        let path = std::path::PathBuf::from(name);
        self.notice = Some(match self.save_log(&path) {
            Ok(()) => format!("saved {} events to {}", self.events.len(), path.display()),
            Err(e) => format!("could not save the log to {}: {e}", path.display()),
        });
    }

    /// Frame times so far, after `warmup_frames`.
    pub fn frame_summary(&self, warmup_frames: usize) -> FrameSummary {
        self.frame_times.summary(warmup_frames)
    }

    /// Takes the newest snapshot, if any, into the console's state.
    fn pull(&mut self, ctx: Option<&egui::Context>) {
        match self.sim.take() {
            Some(snap) => self.apply(snap, ctx),
            None => {
                if let Some(ctx) = ctx {
                    self.upload_pictures(ctx);
                }
            }
        }
    }

    fn apply(&mut self, snap: Snapshot, ctx: Option<&egui::Context>) {
        if let Some(info) = snap.mission {
            self.events.clear();
            self.marks.clear();
            self.tracks = Default::default();
            self.log.clear();
            self.cameras.clear();
            self.heatmaps.clear();
            self.scene_view.set_mission(&info);
            self.new_mission.spec = info.spec;
            self.info = Some(info);
        }
        self.t_s = snap.t_s;
        self.playing = snap.playing;
        self.speed = snap.speed;
        self.achieved_speed = snap.achieved_speed;
        self.robots = snap.robots;
        self.outcome = snap.outcome;
        self.error = snap.error;
        for e in &snap.new_events {
            if let Event::OperatorWarning { warning, .. } = e {
                self.last_warning = Some(warning.clone());
            }
            if let Some(m) = controls::mark_of(e) {
                self.marks.push(m);
            }
        }
        self.log.extend(&snap.new_events);
        self.events.extend(snap.new_events);
        for (track, new) in self.tracks.iter_mut().zip(snap.new_track) {
            track.extend(new);
        }
        if snap.cameras.is_some() {
            self.pending_cameras = snap.cameras;
        }
        if snap.beliefs.is_some() {
            self.pending_beliefs = snap.beliefs;
        }
        if let Some(ctx) = ctx {
            self.upload_pictures(ctx);
        }
    }

    fn upload_pictures(&mut self, ctx: &egui::Context) {
        if let Some(cameras) = self.pending_cameras.take() {
            self.cameras.update(ctx, cameras);
        }
        if let Some(beliefs) = self.pending_beliefs.take() {
            self.heatmaps.update(ctx, beliefs);
        }
    }

    /// Draws one frame.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let frame_start = Instant::now();
        let ctx = ui.ctx().clone();
        self.sim.set_repaint(&ctx);
        self.pull(Some(&ctx));

        let budget_s = self.info.as_ref().map_or(900.0, |i| i.budget_s);
        let title = self.info.as_ref().map_or("starting…".to_string(), |i| {
            format!(
                "{} · seed {} · {} · {} mode · find: {}",
                i.spec.tier.name(),
                i.spec.seed,
                i.spec.method.name(),
                if i.mode == Mode::Full { "full" } else { "lite" },
                i.goal
            )
        });
        let clock = ClockState {
            t_s: self.t_s,
            budget_s,
            playing: self.playing,
            achieved_speed: self.achieved_speed,
            ui_fps: self.frame_times.recent_fps(),
            done: self.outcome.is_some(),
        };
        let mut commands = Vec::new();
        egui::Panel::top("top").show(ui, |ui| {
            let mut speed = self.speed;
            let mut save = false;
            commands.extend(controls::top_bar(
                ui,
                &clock,
                &mut speed,
                &mut self.new_mission.open,
                &mut save,
                &title,
            ));
            self.speed = speed;
            if save {
                self.save_log_here();
            }
            if let Some(n) = &self.notice {
                ui.label(egui::RichText::new(n).small());
            }
            controls::banner(ui, self.outcome.as_ref(), self.error.as_deref());
        });
        egui::Panel::bottom("timeline").show(ui, |ui| {
            controls::timeline(ui, &self.marks, self.t_s, budget_s);
        });
        egui::Panel::left("left")
            .default_size(380.0)
            .resizable(true)
            .show(ui, |ui| {
                roles::ui(ui, &self.robots);
                ui.separator();
                self.log.ui(ui);
                if let Some(text) = self.log.operator_ui(ui, self.last_warning.as_deref()) {
                    commands.push(SimCommand::Operator(text));
                }
            });
        let lite = self.info.as_ref().is_some_and(|i| i.mode == Mode::Lite);
        egui::Panel::right("cameras")
            .default_size(330.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .id_salt("cameras")
                    .show(ui, |ui| self.cameras.ui(ui, lite));
            });
        egui::CentralPanel::default().show(ui, |ui| {
            let h = ui.available_height();
            let view_h = (h * 0.58).max(120.0);
            ui.allocate_ui(egui::Vec2::new(ui.available_width(), view_h), |ui| {
                let state = ViewState {
                    info: self.info.as_ref(),
                    robots: &self.robots,
                    tracks: &self.tracks,
                };
                self.scene_view.ui(ui, &state);
            });
            ui.separator();
            self.heatmaps.ui(ui, &self.robots);
        });
        if let Some(spec) = self.new_mission.ui(&ctx) {
            commands.push(SimCommand::New(spec));
        }
        // Keys, unless the operator is typing: space plays or pauses, the right arrow steps.
        if ctx.memory(|m| m.focused().is_none()) && self.outcome.is_none() {
            let (space, right) = ctx.input(|i| {
                (
                    i.key_pressed(egui::Key::Space),
                    i.key_pressed(egui::Key::ArrowRight),
                )
            });
            if space {
                commands.push(if self.playing {
                    SimCommand::Pause
                } else {
                    SimCommand::Play
                });
            }
            if right {
                commands.push(SimCommand::Step(1.0));
            }
        }
        for c in commands {
            self.command(c);
        }
        if self.playing {
            ctx.request_repaint();
        }
        if let Some(summary) = self.frame_times.record(frame_start, frame_start.elapsed()) {
            if let Some(report) = self.report.as_mut() {
                report(summary);
            }
        }
    }
}

impl eframe::App for ConsoleApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        ConsoleApp::ui(self, ui);
    }
}
