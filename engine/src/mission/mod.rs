//! The mission runner: a simulated clock with a fixed step, both robots ticked in a fixed
//! order, the detector stage once a second per robot, the peer channel, the co-arrival
//! success criterion (paper, Eq. success) and the event log.
//!
//! `Mission::new(scene, config)` (or `Mission::on_site(site, ..)`, several methods on one
//! shared [`Site`]); `mission.step(&mut events)` advances one step;
//! `mission.send_operator(text)` injects an operator message; `mission.outcome()`. An
//! episode is a pure function of (scene, config): same inputs, same event log.

mod events;
mod sensing;
mod timing;

use std::sync::Arc;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

pub use events::{log_hash, Event, Fnv1a};
pub use sensing::Mode;
pub use timing::StageTimes;

use heroic_robot::agent::{Agent, AgentSetup, Command, Method, RobotState, Tick};
use heroic_robot::perception::{Detection, Observation, Verdict};
use heroic_robot::protocol::{
    self, Channel, ChannelConfig, Inbox, Keyring, Message, Sender, Signer,
};
use heroic_robot::scale_law::{MissionBrief, ScaleLaw};

use crate::error::Result;
use crate::paper;
use crate::render::{uav_camera, ugv_camera, Gpu};
use crate::rng::Rng;
use crate::scene::Scene;
use crate::world::{Uav, UavParams, Ugv, UgvParams, World};

/// Mission settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissionConfig {
    /// Physics step, seconds.
    pub dt_s: f32,
    /// Reflex and detector period, seconds (1 Hz).
    pub reflex_period_s: f32,
    /// Budget T_max, simulated seconds.
    pub budget_s: f32,
    /// The method.
    pub method: Method,
    /// The channel's impairments.
    pub channel: ChannelConfig,
}

impl Default for MissionConfig {
    fn default() -> Self {
        Self {
            dt_s: 0.1,
            reflex_period_s: paper::REFLEX_PERIOD_S,
            budget_s: paper::MISSION_BUDGET_S,
            method: Method::Heroic,
            channel: ChannelConfig::default(),
        }
    }
}

/// How a mission ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Both robots held the primary victim's radii for the dwell within the budget.
    pub success: bool,
    /// T*, the time the dwell completed, seconds.
    pub t_star_s: Option<f32>,
    /// Mission time at the end, seconds.
    pub ended_s: f32,
    /// Final planar distance of the UAV to the primary victim, metres.
    pub uav_distance_m: f32,
    /// Final planar distance of the UGV, metres.
    pub ugv_distance_m: f32,
    /// Every victim co-arrived at, in order.
    pub victims_found: Vec<u32>,
}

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
    uav: Uav,
    ugv: Ugv,
    agents: [Agent; 2],
    stage: sensing::Stage,
    goal: String,
    channel: Channel,
    keyring: Keyring,
    signers: [Signer; 3],
    inboxes: [Inbox; 2],
    delivered: [Vec<Message>; 2],
    commands: [Command; 2],
    stalled: [bool; 2],
    uav_stall_s: f32,
    /// The ground heights under the UAV's commands, remembered (a command stands for a
    /// second, ten physics steps).
    uav_command_ground: crate::world::GroundMemo,
    verify: [Option<Vec3>; 2],
    verdicts: [Option<Verdict>; 2],
    last_detections: [Vec<Detection>; 2],
    step_index: u64,
    dwell_s: Vec<(u32, f32)>,
    found: Vec<u32>,
    outcome: Option<Outcome>,
    times: StageTimes,
}

