//! The crew: one slot per robot (its body, agent, keys, mail, command, stall flag, verify
//! request and last detections), UAV first, and how a slot takes its physics step and its
//! reflex tick. The bodies are `world`'s ([`Body`]: the UAV's with its stall watchdog and
//! height-above-ground conversion).

use glam::{Vec2, Vec3};

use heroic_robot::agent::{Ablations, Agent, AgentSetup, Command, Method, Tick, TurnRequest};
use heroic_robot::camera::CameraPose;
use heroic_robot::perception::Detection;
use heroic_robot::protocol::{
    self, Channel, Envelope, Inbox, KeyMaker, Message, Rejection, Sender, Signer,
};
use heroic_robot::scale_law::{MissionBrief, ScaleLaw};

use crate::mission::events::Event;
use crate::perception::{observe, Sensed};
use crate::scene::Scene;
use crate::world::{Body, Uav, UavBody, Ugv, World};

/// One robot of the crew: its body, its agent and everything the mission keeps for it
/// between ticks.
pub(crate) struct RobotSlot<B> {
    /// Which robot.
    sender: Sender,
    /// Its body.
    pub(crate) body: B,
    /// Its agent.
    pub(crate) agent: Agent,
    /// Its own signing key (it holds no other party's).
    signer: Signer,
    /// Its inbox (checks what the channel delivers).
    inbox: Inbox,
    /// Messages accepted since its last tick.
    delivered: Vec<Message>,
    /// Whether an envelope the partner signed was refused for its content since the last
    /// tick (the link is up though nothing was delivered).
    partner_heard: bool,
    /// The agent's last command, followed each physics step.
    command: Command,
    /// Whether the body stalled since the last tick.
    stalled: bool,
    /// The point the agent asked its verifier about, for the next tick.
    pub(crate) verify_at: Option<Vec3>,
    /// The detector's boxes of the last tick.
    pub(crate) last_detections: Vec<Detection>,
    /// The turn the agent started at its last tick, for the planner service.
    pub(crate) turn_request: Option<TurnRequest>,
}

/// What both robots' reflex ticks share: the time, the world and the goal.
pub(crate) struct TickCtx<'a> {
    /// Sim time, seconds.
    pub(crate) t_s: f32,
    /// The world (the bodies' state reads it).
    pub(crate) world: &'a World,
    /// The goal noun.
    pub(crate) goal: &'a str,
}

impl<B: Body> RobotSlot<B> {
    /// Robot `sender`'s slot: its body, agent and first command, its keys and inbox.
    fn new(sender: Sender, body: B, agent: Agent, command: Command, setup: &CrewSetup<'_>) -> Self {
        let disk = &setup.scene.search_disk;
        Self {
            sender,
            body,
            agent,
            signer: setup.keys.signer(sender),
            inbox: Inbox::new(
                sender,
                setup.keys.roster().clone(),
                disk.centre_m,
                disk.radius_m,
            ),
            delivered: Vec::new(),
            partner_heard: false,
            command,
            stalled: false,
            verify_at: None,
            last_detections: Vec::new(),
            turn_request: None,
        }
    }

    /// Its signer (for [`Mission::leaked_signer`](super::Mission::leaked_signer)).
    pub(crate) fn signer(&self) -> &Signer {
        &self.signer
    }

    /// One physics step of the body toward the last command.
    pub(crate) fn move_body(&mut self, world: &World, dt_s: f32) {
        self.stalled |= self.body.follow(world, &self.command, dt_s);
    }

    /// Takes a delivered envelope into the inbox.
    pub(crate) fn receive(&mut self, envelope: &Envelope) -> Result<(), Rejection> {
        match self.inbox.accept(envelope) {
            Ok(message) => {
                self.delivered.push(message);
                Ok(())
            }
            Err(e) => {
                // Fresh, authenticated, refused for what it says: still a sign of life.
                let content = matches!(e, Rejection::Malformed(_) | Rejection::OutsideDisk(..));
                self.partner_heard |= content && envelope.sender != Sender::Operator;
                Err(e)
            }
        }
    }

