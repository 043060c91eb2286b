//! A body as the mission moves it and its agent reads it ([`Body`]): one physics step
//! toward the agent's [`Command`], the state the agent is handed. The UAV's body
//! ([`UavBody`]) adds its stall watchdog and the height-above-ground conversion
//! ([`UavFlight`]): an agent commands and reads the UAV's z as height above the ground.

use glam::{Vec2, Vec3};

use heroic_robot::agent::{Command, RobotState};

use super::{FlyReport, GroundMemo, Uav, Ugv};
use crate::world::World;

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
        if let Some(yaw) = command.yaw_rad.filter(|_| report.commanded_m < 1e-3) {
            self.turn_toward(yaw, dt_s);
        }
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
/// z.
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

impl UavBody {
    /// The body of `uav`, its watchdog at rest.
    pub(crate) fn new(uav: Uav) -> Self {
        Self {
            uav,
            flight: UavFlight::default(),
        }
    }
}

impl Body for UavBody {
    fn follow(&mut self, world: &World, command: &Command, dt_s: f32) -> bool {
        let target_m = self.flight.target_in_world_m(world, command.target_m);
        self.uav.gimbal_decline_rad = command.gimbal_decline_rad;
        let flight = self.uav.fly_toward(world, target_m, dt_s);
        if let Some(yaw) = command.yaw_rad.filter(|_| flight.commanded_m < 1e-3) {
            self.uav.yaw_toward(yaw, dt_s);
        }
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
