//! [`Me`]: the read-only view of one robot at one tick that every stage of the tick is
//! handed (who it is, what it was told, where it is now), so no stage reaches back into
//! the agent for it.

use glam::{Vec2, Vec3};

use super::{Ablation, AgentSetup, Method, Tick};
use crate::camera::{project, CameraPose, Intrinsics};
use crate::paper;
use crate::protocol::{Message, Sender, Tag};

/// One robot at one tick.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Me<'a> {
    /// What the agent was given at the start.
    pub setup: &'a AgentSetup,
    /// Sim time, seconds.
    pub t_s: f32,
    /// Own position (for the UAV, z is its height above the ground).
    pub position_m: Vec3,
    /// Own planar position, metres.
    pub at_m: Vec2,
    /// Own heading, radians.
    pub heading_rad: f32,
    /// Whether the route stalled since the last tick.
    pub stalled: bool,
    /// The camera this tick's observation came from, and its model.
    pub camera: Option<(CameraPose, Intrinsics)>,
    /// Whether the partner is silent (the link rule, `agent/link.rs`), as of this tick's
    /// messages.
    pub partner_silent: bool,
}

impl<'a> Me<'a> {
    /// The view of `setup`'s robot at `tick`.
    pub fn new(setup: &'a AgentSetup, tick: &Tick<'_>) -> Self {
        Self {
            setup,
            t_s: tick.t_s,
            position_m: tick.state.position_m,
            at_m: tick.state.position_m.truncate(),
            heading_rad: tick.state.heading_rad,
            stalled: tick.stalled,
            camera: tick.observation.map(|o| (o.pose, o.intrinsics)),
            partner_silent: false,
        }
    }

    /// Whether world point `p_m` lies inside this tick's camera frame (the robot's own
    /// pose and camera model: where its verifier can look).
    pub fn in_view(&self, p_m: Vec3) -> bool {
        self.camera.is_some_and(|(pose, k)| {
            project(&pose, &k, p_m).is_some_and(|(px, _)| {
                px.x >= 0.0 && px.y >= 0.0 && px.x < k.width_px as f32 && px.y < k.height_px as f32
            })
        })
    }

    /// Whether this is the UAV.
    pub fn is_uav(&self) -> bool {
        self.setup.robot == Sender::Uav
    }

    /// Whether this is the UGV.
    pub fn is_ugv(&self) -> bool {
        self.setup.robot == Sender::Ugv
    }

    /// Whether the method is HEROIC.
    pub fn heroic(&self) -> bool {
        self.setup.method == Method::Heroic
    }

    /// Whether the law's blind bit re-tasks the UAV (HEROIC's air role switch, unless
    /// ablated): then the UAV's leads are aerial triage and it guides routes.
    pub fn air_role_switch(&self) -> bool {
        self.heroic() && !self.setup.ablated(Ablation::NoAirRoleSwitch)
    }

    /// The partner robot.
    pub fn partner(&self) -> Sender {
        if self.is_uav() {
            Sender::Ugv
        } else {
            Sender::Uav
        }
    }

    /// This robot's arrival radius, metres.
    pub fn arrival_radius_m(&self) -> f32 {
        if self.is_uav() {
            paper::ARRIVAL_RADIUS_UAV_M
        } else {
            paper::ARRIVAL_RADIUS_UGV_M
        }
    }

    /// The partner's arrival radius, metres.
    pub fn partner_radius_m(&self) -> f32 {
        if self.is_uav() {
            paper::ARRIVAL_RADIUS_UGV_M
        } else {
            paper::ARRIVAL_RADIUS_UAV_M
        }
    }

    /// The brief's goal noun.
    pub fn goal_noun(&self) -> &'a str {
        &self.setup.brief.goal.noun
    }

    /// A message from this robot.
    pub fn say(&self, tag: Tag, at: Option<Vec2>, body: String) -> Message {
        Message::new(self.setup.robot, tag, at, body)
    }
}
