//! The crew: one slot per robot (its body, agent, keys, mail, command, stall flag, verify
//! request and last detections), UAV first, and how a slot takes its physics step and its
//! reflex tick. The UAV body's stall watchdog and height-above-ground conversion live here
//! too ([`UavFlight`]) until the body owns them.

use glam::{Vec2, Vec3};

use heroic_robot::agent::{Agent, AgentSetup, Command, Method, RobotState, Tick};
use heroic_robot::camera::CameraPose;
use heroic_robot::perception::Detection;
use heroic_robot::protocol::{
    self, Channel, Envelope, Inbox, Keyring, Message, Rejection, Sender, Signer,
};
use heroic_robot::scale_law::{MissionBrief, ScaleLaw};

use crate::mission::events::Event;
use crate::perception::{observe, Sensed};
use crate::scene::Scene;
use crate::world::{FlyReport, GroundMemo, Uav, Ugv, World};

/// A robot's body as the mission moves it and its agent reads it.
pub(crate) trait Body {
    /// One physics step of `dt_s` toward `command`; whether the body stalled in it.
    fn follow(&mut self, world: &World, command: &Command, dt_s: f32) -> bool;
    /// The body's state as its agent reads it.
    fn agent_state(&self, world: &World) -> RobotState;
    /// Its planar position, world frame, metres.
    fn position_xy_m(&self) -> Vec2;
}

impl Body for Ugv {
    fn follow(&mut self, world: &World, command: &Command, dt_s: f32) -> bool {
        let target = command.target_m.truncate();
        let report = self.drive_toward(world, target, self.params.max_speed_mps, dt_s);
        report.stalled
    }

    fn agent_state(&self, _world: &World) -> RobotState {
        RobotState {
            position_m: self.position_m,
            heading_rad: self.heading_rad,
        }
    }

    fn position_xy_m(&self) -> Vec2 {
        self.position_xy()
    }
}

/// The UAV body's stall watchdog and its height-above-ground conversion: an agent
/// commands and reads the UAV's z as height above the ground, the world flies it in world
/// z. (The UAV body's own state, kept by the mission until `world`'s body owns it.)
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct UavFlight {
    /// How long the UAV has made little progress while commanded, seconds.
    stall_s: f32,
    /// The ground heights under the UAV's commands, remembered (a command stands for a
    /// second, ten physics steps).
    command_ground: GroundMemo,
}

impl UavFlight {
    /// The world point a command's target stands for: its x and y, at its height above
    /// the ground there.
    pub(crate) fn target_in_world_m(&mut self, world: &World, target_agl_m: Vec3) -> Vec3 {
        let ground = self.command_ground.height_m(world, target_agl_m.truncate());
        target_agl_m.truncate().extend(ground + target_agl_m.z)
    }

    /// The UAV's position as its agent reads it: x and y, and its height above the ground.
    pub(crate) fn position_agl_m(uav: &Uav, world: &World) -> Vec3 {
        let agl = uav.height_agl_m(world);
        uav.position_m.truncate().extend(agl)
    }

    /// The watchdog, after a physics step of `dt_s`: little progress for a second while
    /// commanded is a stall.
    pub(crate) fn watch(&mut self, flight: &FlyReport, dt_s: f32) -> bool {
        if flight.commanded_m > 0.05 && flight.moved_m < 0.25 * flight.commanded_m {
            self.stall_s += dt_s;
        } else {
            self.stall_s = 0.0;
        }
        self.stall_s >= 1.0
    }
}

/// The UAV's body and its flight watchdog.
pub(crate) struct UavBody {
    /// The world's body.
    pub(crate) uav: Uav,
    flight: UavFlight,
}

impl Body for UavBody {
    fn follow(&mut self, world: &World, command: &Command, dt_s: f32) -> bool {
        let target_m = self.flight.target_in_world_m(world, command.target_m);
        self.uav.gimbal_decline_rad = command.gimbal_decline_rad;
        let flight = self.uav.fly_toward(world, target_m, dt_s);
        self.flight.watch(&flight, dt_s)
    }

