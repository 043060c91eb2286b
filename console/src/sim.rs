//! The simulation thread. It owns the mission, steps it at the asked speed, carries out the
//! UI's commands in order and publishes a [`Snapshot`] at most every 30 ms of wall time.
//! The UI never waits on it: it takes the latest snapshot when there is one.

use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::protocol::ChannelConfig;
use heroic_engine::render::Gpu;
use heroic_engine::scene::Scene;

use crate::snapshot::{self, MissionInfo, MissionSpec, Snapshot};

/// What the UI asks of the simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum SimCommand {
    /// Run the clock.
    Play,
    /// Stop the clock.
    Pause,
    /// Advance this many sim seconds, then pause.
    Step(f32),
    /// Sim seconds per wall second (clamped to 0.1-100).
    Speed(f32),
    /// An operator message to both robots.
    Operator(String),
    /// Replace the mission.
    New(MissionSpec),
}

enum Envelope {
    Command(u64, SimCommand),
    Quit,
}

/// How the simulation starts.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Start with the clock running.
    pub playing: bool,
    /// Sim seconds per wall second.
    pub speed: f32,
    /// The channel every mission runs on (its faults, if any).
    pub channel: ChannelConfig,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            playing: true,
            speed: 10.0,
            channel: ChannelConfig::default(),
        }
    }
}

#[derive(Default)]
struct Shared {
    latest: Mutex<Option<Snapshot>>,
    acked: Mutex<u64>,
    acked_changed: Condvar,
    repaint: Mutex<Option<egui::Context>>,
}

/// The UI's handle on the simulation thread.
pub struct Sim {
    tx: Sender<Envelope>,
    shared: Arc<Shared>,
    next_seq: u64,
    thread: Option<JoinHandle<()>>,
}

impl Sim {
    /// Starts the simulation thread on `spec`. Full mode renders on `gpu` (the console's
    /// own device); with no device the mission runs in lite mode.
    pub fn spawn(spec: MissionSpec, gpu: Option<Gpu>, options: SimOptions) -> Self {
        let (tx, rx) = mpsc::channel();
        let shared = Arc::new(Shared::default());
        let worker = Worker::new(gpu, options, Arc::clone(&shared));
        let thread = std::thread::Builder::new()
            .name("heroic-sim".into())
            .spawn(move || worker.run(spec, rx))
            .ok();
        Self {
            tx,
            shared,
            next_seq: 0,
            thread,
        }
    }

    /// Queues a command; returns its sequence number.
    pub fn send(&mut self, command: SimCommand) -> u64 {
        self.next_seq += 1;
        // A closed channel means the thread is gone; its last snapshot says why.
        let _ = self.tx.send(Envelope::Command(self.next_seq, command));
        self.next_seq
    }

    /// The newest snapshot, if one was published since the last call. Never blocks on
    /// the simulation (it only holds the lock to swap a pointer).
    pub fn take(&self) -> Option<Snapshot> {
        self.shared
            .latest
            .try_lock()
            .ok()
            .and_then(|mut slot| slot.take())
    }

