//! Motion: the one place a tick's motion command is decided. The reflex (or the blind
//! UAV's route guide) says where it wants to go; the [`Pilot`] turns that into the command
//! through a fixed precedence: for the UGV a wedge escape, then the stall back-off, then a
//! [GUIDE] waypoint, then the A* [`route`] lookahead ([`ground`]); for the UAV the stall
//! back-off and its climb over what it stalled against ([`air`]).

pub(crate) mod air;
pub(crate) mod ground;
pub mod route;
pub(crate) mod wedge;

use glam::{Vec2, Vec3};

use self::air::AirPilot;
use self::ground::GroundPilot;
use super::io::Said;
use super::me::Me;
use super::AgentSetup;
use crate::belief::HeightMap;
use crate::scale_law::ScaleLaw;

/// A back-off under way: where to and until when.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Backoff {
    /// Until when, seconds.
    pub until_s: f32,
    /// Where to, world x and y.
    pub target_m: Vec2,
}

impl Default for Backoff {
    fn default() -> Self {
        Self {
            until_s: f32::NEG_INFINITY,
            target_m: Vec2::ZERO,
        }
    }
}

/// What the pilot is told about the reflex besides the intent.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ReflexState {
    /// The reflex is investigating a lead ([GUIDE] advice applies).
    pub investigating: bool,
    /// The reflex holds a site (no wedge escapes).
    pub holding: bool,
}

/// The robot's pilot.
#[derive(Clone, Debug)]
pub(crate) enum Pilot {
    /// The UAV's.
    Air(AirPilot),
    /// The UGV's.
    Ground(Box<GroundPilot>),
}

impl Pilot {
    /// The pilot for `setup`'s robot.
    pub fn for_robot(setup: &AgentSetup) -> Self {
        if setup.is_uav() {
            Pilot::Air(AirPilot::default())
        } else {
            Pilot::Ground(Box::default())
        }
    }

    /// The UGV's last route ended short of its goal (never for the UAV).
    pub fn parked_short(&self) -> bool {
        match self {
            Pilot::Air(_) => false,
            Pilot::Ground(g) => g.parked_short(),
        }
    }

    /// A [GUIDE] for the UGV: its waypoints.
    pub fn guide(&mut self, waypoints: Vec<Vec2>) {
        if let Pilot::Ground(g) = self {
            g.guide(waypoints);
        }
    }

    /// The lead the [GUIDE] was for is given up.
    pub fn drop_guide(&mut self) {
        if let Pilot::Ground(g) = self {
            g.drop_guide();
        }
    }

    /// The tick's motion target toward `intent` (world x and y): x and y in the world, z
    /// the UAV's cruise height above ground or the UGV's own z.
    pub fn drive(
        &mut self,
        me: &Me<'_>,
        intent: Vec2,
        reflex: ReflexState,
        law: &ScaleLaw,
        height_map: &mut HeightMap,
        said: &mut Said,
    ) -> Vec3 {
        let (target_xy, z) = match self {
            Pilot::Air(air) => {
                let xy = air.drive(me, intent, law, said);
                (xy, air.cruise_agl_m(law))
            }
            Pilot::Ground(ground) => (
                ground.drive(me, intent, reflex, height_map, said),
                me.position_m.z,
            ),
        };
        target_xy.extend(z)
    }
}
