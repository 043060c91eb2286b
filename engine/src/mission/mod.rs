//! The mission runner: a simulated clock with a fixed step, both robots ticked in a fixed
//! order, the sensing stage once a second for both robots, the peer channel, the scoring
//! and the event log.
//!
//! `Mission::new(scene, config)` (or `Mission::on_site(site, ..)`, several methods on one
//! shared [`Site`]); `mission.step(&mut events)` advances one step;
//! `mission.send_operator(text)` injects an operator message; `mission.outcome()`. An
//! episode is a pure function of (scene, config): same inputs, same event log. Each robot's
//! state is its slot in the crew ([`crew`]); the co-arrival criterion is [`score`]'s, the
//! scoring of the team's own claim beside it [`claim`]'s, and how a mission ended
//! [`outcome`]'s.

mod audit;
mod claim;
mod config;
mod crew;
mod events;
mod failure;
pub mod file;
mod outcome;
mod score;
mod streams;
mod timing;

use std::sync::Arc;

use serde::{Deserialize, Serialize};

pub use crate::perception::Mode;
pub use audit::{audit, audit_saved, Delivery, Incomplete};
pub use config::MissionConfig;
pub use events::{log_hash, Event, Fnv1a};
pub use failure::FailureCause;
pub use file::MissionFile;
pub use outcome::{Outcome, OUTCOME_FORMAT_VERSION};
pub use streams::stream_key;
pub use timing::StageTimes;

use heroic_robot::agent::{Agent, Method};
use heroic_robot::camera::CameraPose;
use heroic_robot::camera::Intrinsics;
use heroic_robot::perception::Detection;
use heroic_robot::protocol::{self, Channel, KeyMaker, Roster, Sender, Signer};
use heroic_robot::scale_law::{AltitudeRule, ScaleLaw};

use crate::error::Result;
use crate::perception::vlm::Unattached;
use crate::perception::{camera_poses, Frame, Gpu, SensingStage, Verifier};
use crate::planner::{ModelAnswer, TurnService};
use crate::rng::Rng;
use crate::scene::Scene;
use crate::world::{Uav, UavParams, Ugv, UgvParams, World};
use crew::{Crew, CrewSetup, TickCtx};
use score::Scorer;

/// A generated scene and the physics world built from it. Both are static through a
/// mission, so the missions of several methods on one (tier, seed) can share one site
/// (building the world is most of a lite mission's setup).
pub struct Site {
    scene: Scene,
    world: World,
}

impl Site {
    /// Builds the world of `scene`.
    pub fn new(scene: Scene) -> Result<Arc<Self>> {
        let world = World::from_scene(&scene)?;
        Ok(Arc::new(Self { scene, world }))
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
}

/// A running mission.
pub struct Mission {
    site: Arc<Site>,
    config: MissionConfig,
    crew: Crew,
    stage: SensingStage,
    goal: String,
    channel: Channel,
    /// The three parties' public keys.
    roster: Roster,
    /// The operator's signing key.
    operator: Signer,
    step_index: u64,
    scorer: Scorer,
    times: StageTimes,
    /// Every envelope the channel handed over, for the completeness [`audit`].
    deliveries: Vec<Delivery>,
    /// Every operator text handed to [`Mission::send_operator`], with the step it came
    /// after: what a replay feeds back ([`crate::replay`]).
    inputs: Vec<OperatorInput>,
    /// Who answers the agents' turns when a language model plans.
    turns: Option<TurnService>,
    /// Every language-model answer that entered, in order: what a replay feeds back.
    answers: Vec<ModelAnswer>,
}

/// One operator text as the mission received it: after step `after_step` (sim time
/// `after_step * dt_s`), before the next. A replay sends the same text at the same step.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OperatorInput {
    /// The steps taken before it arrived.
    pub after_step: u64,
    /// The text as typed (before the mission's clean-up, which the replay repeats).
    pub text: String,
}

/// Physics wall time is read on one step in this many and scaled up ([`StageTimes`]).
const PHYSICS_TIMED_EVERY: u64 = 8;