    /// The reflex tick on what the camera at `pose` sensed: logs it, ticks the agent,
    /// sends its messages and keeps its command and verify request.
    pub(crate) fn reflex(
        &mut self,
        ctx: &TickCtx<'_>,
        pose: CameraPose,
        sensed: Sensed,
        channel: &mut Channel,
        events: &mut Vec<Event>,
    ) {
        let (t, robot) = (ctx.t_s, self.sender);
        self.log_sensed(ctx, &sensed, events);
        let verdict = sensed.verdict;
        self.last_detections.clone_from(&sensed.detections);
        let observation = observe(pose, sensed);
        let state = self.body.agent_state(ctx.world);
        let messages = std::mem::take(&mut self.delivered);
        let act = self.agent.tick(&Tick {
            t_s: t,
            state,
            observation: Some(&observation),
            messages: &messages,
            partner_heard: std::mem::take(&mut self.partner_heard),
            stalled: std::mem::take(&mut self.stalled),
            verdict,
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
            let envelope = self.signer.seal(text, t);
            channel.send(envelope, t);
        }
        self.command = act.command;
        self.verify_at = act.verify_at;
        self.turn_request = act.turn_request;
    }

    /// The detection count and the verifier's answer, for the event log.
    fn log_sensed(&self, ctx: &TickCtx<'_>, sensed: &Sensed, events: &mut Vec<Event>) {
        let (t, robot) = (ctx.t_s, self.sender);
        let goal = sensed
            .detections
            .iter()
            .filter(|d| d.label == ctx.goal)
            .count() as u32;
        events.push(Event::Detections {
            t_s: t,
            robot,
            goal,
            other: sensed.detections.len() as u32 - goal,
        });
        if let (Some(p), Some(v)) = (self.verify_at, sensed.verdict) {
            events.push(Event::Verified {
                t_s: t,
                robot,
                site_m: p.truncate(),
                verdict: v,
            });
        }
    }
}

/// Both robots, UAV first.
pub(crate) struct Crew {
    /// The UAV.
    pub(crate) uav: RobotSlot<UavBody>,
    /// The UGV.
    pub(crate) ugv: RobotSlot<Ugv>,
}

/// What a crew is made from: the scene's team at its spawn, and the agents' setup.
pub(crate) struct CrewSetup<'a> {
    /// The scene (its search disk).
    pub(crate) scene: &'a Scene,
    /// The parsed brief.
    pub(crate) brief: &'a MissionBrief,
    /// The scale law.
    pub(crate) law: ScaleLaw,
    /// The method.
    pub(crate) method: Method,
    /// The ablations in force.
    pub(crate) ablations: Ablations,
    /// The mission's stream key ([`stream_key`](super::stream_key)).
    pub(crate) seed: u64,
    /// The runner's key maker: each slot takes its own signer and the roster from it.
    pub(crate) keys: &'a KeyMaker,
    /// A language model answers the agents' turns (through the mission's planner
    /// service), not the scripted planner.
    pub(crate) external_planner: bool,
    /// The cue prior a language model wrote (none: the documented table).
    pub(crate) cue_prior: Option<Vec<(String, f32)>>,
}

impl Crew {
    /// The crew at mission start: the bodies `uav` and `ugv` at their spawn, each robot's
    /// agent, keys and inbox, and a first command to stay where it is.
    pub(crate) fn new(setup: &CrewSetup<'_>, uav: Uav, ugv: Ugv) -> Self {
        let scene = setup.scene;
        let agent = |robot: Sender| {
            let make = if setup.external_planner {
                Agent::with_external_planner
            } else {
                Agent::new
            };
            make(AgentSetup {
                robot,
                brief: setup.brief.clone(),
                law: setup.law,
                disk_centre_m: scene.search_disk.centre_m,
                disk_radius_m: scene.search_disk.radius_m,
                method: setup.method,
                seed: setup.seed,
                ablations: setup.ablations,
                cue_prior: setup.cue_prior.clone(),
            })
        };
        let (uav_agent, ugv_agent) = (agent(Sender::Uav), agent(Sender::Ugv));
        let uav_command = Command {
            target_m: uav.position_m,
            gimbal_decline_rad: setup.law.camera_decline_rad,
            yaw_rad: None,
        };
        let ugv_command = Command {
            target_m: ugv.position_m,
            gimbal_decline_rad: 0.0,
            yaw_rad: None,
        };
        let uav = UavBody::new(uav);
        Self {
            uav: RobotSlot::new(Sender::Uav, uav, uav_agent, uav_command, setup),
            ugv: RobotSlot::new(Sender::Ugv, ugv, ugv_agent, ugv_command, setup),
        }
    }

    /// One physics step of both bodies, the UGV first.
    pub(crate) fn move_bodies(&mut self, world: &World, dt_s: f32) {
        self.ugv.move_body(world, dt_s);
        self.uav.move_body(world, dt_s);
    }

    /// Hands an envelope the channel delivered to robot `to` (`None`: not a robot).
    pub(crate) fn receive(
        &mut self,
        to: Sender,
        envelope: &Envelope,
    ) -> Option<Result<(), Rejection>> {
        match to {
            Sender::Uav => Some(self.uav.receive(envelope)),
            Sender::Ugv => Some(self.ugv.receive(envelope)),
            Sender::Operator => None,
        }
    }

    /// Both robots' planar positions, UAV first, world frame, metres.
    pub(crate) fn positions_xy_m(&self) -> [Vec2; 2] {
        [self.uav.body.position_xy_m(), self.ugv.body.position_xy_m()]
    }

    /// Both agents, UAV first.
    pub(crate) fn agents(&self) -> [&Agent; 2] {
        [&self.uav.agent, &self.ugv.agent]
    }
}
