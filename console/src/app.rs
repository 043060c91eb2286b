//! The console shell: it folds the simulation's snapshots into the [`ConsoleState`], lays
//! the panels out, reads the keys and carries out the commands the panels give.
//! [`ConsoleApp::ui`] draws one frame into any egui `Ui` (the eframe window or a kittest
//! harness); the mission runs on the simulation thread.

use std::sync::Arc;
use std::time::{Duration, Instant};

use heroic_engine::mission::{Event, Outcome};
use heroic_engine::render::Gpu;

use crate::frame_times::{FrameSummary, FrameTimes};
use crate::panels::banner::Banner;
use crate::panels::cameras::Cameras;
use crate::panels::fork::ForkWindow;
use crate::panels::heatmaps::Heatmaps;
use crate::panels::log::Log;
use crate::panels::new_mission::NewMission;
use crate::panels::operator::OperatorBox;
use crate::panels::roles::Roles;
use crate::panels::scene_view::SceneView;
use crate::panels::timeline::Timeline;
use crate::panels::top_bar::TopBar;
use crate::panels::{CommandSink, PanelCtx, UiCommand};
use crate::sim::{Sim, SimCommand, SimOptions};
use crate::snapshot::{BeliefView, CameraView, MissionInfo, MissionSpec, RobotView, Snapshot};
use crate::state::ConsoleState;

/// The operator console.
pub struct ConsoleApp {
    sim: Sim,
    state: ConsoleState,
    last_sent: u64,
    panels: Panels,
    frame_times: FrameTimes,
    report: Option<Box<dyn FnMut(FrameSummary)>>,
    /// Pictures taken from a snapshot outside a frame, uploaded at the next frame.
    pending_cameras: Option<Box<[CameraView; 2]>>,
    pending_beliefs: Option<Box<[BeliefView; 2]>>,
}

/// Every panel, with the state each keeps of its own.
struct Panels {
    top_bar: TopBar,
    banner: Banner,
    timeline: Timeline,
    roles: Roles,
    log: Log,
    operator: OperatorBox,
    cameras: Cameras,
    scene_view: SceneView,
    heatmaps: Heatmaps,
    new_mission: NewMission,
    fork: ForkWindow,
}

impl Panels {
    /// Forgets the last mission's pictures and lines and shows `info`'s scene.
    fn reset(&mut self, info: &MissionInfo) {
        self.log.clear();
        self.cameras.clear();
        self.heatmaps.clear();
        self.scene_view.set_mission(info);
        self.new_mission.spec = info.spec;
    }

    /// The layout: the top bar and banners, the timeline at the bottom, roles, log and
    /// operator box on the left, the camera feeds on the right, and the 3D view over the
    /// heatmaps in the middle.
    fn layout(&mut self, ui: &mut egui::Ui, ctx: &PanelCtx<'_>) {
        egui::Panel::top("top").show(ui, |ui| {
            self.top_bar.ui(ui, ctx);
            self.banner.ui(ui, ctx);
        });
        egui::Panel::bottom("timeline").show(ui, |ui| self.timeline.ui(ui, ctx));
        egui::Panel::left("left")
            .default_size(380.0)
            .resizable(true)
            .show(ui, |ui| {
                self.roles.ui(ui, ctx);
                ui.separator();
                self.log.ui(ui, ctx);
                self.operator.ui(ui, ctx);
            });
        egui::Panel::right("cameras")
            .default_size(330.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .id_salt("cameras")
                    .show(ui, |ui| self.cameras.ui(ui, ctx));
            });
        egui::CentralPanel::default().show(ui, |ui| {
            let h = ui.available_height();
            let view_h = (h * 0.58).max(120.0);
            ui.allocate_ui(egui::Vec2::new(ui.available_width(), view_h), |ui| {
                self.scene_view.ui(ui, ctx);
            });
            ui.separator();
            self.heatmaps.ui(ui, ctx);
        });
    }
}