const UAV: usize = 0;
const UGV: usize = 1;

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
        let (brief, law) = ScaleLaw::from_text(&scene.mission)?;
        let goal = brief.goal.noun.clone();
        let seed = scene.seed ^ (u64::from(config.method as u8) << 56);
        let stage = sensing::Stage::new(mode, scene, gpu, seed, &goal)?;
        let (uav, ugv) = spawn_bodies(world, scene, &law);
        let setup = |robot: Sender, brief: &MissionBrief| AgentSetup {
            robot,
            brief: brief.clone(),
            law,
            disk_centre_m: scene.search_disk.centre_m,
            disk_radius_m: scene.search_disk.radius_m,
            method: config.method,
            seed,
        };
        let agents = [
            Agent::new(setup(Sender::Uav, &brief)),
            Agent::new(setup(Sender::Ugv, &brief)),
        ];
        let keyring = Keyring::from_seed(seed, &format!("{}/{}", scene.tier, scene.seed));
        let signers = [
            keyring.signer(Sender::Uav),
            keyring.signer(Sender::Ugv),
            keyring.signer(Sender::Operator),
        ];
        let inbox = |s| {
            Inbox::new(
                s,
                keyring.clone(),
                scene.search_disk.centre_m,
                scene.search_disk.radius_m,
            )
        };
        let inboxes = [inbox(Sender::Uav), inbox(Sender::Ugv)];
        let channel = Channel::new(config.channel, Rng::new(seed, "channel"));
        let commands = [
            Command {
                target_m: uav.position_m,
                gimbal_decline_rad: law.camera_decline_rad,
            },
            Command {
                target_m: ugv.position_m,
                gimbal_decline_rad: 0.0,
            },
        ];
        let dwell_s = scene.truth.target_ids.iter().map(|id| (*id, 0.0)).collect();
        Ok(Self {
            site,
            config,
            uav,
            ugv,
            agents,
            stage,
            goal,
            channel,
            keyring,
            signers,
            inboxes,
            delivered: [Vec::new(), Vec::new()],
            commands,
            stalled: [false; 2],
            uav_stall_s: 0.0,
            uav_command_ground: crate::world::GroundMemo::default(),
            verify: [None; 2],
            verdicts: [None; 2],
            last_detections: [Vec::new(), Vec::new()],
            step_index: 0,
            dwell_s,
            found: Vec::new(),
            outcome: None,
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

    /// The scene (the console and the scorer may look; agents cannot).
    pub fn scene(&self) -> &Scene {
        self.site.scene()
    }

    /// The UAV's body.
    pub fn uav(&self) -> &Uav {
        &self.uav
    }

    /// The UGV's body.
    pub fn ugv(&self) -> &Ugv {
        &self.ugv
    }

    /// The agents, UAV first.
    pub fn agents(&self) -> &[Agent; 2] {
        &self.agents
    }

    /// The keyring (to check recorded envelopes).
    pub fn keyring(&self) -> &Keyring {
        &self.keyring
    }

    /// The last rendered frames (full mode), UAV first.
    pub fn last_frames(&self) -> &[crate::render::Frame] {
        self.stage.last_frames()
    }

    /// The detector's boxes of the last reflex tick, UAV first.
    pub fn last_detections(&self) -> &[Vec<Detection>; 2] {
        &self.last_detections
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
        self.outcome.as_ref()
    }

    /// Wall time spent so far in each stage (for benchmarks; never part of the event log).
    pub fn times(&self) -> &StageTimes {
        &self.times
    }

    /// Whether the mission has ended.
    pub fn done(&self) -> bool {
        self.outcome.is_some()
    }

    /// Sends an operator message to both robots. Empty or oversized text, or text that
    /// imitates a robot's tag, is sent as plain operator text with a warning in the log.
    pub fn send_operator(&mut self, text: &str, events: &mut Vec<Event>) {
        let t = self.t_s();
        let mut clean: String = text.trim().chars().filter(|c| !c.is_control()).collect();
        if clean.is_empty() {
            events.push(Event::OperatorWarning {
                t_s: t,
                warning: "empty operator message not sent".into(),
            });
            return;
        }
        if clean.len() > 500 {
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
        let envelope = self.signers[2].seal(clean, t);
        self.channel.send(envelope, t);
    }

    /// Posts a raw envelope to one robot (tests inject forged and malformed traffic).
    pub fn inject(&mut self, envelope: protocol::Envelope, to: Sender) {
        let t = self.t_s();
        self.channel.post(envelope, to, t);
    }

    /// Advances one step.
    pub fn step(&mut self, events: &mut Vec<Event>) -> Result<()> {
        if self.outcome.is_some() {
            return Ok(());
        }
        self.step_index += 1;
        let t = self.t_s();
        let dt = self.config.dt_s;

        // Physics: each robot toward its command (its wall time sampled, one step in
        // PHYSICS_TIMED_EVERY: a clock read costs about what a step in open ground does).
        let clock = self
            .step_index
            .is_multiple_of(PHYSICS_TIMED_EVERY)
            .then(std::time::Instant::now);
        let target = self.commands[UGV].target_m.truncate();
        let report =
            self.ugv
                .drive_toward(&self.site.world, target, self.ugv.params.max_speed_mps, dt);
        self.stalled[UGV] |= report.stalled;
        let c = self.commands[UAV];
        let ground = self
            .uav_command_ground
            .height_m(&self.site.world, c.target_m.truncate());
        self.uav.gimbal_decline_rad = c.gimbal_decline_rad;
        let flight = self.uav.fly_toward(
            &self.site.world,
            c.target_m.truncate().extend(ground + c.target_m.z),
            dt,
        );
        // The UAV's own stall watchdog: little progress for a second while commanded.
        if flight.commanded_m > 0.05 && flight.moved_m < 0.25 * flight.commanded_m {
            self.uav_stall_s += dt;
        } else {
            self.uav_stall_s = 0.0;
        }
        self.stalled[UAV] |= self.uav_stall_s >= 1.0;
        if let Some(clock) = clock {
            self.times.physics_s += PHYSICS_TIMED_EVERY as f64 * clock.elapsed().as_secs_f64();
        }

        // Messages in flight.
        for (to, envelope) in self.channel.deliver(t) {
            let slot = match to {
                Sender::Uav => UAV,
                Sender::Ugv => UGV,
                Sender::Operator => continue,
            };
            match self.inboxes[slot].accept(&envelope) {
                Ok(m) => self.delivered[slot].push(m),
                Err(e) => events.push(Event::Rejected {
                    t_s: t,
                    to,
                    reason: e.to_string(),
                }),
            }
        }

        // The reflex, once a second, UAV then UGV.
        let period_steps = ((self.config.reflex_period_s / dt).round() as u64).max(1);
        if self.step_index.is_multiple_of(period_steps) {
            self.reflex(t, events)?;
        }

        self.score(t, events);
        if self.outcome.is_none() && t >= self.config.budget_s {
            self.finish(t, false, events);
        }
        Ok(())
    }

    fn reflex(&mut self, t: f32, events: &mut Vec<Event>) -> Result<()> {
        let poses = [uav_camera(&self.uav), ugv_camera(&self.ugv)];
        let clock = std::time::Instant::now();
        let sensed = self.stage.sense(
            &self.site.world,
            poses,
            &self.goal,
            self.verify,
            self.agents.each_ref().map(Agent::depth_read_range_m),
        )?;
        self.times.sensing_s += clock.elapsed().as_secs_f64();
        let clock = std::time::Instant::now();
        for (i, s) in sensed.into_iter().enumerate() {
            let robot = if i == UAV { Sender::Uav } else { Sender::Ugv };
            let goal = s.detections.iter().filter(|d| d.label == self.goal).count() as u32;
            events.push(Event::Detections {
                t_s: t,
                robot,
                goal,
                other: s.detections.len() as u32 - goal,
            });
            if let (Some(p), Some(v)) = (self.verify[i], s.verdict) {
                events.push(Event::Verified {
                    t_s: t,
                    robot,
                    site_m: p.truncate(),
                    verdict: v,
                });
            }
            self.verdicts[i] = s.verdict;
            self.last_detections[i].clone_from(&s.detections);
            let observation = Observation {
                pose: poses[i],
                intrinsics: crate::camera::Intrinsics::PAPER,
                detections: s.detections,
                depth: s.depth,
            };
            let state = if i == UAV {
                let agl = self.uav.height_agl_m(&self.site.world);
                RobotState {
                    position_m: self.uav.position_m.truncate().extend(agl),
                    heading_rad: self.uav.yaw_rad,
                }
            } else {
                RobotState {
                    position_m: self.ugv.position_m,
                    heading_rad: self.ugv.heading_rad,
                }
            };
            let messages = std::mem::take(&mut self.delivered[i]);
            let act = self.agents[i].tick(&Tick {
                t_s: t,
                state,
                observation: Some(&observation),
                messages: &messages,
                stalled: std::mem::take(&mut self.stalled[i]),
                verdict: self.verdicts[i].take(),
            });
            for decision in act.events {
                events.push(Event::Agent {
                    t_s: t,
                    robot,
                    decision,
                });
            }
            for m in act.outbox {
                let text = protocol::format(&m);
                events.push(Event::Message {
                    t_s: t,
                    from: robot,
                    tag: m.tag,
                    text: text.clone(),
                });
                let envelope = self.signers[i].seal(text, t);
                self.channel.send(envelope, t);
            }
            self.commands[i] = act.command;
            self.verify[i] = act.verify_at;
        }
        self.times.agents_s += clock.elapsed().as_secs_f64();
        Ok(())
    }

    /// The co-arrival criterion, per victim: both robots within their radii for the dwell.
    fn score(&mut self, t: f32, events: &mut Vec<Event>) {
        let uav = self.uav.position_m.truncate();
        let ugv = self.ugv.position_xy();
        let primary = self.site.scene.truth.primary_id;
        let mut primary_done = false;
        for k in 0..self.dwell_s.len() {
            let (id, dwell) = self.dwell_s[k];
            let Some(victim) = self.site.scene.entity(id).map(|e| e.position_xy()) else {
                continue;
            };
            let inside = uav.distance(victim) <= paper::ARRIVAL_RADIUS_UAV_M
                && ugv.distance(victim) <= paper::ARRIVAL_RADIUS_UGV_M;
            let dwell = if inside {
                dwell + self.config.dt_s
            } else {
                0.0
            };
            self.dwell_s[k].1 = dwell;
            if dwell + 1e-4 >= paper::DWELL_S && !self.found.contains(&id) {
                self.found.push(id);
                events.push(Event::VictimFound {
                    t_s: t,
                    id,
                    primary: id == primary,
                });
                primary_done |= id == primary;
            }
        }
        if primary_done {
            self.finish(t, true, events);
        }
    }

    fn finish(&mut self, t: f32, success: bool, events: &mut Vec<Event>) {
        let victim = self
            .site
            .scene
            .primary_target()
            .map_or(Vec2::ZERO, |e| e.position_xy());
        events.push(Event::Outcome { t_s: t, success });
        self.outcome = Some(Outcome {
            success,
            t_star_s: success.then_some(t),
            ended_s: t,
            uav_distance_m: self.uav.position_m.truncate().distance(victim),
            ugv_distance_m: self.ugv.position_xy().distance(victim),
            victims_found: self.found.clone(),
        });
    }

    /// Runs to the end; returns the outcome and the event log.
    pub fn run(&mut self) -> Result<(Outcome, Vec<Event>)> {
        let mut events = Vec::new();
        while !self.done() {
            self.step(&mut events)?;
        }
        let outcome = self.outcome.clone().unwrap_or(Outcome {
            success: false,
            t_star_s: None,
            ended_s: self.t_s(),
            uav_distance_m: f32::NAN,
            ugv_distance_m: f32::NAN,
            victims_found: Vec::new(),
        });
        Ok((outcome, events))
    }
}