/// The team at mission start: the UGV at its spawn, the UAV already airborne, hovering at
/// the scale law's altitude above its spawn with the law's camera decline.
pub fn spawn_bodies(world: &World, scene: &Scene, law: &ScaleLaw) -> (Uav, Ugv) {
    let uav = Uav::hovering(
        world,
        scene.spawn.uav_m,
        law.altitude_m,
        scene.spawn.heading_rad,
        law.camera_decline_rad,
        UavParams::default(),
    );
    let ugv = Ugv::new(
        world,
        scene.spawn.ugv_m,
        scene.spawn.heading_rad,
        UgvParams::default(),
    );
    (uav, ugv)
}

/// The team's cameras at mission start, UAV first: [`spawn_bodies`] on the world of
/// `scene`, with the scale law of its brief.
pub fn start_poses(scene: &Scene) -> Result<(CameraPose, CameraPose)> {
    let world = World::from_scene(scene)?;
    let (_, law) = ScaleLaw::from_text(&scene.mission)?;
    let (uav, ugv) = spawn_bodies(&world, scene, &law);
    let [uav, ugv] = camera_poses(&uav, &ugv);
    Ok((uav, ugv))
}

/// The law a mission's robots start from: the brief's, with the scale-altitude ablation's
/// rule where it is in force. Ablations are HEROIC's: a baseline with one is refused.
fn mission_law(law: ScaleLaw, config: &MissionConfig) -> Result<ScaleLaw> {
    use heroic_robot::agent::Ablation;
    if !config.ablations.is_none() && config.method != Method::Heroic {
        return Err(heroic_robot::error::InputError::invalid(
            "mission config",
            "method",
            config.method,
            "ablations apply to heroic only",
        )
        .into());
    }
    Ok(if config.ablations.has(Ablation::NoScaleAltitude) {
        law.with_altitude_rule(AltitudeRule::AtRangeLimit, &Intrinsics::PAPER)
    } else {
        law
    })
}

impl Mission {
    /// A mission on `scene` with perception `mode`; full mode renders on `gpu` (or a new
    /// headless device).
    pub fn new(scene: Scene, config: MissionConfig, mode: Mode, gpu: Option<&Gpu>) -> Result<Self> {
        let started = std::time::Instant::now();
        let mut mission = Self::on_site(Site::new(scene)?, config, mode, gpu)?;
        mission.times.setup_s = started.elapsed().as_secs_f64();
        Ok(mission)
    }

    /// [`Mission::new`] on a site already built (shared with other missions on it).
    pub fn on_site(
        site: Arc<Site>,
        config: MissionConfig,
        mode: Mode,
        gpu: Option<&Gpu>,
    ) -> Result<Self> {
        let started = std::time::Instant::now();
        let (scene, world) = (&site.scene, &site.world);
        let (brief, law) = ScaleLaw::from_text_with(&scene.mission, &config.goal_estimates)?;
        let law = mission_law(law, &config)?;
        let goal = brief.goal.noun.clone();
        let seed = stream_key(scene);
        let mut stage = SensingStage::new(mode, scene, gpu, seed, &goal)?;
        // A vision model's mission never falls back on the calibrated verifier (which reads
        // the renderer's ids): unsure until the runner attaches the model or a recording's
        // verdicts.
        if mode == Mode::Full && !config.verifier.is_calibrated() {
            stage.set_verifiers([Box::new(Unattached), Box::new(Unattached)])?;
        }
        let (uav, ugv) = spawn_bodies(world, scene, &law);
        // Fresh random keys: nothing a party holds (its setup carries the stream key) can
        // derive another party's; signatures never enter the log.
        let keys = KeyMaker::fresh().map_err(|e| crate::EngineError::World(e.to_string()))?;
        let setup = CrewSetup {
            scene,
            brief: &brief,
            law,
            method: config.method,
            ablations: config.ablations,
            seed,
            keys: &keys,
            external_planner: !config.planner.is_scripted(),
            cue_prior: config
                .cue_prior
                .as_ref()
                .map(|cues| cues.iter().map(|c| (c.label.clone(), c.weight)).collect()),
        };
        let crew = Crew::new(&setup, uav, ugv);
        let operator = keys.signer(Sender::Operator);
        let channel = Channel::new(config.channel.clone(), Rng::new(seed, "channel"));
        let scorer = Scorer::new(scene);
        Ok(Self {
            site,
            config,
            crew,
            stage,
            goal,
            channel,
            roster: keys.roster().clone(),
            operator,
            step_index: 0,
            deliveries: Vec::new(),
            inputs: Vec::new(),
            turns: None,
            answers: Vec::new(),
            scorer,
            times: StageTimes {
                setup_s: started.elapsed().as_secs_f64(),
                ..StageTimes::default()
            },
        })
    }

