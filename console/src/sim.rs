//! The simulation thread. It owns the mission, steps it at the asked speed, carries out the
//! UI's commands in order and publishes a [`Snapshot`] at most every 30 ms of wall time.
//! The UI never waits on it: it takes the latest snapshot when there is one.

use heroic_engine::error::panic_text;
use std::collections::VecDeque;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use heroic_engine::mission::{Mission, MissionConfig, Mode, OperatorInput};
use heroic_engine::perception::vlm::RecordedVerdicts;
use heroic_engine::planner::{PlannerConfig, SharedModel, TurnService};
use heroic_engine::protocol::ChannelConfig;
use heroic_engine::record::{self, Rates, Recorders};
use heroic_engine::render::Gpu;
use heroic_engine::replay::{EventsLog, ForkPlan, Header};
use heroic_engine::scene::Scene;

use crate::snapshot::{self, MissionInfo, MissionSpec, Snapshot};
use crate::whatif::{self, ForkView};

mod controls;
mod cycle;
mod planner;
mod publish;
mod start;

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
    /// Replace the mission (a live one: a replay's console leaves the replay).
    New(MissionSpec),
    /// Go to sim time t: ahead by stepping, back by re-running the mission from its
    /// inputs (a replay's recorded ones, or the live mission's own so far).
    Seek(f32),
    /// A what-if fork at sim time t with one more operator message: both branches run to
    /// their end on their own thread and arrive in a later snapshot.
    Fork {
        /// The fork point, sim seconds.
        at_s: f32,
        /// The operator's message there.
        text: String,
    },
    /// Start or stop recording the mission (.rrd where built with Rerun, and .events).
    Record(bool),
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
    /// When a mission ends, start the next seed of its tier and method (long runs), and
    /// audit each ended mission's log (`heroic gui --cycle`; the result goes to stderr).
    pub cycle: bool,
    /// Replay this recorded mission (its scene, settings and operator inputs) instead of
    /// generating one.
    pub replay: Option<Arc<EventsLog>>,
    /// Record every mission to these paths (`.rrd`, `.mcap`, `.events`); a second
    /// mission's files get `-2`, a third's `-3`. Empty: recording starts from the toggle,
    /// into the current directory.
    pub record: Vec<PathBuf>,
    /// Who takes HEROIC's planner turns in the missions this console starts (a replay
    /// keeps its recording's).
    pub planner: PlannerConfig,
    /// The language model, opened once, that answers them (and a replay's turns past its
    /// recording); `None` for the scripted planner.
    pub planner_model: Option<SharedModel>,
    /// Whether that model writes HEROIC's cue prior for each brief (else the documented
    /// table).
    pub model_cue_prior: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            playing: true,
            speed: 10.0,
            channel: ChannelConfig::default(),
            cycle: false,
            replay: None,
            record: Vec::new(),
            planner: PlannerConfig::default(),
            planner_model: None,
            model_cue_prior: true,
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
    /// A component panicked: the mission cannot go on (a new one can).
    broken: bool,
    /// Start the next seed when a mission ends, and audit each ended mission's log.
    cycle: bool,
    /// The last mission asked for (the cycle's next is its next seed).
    last_spec: MissionSpec,
    /// The mission's events so far (the audit when it ends, recordings started mid-way).
    log: Vec<heroic_engine::mission::Event>,
    /// The recorded mission being replayed, if any.
    replay: Option<Arc<EventsLog>>,
    /// The replay's inputs not yet sent.
    inputs: VecDeque<OperatorInput>,
    /// Where to record (empty: default names in the current directory).
    record_paths: Vec<PathBuf>,
    /// Whether recording is on.
    recording: bool,
    /// The open recording, while recording.
    sinks: Option<Recorders>,
    /// Recordings started in this console (default file names count them).
    recordings: u64,
    /// What the last recording left: where it went, or why it stopped.
    record_note: Option<String>,
    /// A fork being computed.
    fork: Option<mpsc::Receiver<Result<Arc<ForkView>, String>>>,
    /// The planner of generated missions, its model and the cue priors it wrote.
    planner: planner::Planning,
    /// Tests: panic inside the mission's step at this sim time.
    #[cfg(test)]
    panic_at_s: Option<f32>,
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
            broken: false,
            cycle: options.cycle,
            last_spec: MissionSpec::default(),
            log: Vec::new(),
            replay: options.replay.clone(),
            inputs: VecDeque::new(),
            record_paths: options.record.clone(),
            recording: !options.record.is_empty(),
            sinks: None,
            recordings: 0,
            record_note: None,
            fork: None,
            planner: planner::Planning::new(&options),
            #[cfg(test)]
            panic_at_s: None,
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
            force |= self.poll_fork();
            if self.cycle && self.over() {
                self.publish(true);
                self.next_in_cycle();
                continue;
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

    fn handle(&mut self, command: SimCommand) {
        match command {
            SimCommand::Play => self.playing = !self.broken,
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
                if let Some(m) = self.mission.as_mut().filter(|_| !self.broken) {
                    let events = &mut self.pending.new_events;
                    let logged = events.len();
                    let sent = catch_unwind(AssertUnwindSafe(|| m.send_operator(&text, events)));
                    self.log
                        .extend_from_slice(&self.pending.new_events[logged..]);
                    if let Err(payload) = sent {
                        self.fail(&panic_text(payload.as_ref()));
                    }
                }
            }
            SimCommand::New(spec) => {
                self.replay = None;
                self.start(spec);
            }
            SimCommand::Seek(t_s) => self.seek(t_s),
            SimCommand::Fork { at_s, text } => self.fork(at_s, text),
            SimCommand::Record(on) => {
                self.recording = on;
                if on {
                    self.start_recording();
                } else {
                    self.stop_recording();
                }
            }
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

    /// A component panicked: the mission stops for good (the thread, the log so far and
    /// the console stay; a new mission can start).
    fn fail(&mut self, what: &str) {
        let t_s = self.mission.as_ref().map_or(0.0, Mission::t_s);
        self.error = Some(format!(
            "a component panicked at t = {t_s:.1} s ({what}); the mission is stopped"
        ));
        self.playing = false;
        self.broken = true;
    }

    /// One mission step; false when the mission cannot go on.
    fn step_once(&mut self) -> bool {
        #[cfg(test)]
        let panic_at_s = self.panic_at_s;
        let Some(mission) = self.mission.as_mut().filter(|_| !self.broken) else {
            return false;
        };
        if mission.done() {
            return false;
        }
        let events = &mut self.pending.new_events;
        let logged = events.len();
        let inputs = &mut self.inputs;
        let stepped = catch_unwind(AssertUnwindSafe(|| {
            #[cfg(test)]
            if panic_at_s.is_some_and(|t| mission.t_s() >= t) {
                panic!("injected failure");
            }
            while let Some(input) = inputs
                .front()
                .filter(|i| i.after_step <= mission.step_index())
                .cloned()
            {
                inputs.pop_front();
                mission.send_operator(&input.text, events);
            }
            mission.step(events)
        }));
        self.log
            .extend_from_slice(&self.pending.new_events[logged..]);
        if let (Some(sinks), Some(mission)) = (self.sinks.as_mut(), self.mission.as_ref()) {
            sinks.record(mission, &self.log);
            if mission.done() {
                self.stop_recording();
            }
        }
        let Some(mission) = self.mission.as_mut() else {
            return false;
        };
        match stepped {
            Ok(Ok(())) => {}
            Ok(Err(e)) => {
                // The mission pauses; its log so far stays with the UI.
                self.error = Some(format!(
                    "the mission stopped at t = {:.1} s: {e}",
                    mission.t_s()
                ));
                self.playing = false;
                return false;
            }
            Err(payload) => {
                self.fail(&panic_text(payload.as_ref()));
                return false;
            }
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A panic inside the mission's step stops that mission with the error the banner
    /// shows and keeps the events so far; the thread's worker goes on, and a new mission
    /// starts and steps.
    #[test]
    fn a_panicking_component_stops_the_mission_not_the_console() {
        let shared = Arc::new(Shared::default());
        let options = SimOptions {
            playing: false,
            ..SimOptions::default()
        };
        let mut worker = Worker::new(None, options, shared);
        let spec = MissionSpec {
            tier: heroic_engine::scene::Tier::Forest,
            seed: 1,
            method: heroic_engine::agent::Method::Heroic,
        };
        worker.start(spec);
        worker.panic_at_s = Some(5.0);
        worker.handle(SimCommand::Step(10.0));
        let error = worker.error.clone().unwrap_or_default();
        assert!(
            error.contains("panicked at t = 5.0 s") && error.contains("injected"),
            "{error}"
        );
        assert!(
            !worker.pending.new_events.is_empty(),
            "the log so far is kept"
        );
        worker.handle(SimCommand::Play);
        assert!(!worker.playing, "a broken mission does not play");
        worker.handle(SimCommand::Operator("go north".into()));
        worker.panic_at_s = None;
        worker.handle(SimCommand::New(spec));
        assert!(worker.error.is_none() && !worker.broken);
        worker.handle(SimCommand::Step(3.0));
        let t = worker.mission.as_ref().map_or(0.0, Mission::t_s);
        assert!((t - 3.0).abs() < 0.05, "the new mission steps: t = {t}");
    }
}