    fn agent_state(&self, world: &World) -> RobotState {
        RobotState {
            position_m: UavFlight::position_agl_m(&self.uav, world),
            heading_rad: self.uav.yaw_rad,
        }
    }

    fn position_xy_m(&self) -> Vec2 {
        self.uav.position_m.truncate()
    }
}

/// One robot of the crew: its body, its agent and everything the mission keeps for it
/// between ticks.
pub(crate) struct RobotSlot<B> {
    /// Which robot.
    sender: Sender,
    /// Its body.
    pub(crate) body: B,
    /// Its agent.
    pub(crate) agent: Agent,
    /// Its signing key.
    signer: Signer,
    /// Its inbox (checks what the channel delivers).
    inbox: Inbox,
    /// Messages accepted since its last tick.
    delivered: Vec<Message>,
    /// The agent's last command, followed each physics step.
    command: Command,
    /// Whether the body stalled since the last tick.
    stalled: bool,
    /// The point the agent asked its verifier about, for the next tick.
    pub(crate) verify_at: Option<Vec3>,
    /// The detector's boxes of the last tick.
    pub(crate) last_detections: Vec<Detection>,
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
            signer: setup.keyring.signer(sender),
            inbox: Inbox::new(sender, setup.keyring.clone(), disk.centre_m, disk.radius_m),
            delivered: Vec::new(),
            command,
            stalled: false,
            verify_at: None,
            last_detections: Vec::new(),
        }
    }

    /// One physics step of the body toward the last command.
    pub(crate) fn move_body(&mut self, world: &World, dt_s: f32) {
        self.stalled |= self.body.follow(world, &self.command, dt_s);
    }

    /// Takes a delivered envelope into the inbox.
    pub(crate) fn receive(&mut self, envelope: &Envelope) -> Result<(), Rejection> {
        let message = self.inbox.accept(envelope)?;
        self.delivered.push(message);
        Ok(())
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
    /// The mission's seed.
    pub(crate) seed: u64,
    /// The mission's keys.
    pub(crate) keyring: &'a Keyring,
}

impl Crew {
    /// The crew at mission start: the bodies `uav` and `ugv` at their spawn, each robot's
    /// agent, keys and inbox, and a first command to stay where it is.
    pub(crate) fn new(setup: &CrewSetup<'_>, uav: Uav, ugv: Ugv) -> Self {
        let scene = setup.scene;
        let agent = |robot: Sender| {
            Agent::new(AgentSetup {
                robot,
                brief: setup.brief.clone(),
                law: setup.law,
                disk_centre_m: scene.search_disk.centre_m,
                disk_radius_m: scene.search_disk.radius_m,
                method: setup.method,
                seed: setup.seed,
            })
        };
        let (uav_agent, ugv_agent) = (agent(Sender::Uav), agent(Sender::Ugv));
        let uav_command = Command {
            target_m: uav.position_m,
            gimbal_decline_rad: setup.law.camera_decline_rad,
        };
        let ugv_command = Command {
            target_m: ugv.position_m,
            gimbal_decline_rad: 0.0,
        };
        let uav = UavBody {
            uav,
            flight: UavFlight::default(),
        };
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

#[cfg(test)]
mod tests {
    use super::*;

    fn report(commanded_m: f32, moved_m: f32) -> FlyReport {
        FlyReport {
            commanded_m,
            moved_m,
        }
    }

    /// A second of little progress while commanded is a stall; progress or no command
    /// resets the watchdog.
    #[test]
    fn the_uav_watchdog_calls_a_second_of_no_progress_a_stall() {
        let mut flight = UavFlight::default();
        let stuck = report(1.0, 0.1);
        let stalled: Vec<bool> = (0..12).map(|_| flight.watch(&stuck, 0.1)).collect();
        assert!(stalled[..9].iter().all(|s| !s), "{stalled:?}");
        assert!(stalled[10] && stalled[11], "{stalled:?}");
        assert!(!flight.watch(&report(1.0, 0.5), 0.1));
        assert!(!flight.watch(&report(0.01, 0.0), 0.1));
    }
}