    /// Sim time, seconds.
    pub fn t_s(&self) -> f32 {
        self.step_index as f32 * self.config.dt_s
    }

    /// Steps taken so far.
    pub fn step_index(&self) -> u64 {
        self.step_index
    }

    /// Steps between reflex ticks (the reflex runs on the steps that are multiples of it).
    pub fn reflex_period_steps(&self) -> u64 {
        ((self.config.reflex_period_s / self.config.dt_s).round() as u64).max(1)
    }

    /// Every operator text received so far, in order, with the step it came after.
    pub fn inputs(&self) -> &[OperatorInput] {
        &self.inputs
    }

    /// Every language-model answer that entered so far, in order (empty for the scripted
    /// planner).
    pub fn answers(&self) -> &[ModelAnswer] {
        &self.answers
    }

    /// Attaches the service that answers the agents' turns (a live backend, or a
    /// replay's recorded answers). Without one, a mission whose config names a language
    /// model gives its agents' first turns up: they go reflex-only.
    pub fn attach_planner(&mut self, service: TurnService) {
        self.turns = Some(service);
    }

    /// Puts `verifiers` (UAV first) in the full-mode stage's place of the calibrated ones:
    /// a vision model's ([`VerifierBackend::open`]) or a replay's recorded verdicts. Lite
    /// mode refuses (no frames to show).
    pub fn attach_verifiers(&mut self, verifiers: [Box<dyn Verifier + Send>; 2]) -> Result<()> {
        self.stage.set_verifiers(verifiers)
    }

    /// The planner service, if one is attached.
    pub fn planner(&self) -> Option<&TurnService> {
        self.turns.as_ref()
    }

    /// The scene (the console and the scorer may look; agents cannot).
    pub fn scene(&self) -> &Scene {
        self.site.scene()
    }

    /// The UAV's body.
    pub fn uav(&self) -> &Uav {
        &self.crew.uav.body.uav
    }

    /// The UGV's body.
    pub fn ugv(&self) -> &Ugv {
        &self.crew.ugv.body
    }

    /// The agents, UAV first.
    pub fn agents(&self) -> [&Agent; 2] {
        self.crew.agents()
    }

    /// The three parties' public keys (to check recorded envelopes).
    pub fn roster(&self) -> &Roster {
        &self.roster
    }

    /// A copy of `party`'s signer as that party holds it, its own key and sequence
    /// counter: what an attacker who took the party over would hold. For fault-injection
    /// tests (forging a partner's messages with it must fail); nothing in a mission calls it.
    pub fn leaked_signer(&self, party: Sender) -> Signer {
        match party {
            Sender::Uav => self.crew.uav.signer().clone(),
            Sender::Ugv => self.crew.ugv.signer().clone(),
            Sender::Operator => self.operator.clone(),
        }
    }

    /// The last rendered frames (full mode), UAV first.
    pub fn last_frames(&self) -> &[std::sync::Arc<Frame>] {
        self.stage.last_frames()
    }

    /// The detector's boxes of the last reflex tick, UAV first.
    pub fn last_detections(&self) -> [&[Detection]; 2] {
        [
            &self.crew.uav.last_detections,
            &self.crew.ugv.last_detections,
        ]
    }

    /// The perception mode.
    pub fn mode(&self) -> Mode {
        self.stage.mode()
    }

    /// The mission settings.
    pub fn config(&self) -> &MissionConfig {
        &self.config
    }

    /// The goal noun both robots search for.
    pub fn goal(&self) -> &str {
        &self.goal
    }