    /// Waits until the simulation has carried out command `seq` (tests and scripted
    /// runs), or `timeout` passes; returns whether it has.
    pub fn wait_for(&self, seq: u64, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        let mut acked = self
            .shared
            .acked
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        while *acked < seq {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            acked = self
                .shared
                .acked_changed
                .wait_timeout(acked, left)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
        true
    }

    /// The context to wake when a snapshot is published.
    pub fn set_repaint(&self, ctx: &egui::Context) {
        let mut slot = self
            .shared
            .repaint
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        if slot.is_none() {
            *slot = Some(ctx.clone());
        }
    }
}

impl Drop for Sim {
    fn drop(&mut self) {
        let _ = self.tx.send(Envelope::Quit);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Publish at most this often while the clock runs.
const PUBLISH_EVERY: Duration = Duration::from_millis(30);
/// Camera pictures at most this often.
const CAMERAS_EVERY: Duration = Duration::from_millis(100);
/// Belief pictures at most this often.
const BELIEFS_EVERY: Duration = Duration::from_millis(200);
/// Longest stretch of stepping before looking at commands again.
const STEP_SLICE: Duration = Duration::from_millis(25);

struct Worker {
    gpu: Option<Gpu>,
    channel: ChannelConfig,
    shared: Arc<Shared>,
    playing: bool,
    speed: f32,
    mission: Option<Mission>,
    info: Option<Arc<MissionInfo>>,
    missions_started: u64,
    pending: Snapshot,
    new_mission: bool,
    last_publish: Instant,
    last_cameras: Instant,
    last_beliefs: Instant,
    cameras_t_s: f32,
    track_t_s: f32,
    debt_s: f32,
    clock: Instant,
    rate: (Instant, f32),
    achieved_speed: f32,
    acked: u64,
    error: Option<String>,
}

impl Worker {
    fn new(gpu: Option<Gpu>, options: SimOptions, shared: Arc<Shared>) -> Self {
        let long_ago = Instant::now()
            .checked_sub(Duration::from_secs(1))
            .unwrap_or_else(Instant::now);
        Self {
            gpu,
            channel: options.channel.clone(),
            shared,
            playing: options.playing,
            speed: options.speed.clamp(0.1, 100.0),
            mission: None,
            info: None,
            missions_started: 0,
            pending: Snapshot::default(),
            new_mission: false,
            last_publish: long_ago,
            last_cameras: long_ago,
            last_beliefs: long_ago,
            cameras_t_s: f32::NEG_INFINITY,
            track_t_s: f32::NEG_INFINITY,
            debt_s: 0.0,
            clock: Instant::now(),
            rate: (Instant::now(), 0.0),
            achieved_speed: 0.0,
            acked: 0,
            error: None,
        }
    }

    fn run(mut self, spec: MissionSpec, rx: Receiver<Envelope>) {
        self.start(spec);
        self.publish(true);
        loop {
            let running = self.mission.as_ref().is_some_and(|m| !m.done()) && self.playing;
            let received = if running {
                match rx.try_recv() {
                    Ok(e) => Some(e),
                    Err(mpsc::TryRecvError::Empty) => None,
                    Err(mpsc::TryRecvError::Disconnected) => return,
                }
            } else {
                match rx.recv_timeout(Duration::from_millis(100)) {
                    Ok(e) => Some(e),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            };
            let mut force = false;
            if let Some(envelope) = received {
                match envelope {
                    Envelope::Quit => return,
                    Envelope::Command(seq, command) => {
                        self.handle(command);
                        self.acked = seq;
                        force = true;
                    }
                }
            }
            if running {
                self.advance();
                // The step that ended the mission (or failed) is always published.
                force |= self.error.is_some() || self.mission.as_ref().is_some_and(|m| m.done());
            } else {
                self.clock = Instant::now();
                self.debt_s = 0.0;
            }
            // Paused with nothing asked: nothing changed, nothing to publish.
            if running || force {
                self.publish(force);
            }
        }
    }

    fn start(&mut self, spec: MissionSpec) {
        self.missions_started += 1;
        self.mission = None;
        self.info = None;
        self.error = None;
        self.cameras_t_s = f32::NEG_INFINITY;
        self.track_t_s = f32::NEG_INFINITY;
        self.pending = Snapshot::default();
        self.new_mission = true;
        let mode = if self.gpu.is_some() {
            Mode::Full
        } else {
            Mode::Lite
        };
        let built = Scene::generate(spec.tier, spec.seed).and_then(|scene| {
            let config = MissionConfig {
                method: spec.method,
                channel: self.channel.clone(),
                ..MissionConfig::default()
            };
            Mission::new(scene, config, mode, self.gpu.as_ref())
        });
        match built {
            Ok(mission) => {
                self.info = Some(Arc::new(MissionInfo {
                    id: self.missions_started,
                    spec,
                    scene: Arc::new(mission.scene().clone()),
                    goal: mission.goal().to_string(),
                    mode: mission.mode(),
                    budget_s: mission.config().budget_s,
                }));
                self.mission = Some(mission);
            }
            Err(e) => self.error = Some(format!("could not start the mission: {e}")),
        }
        self.clock = Instant::now();
        self.debt_s = 0.0;
    }

    fn handle(&mut self, command: SimCommand) {
        match command {
            SimCommand::Play => self.playing = true,
            SimCommand::Pause => self.playing = false,
            SimCommand::Step(s) => {
                self.playing = false;
                // Carried out before the command is acknowledged: a step is atomic.
                self.run_step(s);
            }
            SimCommand::Speed(x) => {
                if x.is_finite() {
                    self.speed = x.clamp(0.1, 100.0);
                }
            }
            SimCommand::Operator(text) => {
                if let Some(m) = self.mission.as_mut() {
                    m.send_operator(&text, &mut self.pending.new_events);
                }
            }
            SimCommand::New(spec) => self.start(spec),
        }
    }

    /// A Step command: `seconds` (at most a minute) as a whole number of physics steps.
    fn run_step(&mut self, seconds: f32) {
        let Some(dt) = self.mission.as_ref().map(|m| m.config().dt_s) else {
            return;
        };
        if !(seconds.is_finite() && seconds > 0.0) {
            return;
        }
        let steps = (seconds.min(60.0) / dt).round() as u64;
        for _ in 0..steps {
            if !self.step_once() {
                break;
            }
        }
    }

    /// One mission step; false when the mission cannot go on.
    fn step_once(&mut self) -> bool {
        let Some(mission) = self.mission.as_mut() else {
            return false;
        };
        if mission.done() {
            return false;
        }
        if let Err(e) = mission.step(&mut self.pending.new_events) {
            // The mission pauses; its log so far stays with the UI.
            self.error = Some(format!(
                "the mission stopped at t = {:.1} s: {e}",
                mission.t_s()
            ));
            self.playing = false;
            return false;
        }
        let t = mission.t_s();
        if t - self.track_t_s >= 1.0 - 1e-3 {
            self.track_t_s = t;
            self.pending.new_track[0].push(mission.uav().position_m);
            self.pending.new_track[1].push(mission.ugv().position_m);
        }
        true
    }

    /// Steps to keep pace with the wall clock at the asked speed, for one slice at most.
    fn advance(&mut self) {
        let now = Instant::now();
        let wall = now.duration_since(self.clock).as_secs_f32();
        self.clock = now;
        let Some(dt) = self.mission.as_ref().map(|m| m.config().dt_s) else {
            return;
        };
        // Never owe more than a quarter second of wall time: a slow machine runs slower,
        // it does not spiral.
        self.debt_s = (self.debt_s + wall * self.speed).min(self.speed * 0.25 + dt);
        let started = Instant::now();
        let mut stepped = 0.0;
        while self.debt_s >= dt && started.elapsed() < STEP_SLICE {
            if !self.step_once() {
                break;
            }
            self.debt_s -= dt;
            stepped += dt;
        }
        self.rate.1 += stepped;
        let span = self.rate.0.elapsed().as_secs_f32();
        if span >= 1.0 {
            self.achieved_speed = self.rate.1 / span;
            self.rate = (Instant::now(), 0.0);
        }
        if self.debt_s < dt {
            // Ahead of the clock: sleep until the next step is due (bounded).
            let wait = ((dt - self.debt_s) / self.speed).clamp(0.0, 0.02);
            std::thread::sleep(Duration::from_secs_f32(wait));
        }
    }

    fn publish(&mut self, force: bool) {
        let now = Instant::now();
        if !force && now.duration_since(self.last_publish) < PUBLISH_EVERY {
            return;
        }
        self.last_publish = now;
        let mut snap = std::mem::take(&mut self.pending);
        snap.acked = self.acked;
        snap.playing = self.playing;
        snap.speed = self.speed;
        snap.achieved_speed = if self.playing {
            self.achieved_speed
        } else {
            0.0
        };
        snap.error.clone_from(&self.error);
        if self.new_mission {
            snap.mission.clone_from(&self.info);
            self.new_mission = false;
        }
        if let Some(mission) = self.mission.as_ref() {
            snap.t_s = mission.t_s();
            snap.robots = snapshot::robot_views(mission);
            snap.outcome = mission.outcome().cloned();
            let reflexed = (mission.t_s() - self.cameras_t_s).abs() > 1e-3;
            if reflexed && (force || now.duration_since(self.last_cameras) >= CAMERAS_EVERY) {
                snap.cameras = snapshot::camera_views(mission);
                self.cameras_t_s = mission.t_s();
                self.last_cameras = now;
            }
            if force || now.duration_since(self.last_beliefs) >= BELIEFS_EVERY {
                snap.beliefs = Some(snapshot::belief_views(mission));
                self.last_beliefs = now;
            }
        }
        {
            let mut slot = self
                .shared
                .latest
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            if let Some(older) = slot.take() {
                snap.absorb_older(older);
            }
            *slot = Some(snap);
        }
        {
            let mut acked = self
                .shared
                .acked
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            *acked = self.acked;
            self.shared.acked_changed.notify_all();
        }
        if let Some(ctx) = self
            .shared
            .repaint
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .as_ref()
        {
            ctx.request_repaint();
        }
    }
}
