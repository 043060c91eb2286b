//! The partner link as this robot sees it (issue 19's silent-partner rule): every
//! message from the partner counts as a sign of life, the [POSITION] heartbeat at least
//! one every [`crate::paper::HEARTBEAT_PERIOD_S`]. A partner unheard for
//! [`LINK_SILENT_AFTER_S`] is silent, and the robot acts on it:
//!
//! - the UAV, while its reflex has no target of its own, flies one relay leg back toward
//!   the partner's last known position (a UAV overhead is what a ground link most often
//!   needs: line of sight), then goes on with its work if the partner is still silent;
//! - the UGV asks no [HELP] of a silent UAV (no [GUIDE] would come) and keeps its own
//!   search.
//!
//! With no faults on the channel a heartbeat arrives every 8.5 s at worst, so the rule
//! never fires and a fault-free mission is what it was without it.

use glam::Vec2;

use super::io::Said;
use super::me::Me;
use super::tuning::{LINK_SILENT_AFTER_S, RELAY_REACHED_M};
use super::AgentEvent;
use crate::protocol::Message;

/// The link to the partner: when it was last heard, whether it is silent, and the UAV's
/// relay leg.
#[derive(Clone, Debug, Default)]
pub(crate) struct LinkWatch {
    /// When the partner was last heard, sim seconds (`None`: not yet).
    last_heard_s: Option<f32>,
    /// Whether the partner is silent now.
    silent: bool,
    /// The relay leg of this silence: `Some(true)` while flying it, `Some(false)` once
    /// flown (or not needed); `None` before the silence began.
    relay: Option<bool>,
}

/// The link as a reader outside the agent sees it (the console).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkStatus {
    /// When the partner was last heard, sim seconds (`None`: not yet).
    pub last_heard_s: Option<f32>,
    /// Whether the partner is silent ([`LINK_SILENT_AFTER_S`] without a message).
    pub silent: bool,
    /// Whether the UAV is flying its relay leg toward the partner's last known position.
    pub relaying: bool,
}

impl LinkWatch {
    /// Takes this tick's delivered messages (any from the partner is a sign of life) and
    /// whether an envelope the partner signed was refused for its content (`refused`:
    /// also one). Logs the moment the partner falls silent and the moment it is heard
    /// again.
    pub fn hear(&mut self, messages: &[Message], refused: bool, me: &Me<'_>, said: &mut Said) {
        let partner = me.partner();
        if refused || messages.iter().any(|m| m.sender == partner) {
            if self.silent {
                said.event(AgentEvent::LinkRestored {
                    silent_s: me.t_s - self.last_heard_s.unwrap_or(0.0),
                });
            }
            self.last_heard_s = Some(me.t_s);
            self.silent = false;
            self.relay = None;
            return;
        }
        let since_s = self.last_heard_s.unwrap_or(0.0);
        if !self.silent && me.t_s - since_s > LINK_SILENT_AFTER_S {
            self.silent = true;
            said.event(AgentEvent::LinkLost {
                last_heard_s: self.last_heard_s,
            });
        }
    }

    /// Whether the partner is silent.
    pub fn silent(&self) -> bool {
        self.silent
    }

    /// The UAV's relay target while the partner is silent and the reflex is idle (`busy`
    /// false): the partner's last known position `partner_m`, until within
    /// [`RELAY_REACHED_M`] of it; once per silence.
    pub fn relay_target(
        &mut self,
        me: &Me<'_>,
        partner_m: Option<Vec2>,
        busy: bool,
        said: &mut Said,
    ) -> Option<Vec2> {
        if !(me.is_uav() && self.silent) || busy || self.relay == Some(false) {
            return None;
        }
        let Some(p) = partner_m else {
            self.relay = Some(false);
            return None;
        };
        if me.at_m.distance(p) <= RELAY_REACHED_M {
            self.relay = Some(false);
            return None;
        }
        if self.relay.is_none() {
            said.event(AgentEvent::RelayLeg { to_m: p });
        }
        self.relay = Some(true);
        Some(p)
    }

    /// The link as the console reads it.
    pub fn status(&self) -> LinkStatus {
        LinkStatus {
            last_heard_s: self.last_heard_s,
            silent: self.silent,
            relaying: self.relay == Some(true),
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::agent::tests::{agent, tick_at};
    use crate::agent::AgentEvent;
    use crate::protocol::{Sender, Tag};

    /// The longest gap between a partner's messages on a fault-free channel, seconds: a
    /// heartbeat period plus the default channel's latency and jitter.
    const FAULT_FREE_GAP_S: f32 = crate::paper::HEARTBEAT_PERIOD_S + 0.5;

    #[test]
    fn the_rule_waits_longer_than_any_fault_free_gap() {
        const { assert!(LINK_SILENT_AFTER_S > 2.0 * FAULT_FREE_GAP_S) };
    }

    /// A UAV that stops hearing its partner logs the silence, flies one relay leg to the
    /// partner's last known position, and logs the link's return when a message comes.
    #[test]
    fn a_silent_partner_is_noticed_relayed_to_and_welcomed_back() {
        let mut uav = agent(Sender::Uav, "Find the church.");
        let partner_at = Vec2::new(-30.0, 0.0);
        let beat = Message::new(Sender::Ugv, Tag::Position, Some(partner_at), "UGV here");
        let at = Vec3::new(30.0, 0.0, 20.0);
        let mut lost_at = None;
        let mut relay_targets = Vec::new();
        for t in 0..60 {
            let heard = if t == 2 {
                vec![beat.clone()]
            } else {
                Vec::new()
            };
            let act = tick_at(&mut uav, t as f32, at, &heard);
            if act
                .events
                .iter()
                .any(|e| matches!(e, AgentEvent::LinkLost { .. }))
            {
                lost_at = Some(t);
            }
            if uav.link().relaying {
                relay_targets.push(act.command.target_m.truncate());
            }
        }
        assert_eq!(lost_at, Some(23), "silent after 20 s without a message");
        assert!(uav.link().silent);
        assert!(!relay_targets.is_empty());
        assert!(relay_targets
            .iter()
            .all(|p| p.distance(partner_at) < 1e-3 || p.x < at.x));
        let act = tick_at(&mut uav, 60.0, at, &[beat]);
        assert!(act
            .events
            .iter()
            .any(|e| matches!(e, AgentEvent::LinkRestored { .. })));
        assert!(!uav.link().silent && !uav.link().relaying);
        assert_eq!(uav.link().last_heard_s, Some(60.0));
    }

    /// The relay leg ends at the partner's last known position and is flown once a
    /// silence.
    #[test]
    fn the_relay_leg_is_flown_once() {
        let mut uav = agent(Sender::Uav, "Find the church.");
        let partner_at = Vec2::new(-30.0, 0.0);
        let beat = Message::new(Sender::Ugv, Tag::Position, Some(partner_at), "UGV here");
        tick_at(&mut uav, 0.0, Vec3::new(30.0, 0.0, 20.0), &[beat]);
        for t in 1..25 {
            tick_at(&mut uav, t as f32, Vec3::new(30.0, 0.0, 20.0), &[]);
        }
        assert!(uav.link().relaying);
        // Arrived overhead: the leg ends and does not start again.
        for t in 25..40 {
            tick_at(&mut uav, t as f32, Vec3::new(-28.0, 0.0, 20.0), &[]);
            assert!(!uav.link().relaying, "t = {t}");
        }
        tick_at(&mut uav, 40.0, Vec3::new(30.0, 0.0, 20.0), &[]);
        assert!(!uav.link().relaying);
    }
}