    /// The outcome, once the mission has ended.
    pub fn outcome(&self) -> Option<&Outcome> {
        self.scorer.outcome()
    }

    /// Wall time spent so far in each stage (for benchmarks; never part of the event log).
    pub fn times(&self) -> &StageTimes {
        &self.times
    }

    /// Every envelope the channel has handed over so far, to either robot or the operator
    /// (for the completeness [`audit`] of the event log).
    pub fn deliveries(&self) -> &[Delivery] {
        &self.deliveries
    }

    /// Deliveries the channel's faults lost so far (dropped, or due in an outage).
    pub fn deliveries_lost(&self) -> u64 {
        self.channel.lost()
    }

    /// Whether the mission has ended.
    pub fn done(&self) -> bool {
        self.scorer.outcome().is_some()
    }

    /// Sends an operator message to both robots. Empty or oversized text, or text that
    /// imitates a robot's tag, is sent as plain operator text with a warning in the log.
    /// After the mission's end nothing is sent or recorded (the log ends with the outcome).
    pub fn send_operator(&mut self, text: &str, events: &mut Vec<Event>) {
        if self.done() {
            return;
        }
        self.inputs.push(OperatorInput {
            after_step: self.step_index,
            text: text.to_string(),
        });
        let t = self.t_s();
        let mut clean: String = text.trim().chars().filter(|c| !c.is_control()).collect();
        if clean.is_empty() {
            events.push(Event::OperatorWarning {
                t_s: t,
                warning: "empty operator message not sent".into(),
            });
            return;
        }
        if clean.chars().count() > 500 {
            clean = clean.chars().take(500).collect();
            events.push(Event::OperatorWarning {
                t_s: t,
                warning: "operator message cut to 500 characters".into(),
            });
        }
        if clean.starts_with('[') {
            events.push(Event::OperatorWarning {
                t_s: t,
                warning: "operator text that looks like a robot tag is sent as plain operator text"
                    .into(),
            });
            clean = format!("operator says: {}", clean.trim_start_matches('['));
        }
        events.push(Event::Message {
            t_s: t,
            from: Sender::Operator,
            tag: None,
            text: clean.clone(),
        });
        let envelope = self.operator.seal(clean, t);
        self.channel.send(envelope, t);
    }

    /// Posts a raw envelope to one robot (tests inject forged and malformed traffic).
    pub fn inject(&mut self, envelope: protocol::Envelope, to: Sender) {
        let t = self.t_s();
        self.channel.post(envelope, to, t);
    }

    /// Advances one step: physics (UGV, then UAV), the messages in flight, the reflex once
    /// a period (UAV, then UGV), then the score: the team's claims among the events this
    /// step appended to `events` ([MISSION COMPLETE] messages, gate passes), then the
    /// co-arrival criterion.
    pub fn step(&mut self, events: &mut Vec<Event>) -> Result<()> {
        if self.done() {
            return Ok(());
        }
        self.step_index += 1;
        let t = self.t_s();
        let dt = self.config.dt_s;
        let logged = events.len();

        // Physics: each robot toward its command (its wall time sampled, one step in
        // PHYSICS_TIMED_EVERY: a clock read costs about what a step in open ground does).
        let clock = self
            .step_index
            .is_multiple_of(PHYSICS_TIMED_EVERY)
            .then(std::time::Instant::now);
        self.crew.move_bodies(&self.site.world, dt);
        if let Some(clock) = clock {
            self.times.physics_s += PHYSICS_TIMED_EVERY as f64 * clock.elapsed().as_secs_f64();
        }

        // Messages in flight.
        for (to, envelope) in self.channel.deliver(t) {
            self.deliveries.push(Delivery::of(to, &envelope));
            if let Some(Err(e)) = self.crew.receive(to, &envelope) {
                events.push(Event::Rejected {
                    t_s: t,
                    to,
                    reason: e.to_string(),
                });
            }
        }

        // Language-model answers due now (they act at the robot's next tick).
        self.answers_due(t, events);

        // The reflex, once a second, UAV then UGV.
        if self.step_index.is_multiple_of(self.reflex_period_steps()) {
            self.reflex(t, events)?;
            self.ask_planner();
        }

        let (scene, team_xy_m) = (&self.site.scene, self.crew.positions_xy_m());
        self.scorer.observe(scene, &events[logged..]);
        self.scorer.score(scene, team_xy_m, dt, t, events);
        if self.scorer.outcome().is_none() && t >= self.config.budget_s {
            self.scorer.finish(scene, team_xy_m, t, false, events);
        }
        Ok(())
    }