impl ConsoleApp {
    /// A console on `spec`. With a device (the window's own, shared), the mission runs in
    /// full mode and the 3D view renders; without one, lite mode and overlays only.
    pub fn new(spec: MissionSpec, gpu: Option<Gpu>, options: SimOptions) -> Self {
        let sim = Sim::spawn(spec, gpu.clone(), options.clone());
        Self {
            sim,
            state: ConsoleState::new(options.playing, options.speed),
            last_sent: 0,
            panels: Panels {
                top_bar: TopBar::default(),
                banner: Banner,
                timeline: Timeline,
                roles: Roles,
                log: Log::default(),
                operator: OperatorBox::default(),
                cameras: Cameras::default(),
                scene_view: SceneView::new(gpu),
                heatmaps: Heatmaps::default(),
                new_mission: NewMission { open: false, spec },
                fork: ForkWindow::default(),
            },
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

    /// The console's state as of the last snapshot.
    pub fn state(&self) -> &ConsoleState {
        &self.state
    }

    /// The mission being shown.
    pub fn mission(&self) -> Option<&Arc<MissionInfo>> {
        self.state.info.as_ref()
    }

    /// Sim time of the last snapshot, seconds.
    pub fn t_s(&self) -> f32 {
        self.state.t_s
    }

    /// Both robots as last seen, UAV first.
    pub fn robots(&self) -> &[RobotView; 2] {
        &self.state.robots
    }

    /// Every event received so far.
    pub fn events(&self) -> &[Event] {
        &self.state.events
    }

    /// The outcome, once the mission has ended.
    pub fn outcome(&self) -> Option<&Outcome> {
        self.state.outcome.as_ref()
    }

    /// The log panel (its lines and filter).
    pub fn log(&self) -> &Log {
        &self.panels.log
    }

    /// The heatmaps panel.
    pub fn heatmaps(&self) -> &Heatmaps {
        &self.panels.heatmaps
    }

    /// The what-if window.
    pub fn fork_window(&self) -> &ForkWindow {
        &self.panels.fork
    }

    /// The camera feeds panel.
    pub fn cameras(&self) -> &Cameras {
        &self.panels.cameras
    }

    /// Writes every event received so far as JSON lines to `path`.
    pub fn save_log(&self, path: &std::path::Path) -> std::io::Result<()> {
        self.state.save_log(path)
    }

    /// Frame times so far, after `warmup_frames`.
    pub fn frame_summary(&self, warmup_frames: usize) -> FrameSummary {
        self.frame_times.summary(warmup_frames)
    }

    /// Draws one frame.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let frame_start = Instant::now();
        let egui_ctx = ui.ctx().clone();
        self.sim.set_repaint(&egui_ctx);
        self.pull(Some(&egui_ctx));

        let ui_fps = self.frame_times.recent_fps();
        let sink = CommandSink::default();
        self.panels
            .layout(ui, &PanelCtx::new(&self.state, ui_fps, &sink));
        // The panels' commands first: one may open the dialog, drawn next.
        self.carry_out(sink.take(), &egui_ctx);
        let ctx = PanelCtx::new(&self.state, ui_fps, &sink);
        self.panels.new_mission.ui(ui, &ctx);
        self.panels.fork.ui(ui, &ctx);
        keys(&egui_ctx, &ctx);
        self.carry_out(sink.take(), &egui_ctx);
        if self.state.playing {
            egui_ctx.request_repaint();
        }
        if let Some(summary) = self.frame_times.record(frame_start, frame_start.elapsed()) {
            if let Some(report) = self.report.as_mut() {
                report(summary);
            }
        }
    }

    /// Carries out the panels' commands in the order given.
    fn carry_out(&mut self, commands: Vec<UiCommand>, egui_ctx: &egui::Context) {
        for command in commands {
            match command {
                UiCommand::Sim(c) => {
                    if let SimCommand::Speed(x) = c {
                        self.state.ask_speed(x);
                    }
                    self.command(c);
                }
                UiCommand::SaveLog => {
                    self.save_log_here();
                    // The notice shows on the next frame: ask for it now.
                    egui_ctx.request_repaint();
                }
                UiCommand::OpenNewMission => self.panels.new_mission.open = true,
            }
        }
    }

    /// "Save log": the events as JSON lines in the current directory, named after the
    /// mission; the top bar says where (or why not).
    fn save_log_here(&mut self) {
        let Some(info) = self.state.info.as_ref() else {
            return;
        };
        let name = format!(
            "heroic-{}-{}-{}-events.jsonl",
            info.spec.tier.name(),
            info.spec.seed,
            info.spec.method.name()
        );
        let path = std::path::PathBuf::from(name);
        self.panels.top_bar.notice = Some(match self.save_log(&path) {
            Ok(()) => format!(
                "saved {} events to {}",
                self.state.events.len(),
                path.display()
            ),
            Err(e) => format!("could not save the log to {}: {e}", path.display()),
        });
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
        let had_error = self.state.error.is_some();
        let folded = self.state.fold(snap);
        if !had_error && self.state.error.is_some() {
            // A component failed: the log so far is saved at once, not left to a click.
            self.save_log_here();
        }
        if let Some(info) = &folded.new_mission {
            self.panels.reset(info);
        }
        self.panels.log.extend(self.state.new_events(&folded));
        if folded.cameras.is_some() {
            self.pending_cameras = folded.cameras;
        }
        if folded.beliefs.is_some() {
            self.pending_beliefs = folded.beliefs;
        }
        if let Some(ctx) = ctx {
            self.upload_pictures(ctx);
        }
    }

    fn upload_pictures(&mut self, ctx: &egui::Context) {
        if let Some(cameras) = self.pending_cameras.take() {
            self.panels.cameras.update(ctx, cameras);
        }
        if let Some(beliefs) = self.pending_beliefs.take() {
            self.panels.heatmaps.update(ctx, beliefs);
        }
    }
}

/// Keys, unless the operator is typing: space plays or pauses, the right arrow steps.
fn keys(egui_ctx: &egui::Context, ctx: &PanelCtx<'_>) {
    if egui_ctx.memory(|m| m.focused().is_some()) || ctx.state.outcome.is_some() {
        return;
    }
    let (space, right) = egui_ctx.input(|i| {
        (
            i.key_pressed(egui::Key::Space),
            i.key_pressed(egui::Key::ArrowRight),
        )
    });
    if space {
        ctx.send(if ctx.state.playing {
            SimCommand::Pause
        } else {
            SimCommand::Play
        });
    }
    if right {
        ctx.send(SimCommand::Step(1.0));
    }
}

impl eframe::App for ConsoleApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        ConsoleApp::ui(self, ui);
    }
}
