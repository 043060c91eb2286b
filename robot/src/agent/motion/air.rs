//! The UAV's pilot: a stalled UAV backs off a little (it may be wedged under a crown,
//! where climbing alone cannot help) and climbs over what it stalled against; after a
//! clear spell it comes back down toward the law's altitude, where the detector resolves
//! the goal (a climb is a detour, not a new cruise). Rules beyond the paper.

use glam::Vec2;

use super::Backoff;
use crate::agent::io::Said;
use crate::agent::me::Me;
use crate::agent::tuning::{
    UAV_BACKOFF_M, UAV_BACKOFF_S, UAV_CLIMB_STEP_M, UAV_DESCEND_AFTER_S, UAV_MAX_ALTITUDE_M,
};
use crate::agent::AgentEvent;
use crate::scale_law::ScaleLaw;

/// The UAV's back-off and climb.
#[derive(Clone, Debug)]
pub(crate) struct AirPilot {
    backoff: Backoff,
    /// Height added above the law's altitude after stalling against obstacles (trees
    /// taller than the brief's canopy estimate), metres.
    climb_m: f32,
    /// When it last stalled (or last descended a step), seconds.
    last_stall_s: f32,
}

impl Default for AirPilot {
    fn default() -> Self {
        Self {
            backoff: Backoff::default(),
            climb_m: 0.0,
            last_stall_s: f32::NEG_INFINITY,
        }
    }
}

impl AirPilot {
    /// The cruise altitude above ground: the law's plus any climb, metres.
    pub fn cruise_agl_m(&self, law: &ScaleLaw) -> f32 {
        law.altitude_m + self.climb_m
    }

    /// The planar target toward `intent`.
    pub fn drive(&mut self, me: &Me<'_>, intent: Vec2, law: &ScaleLaw, said: &mut Said) -> Vec2 {
        let t = me.t_s;
        if me.stalled {
            self.last_stall_s = t;
            if law.altitude_m + self.climb_m < UAV_MAX_ALTITUDE_M {
                self.climb_m += UAV_CLIMB_STEP_M;
                said.event(AgentEvent::Climbed {
                    altitude_m: law.altitude_m + self.climb_m,
                });
            }
            let back = Vec2::from_angle(me.heading_rad + std::f32::consts::PI);
            self.backoff = Backoff {
                until_s: t + UAV_BACKOFF_S,
                target_m: me.at_m + back * UAV_BACKOFF_M,
            };
        } else if self.climb_m > 0.0 && t - self.last_stall_s >= UAV_DESCEND_AFTER_S {
            self.climb_m = (self.climb_m - UAV_CLIMB_STEP_M).max(0.0);
            self.last_stall_s = t;
            said.event(AgentEvent::Climbed {
                altitude_m: law.altitude_m + self.climb_m,
            });
        }
        if t < self.backoff.until_s {
            self.backoff.target_m
        } else {
            intent
        }
    }
}