    /// Both robots' reflex tick: the sensing stage for both, then each robot's tick, UAV
    /// first.
    fn reflex(&mut self, t: f32, events: &mut Vec<Event>) -> Result<()> {
        let (world, crew) = (&self.site.world, &mut self.crew);
        let poses = camera_poses(&crew.uav.body.uav, &crew.ugv.body);
        let clock = std::time::Instant::now();
        let [uav, ugv] = self.stage.sense(
            world,
            poses,
            &self.goal,
            [crew.uav.verify_at, crew.ugv.verify_at],
            [
                crew.uav.agent.depth_read_range_m(),
                crew.ugv.agent.depth_read_range_m(),
            ],
        )?;
        self.times.sensing_s += clock.elapsed().as_secs_f64();
        let clock = std::time::Instant::now();
        let ctx = TickCtx {
            t_s: t,
            world,
            goal: &self.goal,
        };
        let [uav_pose, ugv_pose] = poses;
        crew.uav
            .reflex(&ctx, uav_pose, uav, &mut self.channel, events);
        crew.ugv
            .reflex(&ctx, ugv_pose, ugv, &mut self.channel, events);
        self.times.agents_s += clock.elapsed().as_secs_f64();
        self.scorer
            .observe_beliefs(&self.site.scene, self.crew.agents());
        Ok(())
    }

    /// Hands each language-model answer due at this step to its agent, logged and kept.
    fn answers_due(&mut self, t: f32, events: &mut Vec<Event>) {
        let Some(service) = self.turns.as_mut() else {
            return;
        };
        for a in service.due(self.step_index, t) {
            let agent = match a.robot {
                Sender::Uav => &mut self.crew.uav.agent,
                _ => &mut self.crew.ugv.agent,
            };
            match crate::planner::service::to_agent(&a) {
                Ok(answer) => agent.answer_turn(answer),
                Err(failure) => agent.turn_failed(failure),
            }
            events.push(Event::Agent {
                t_s: t,
                robot: a.robot,
                decision: heroic_robot::agent::AgentEvent::PlannerAnswer {
                    turn: a.turn,
                    model: format!("{}/{}", a.backend, a.model),
                    latency_s: a.latency_s,
                    answer: a
                        .answer
                        .clone()
                        .or_else(|| a.error.clone())
                        .unwrap_or_default(),
                    ok: a.answer.is_some(),
                },
            });
            self.answers.push(a);
        }
    }

    /// Sends the turns the agents started this tick to the planner service; without one,
    /// the turn fails and the agent goes reflex-only.
    fn ask_planner(&mut self) {
        for robot in [Sender::Uav, Sender::Ugv] {
            let (request, agent) = match robot {
                Sender::Uav => (self.crew.uav.turn_request.take(), &mut self.crew.uav.agent),
                _ => (self.crew.ugv.turn_request.take(), &mut self.crew.ugv.agent),
            };
            let Some(request) = request else { continue };
            match self.turns.as_mut() {
                Some(service) => service.ask(request),
                None => agent.turn_failed(heroic_robot::agent::TurnFailure {
                    turn: request.turn,
                    reason: "no planner backend is attached to this mission".into(),
                    give_up: true,
                }),
            }
        }
    }

    /// Runs to the end; returns the outcome and the event log.
    pub fn run(&mut self) -> Result<(Outcome, Vec<Event>)> {
        let mut events = Vec::new();
        while !self.done() {
            self.step(&mut events)?;
        }
        let outcome = self
            .scorer
            .outcome()
            .cloned()
            .unwrap_or_else(|| self.scorer.unended(self.t_s()));
        Ok((outcome, events))
    }
}
