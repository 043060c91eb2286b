//! The peer-to-peer channel: every envelope is broadcast to the other parties after a
//! latency with jitter, and may be dropped, duplicated or held back (reordered); in an
//! outage window one robot hears nothing. Delivery order is a pure function of the seed
//! and the send order.
//!
//! Drops and duplicates draw from the channel's stream on every delivery, as they always
//! have (a probability of 0 never fires); the hold-back draws only where it is switched on
//! and outages draw nothing, so a fault-free channel meets the same draws as before faults
//! could be set.

use serde::{Deserialize, Serialize};

use super::{Envelope, Sender};
use crate::rng::Rng;

/// A window of sim time in which one party hears nothing: every delivery due to it in
/// `[from_s, to_s)` is lost.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outage {
    /// Who hears nothing.
    pub robot: Sender,
    /// Start of the window, sim seconds.
    pub from_s: f32,
    /// End of the window (exclusive), sim seconds.
    pub to_s: f32,
}

impl Outage {
    /// Whether a delivery to `to` at `t_s` falls in the window.
    pub fn silences(&self, to: Sender, t_s: f32) -> bool {
        to == self.robot && t_s >= self.from_s && t_s < self.to_s
    }
}

/// Channel impairments.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChannelConfig {
    /// Mean latency, seconds (a local radio link with an LLM-side queue: 0.3 s).
    pub latency_s: f32,
    /// Uniform jitter added to the latency, seconds (reorders close messages).
    pub jitter_s: f32,
    /// Probability a delivery is lost.
    pub drop_prob: f32,
    /// Probability a delivery arrives twice.
    pub duplicate_prob: f32,
    /// Probability a delivery is held back by up to [`ChannelConfig::reorder_hold_s`] more,
    /// so later messages overtake it.
    #[serde(default)]
    pub reorder_prob: f32,
    /// The longest hold-back of a reordered delivery, seconds (uniform in `[0, hold]`).
    #[serde(default = "default_reorder_hold_s")]
    pub reorder_hold_s: f32,
    /// Windows in which one robot hears nothing.
    #[serde(default)]
    pub outages: Vec<Outage>,
}

fn default_reorder_hold_s() -> f32 {
    REORDER_HOLD_S
}

/// The default hold-back of a reordered delivery, seconds: long enough that a message
/// sent in the next reflex tick or two overtakes it.
pub const REORDER_HOLD_S: f32 = 3.0;

impl Default for ChannelConfig {
    fn default() -> Self {
        Self {
            latency_s: 0.3,
            jitter_s: 0.2,
            drop_prob: 0.0,
            duplicate_prob: 0.0,
            reorder_prob: 0.0,
            reorder_hold_s: REORDER_HOLD_S,
            outages: Vec::new(),
        }
    }
}

impl ChannelConfig {
    /// Whether any fault is set beyond the default latency and jitter.
    pub fn is_impaired(&self) -> bool {
        let plain = Self::default();
        self.latency_s != plain.latency_s
            || self.jitter_s != plain.jitter_s
            || self.drop_prob > 0.0
            || self.duplicate_prob > 0.0
            || self.reorder_prob > 0.0
            || !self.outages.is_empty()
    }

    /// Checks every number: probabilities in `[0, 1]`, times finite and non-negative,
    /// outage windows non-empty. The message names the field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, p) in [
            ("drop", self.drop_prob),
            ("duplicate", self.duplicate_prob),
            ("reorder", self.reorder_prob),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("{name} probability {p} is not in [0, 1]"));
            }
        }
        for (name, s) in [
            ("delay", self.latency_s),
            ("jitter", self.jitter_s),
            ("reorder hold", self.reorder_hold_s),
        ] {
            if !(s.is_finite() && (0.0..=600.0).contains(&s)) {
                return Err(format!("{name} {s} s is not between 0 and 600 s"));
            }
        }
        for o in &self.outages {
            if o.robot == Sender::Operator {
                return Err("an outage names a robot (uav or ugv), not the operator".into());
            }
            if !(o.from_s.is_finite() && o.to_s.is_finite() && o.from_s >= 0.0 && o.to_s > o.from_s)
            {
                return Err(format!(
                    "outage window {}-{} s is not a non-empty window of sim time",
                    o.from_s, o.to_s
                ));
            }
        }
        Ok(())
    }
}

#[derive(Clone, Debug)]
struct InFlight {
    deliver_at_s: f32,
    order: u64,
    to: Sender,
    envelope: Envelope,
}

/// The broadcast channel between the UAV, the UGV and the operator console.
#[derive(Clone, Debug)]
pub struct Channel {
    config: ChannelConfig,
    rng: Rng,
    in_flight: Vec<InFlight>,
    counter: u64,
    lost: u64,
}

impl Channel {
    /// A channel with impairments drawn from `rng`.
    pub fn new(config: ChannelConfig, rng: Rng) -> Self {
        Self {
            config,
            rng,
            in_flight: Vec::new(),
            counter: 0,
            lost: 0,
        }
    }

    /// Broadcasts an envelope at `now_s` to every party but its sender.
    pub fn send(&mut self, envelope: Envelope, now_s: f32) {
        for to in [Sender::Uav, Sender::Ugv, Sender::Operator] {
            if to == envelope.sender {
                continue;
            }
            self.post(envelope.clone(), to, now_s);
        }
    }

    /// Sends an envelope to one party (used for injected and forged traffic in tests).
    pub fn post(&mut self, envelope: Envelope, to: Sender, now_s: f32) {
        if self.rng.chance(self.config.drop_prob) {
            self.lost += 1;
            return;
        }
        let copies = if self.rng.chance(self.config.duplicate_prob) {
            2
        } else {
            1
        };
        for _ in 0..copies {
            let mut delay =
                self.config.latency_s.max(0.0) + self.config.jitter_s.max(0.0) * self.rng.unit();
            if self.config.reorder_prob > 0.0 && self.rng.chance(self.config.reorder_prob) {
                delay += self.config.reorder_hold_s.max(0.0) * self.rng.unit();
            }
            self.counter += 1;
            self.in_flight.push(InFlight {
                deliver_at_s: now_s + delay,
                order: self.counter,
                to,
                envelope: envelope.clone(),
            });
        }
    }

    /// Everything due by `now_s`, in delivery order (time, then send order); a delivery
    /// handed over inside an outage window of its receiver is lost.
    pub fn deliver(&mut self, now_s: f32) -> Vec<(Sender, Envelope)> {
        let mut due: Vec<InFlight> = Vec::new();
        let mut keep = Vec::with_capacity(self.in_flight.len());
        for m in self.in_flight.drain(..) {
            if m.deliver_at_s <= now_s {
                due.push(m);
            } else {
                keep.push(m);
            }
        }
        self.in_flight = keep;
        let outages = &self.config.outages;
        let before = due.len();
        due.retain(|m| !outages.iter().any(|o| o.silences(m.to, now_s)));
        self.lost += (before - due.len()) as u64;
        due.sort_by(|a, b| {
            a.deliver_at_s
                .total_cmp(&b.deliver_at_s)
                .then(a.order.cmp(&b.order))
        });
        due.into_iter().map(|m| (m.to, m.envelope)).collect()
    }

    /// Envelopes still in flight.
    pub fn pending(&self) -> usize {
        self.in_flight.len()
    }

    /// Deliveries lost so far (dropped, or due in an outage).
    pub fn lost(&self) -> u64 {
        self.lost
    }

    /// The impairments in force.
    pub fn config(&self) -> &ChannelConfig {
        &self.config
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::KeyMaker;

    fn heartbeats(config: ChannelConfig) -> Vec<(Sender, u32, f32)> {
        let keys = KeyMaker::from_seed(1, "x");
        let mut uav = keys.signer(Sender::Uav);
        let mut ch = Channel::new(config, Rng::new(3, "channel"));
        let mut got = Vec::new();
        for k in 0..200 {
            let t = k as f32 * 0.1;
            ch.send(uav.seal(format!("[POSITION] ({k}, 0) heartbeat"), t), t);
            got.extend(ch.deliver(t).into_iter().map(|(to, e)| (to, e.seq, t)));
        }
        got.extend(ch.deliver(1e9).into_iter().map(|(to, e)| (to, e.seq, 1e9)));
        got
    }

    #[test]
    fn a_fault_switched_off_draws_nothing() {
        let plain = heartbeats(ChannelConfig::default());
        let held = ChannelConfig {
            reorder_hold_s: 9.0,
            ..ChannelConfig::default()
        };
        assert_eq!(plain, heartbeats(held));
    }

    #[test]
    fn an_outage_silences_one_robot_for_its_window() {
        let config = ChannelConfig {
            outages: vec![Outage {
                robot: Sender::Ugv,
                from_s: 5.0,
                to_s: 10.0,
            }],
            ..ChannelConfig::default()
        };
        let got = heartbeats(config);
        let ugv_times: Vec<f32> = got
            .iter()
            .filter(|(to, ..)| *to == Sender::Ugv)
            .map(|(.., t)| *t)
            .collect();
        assert!(ugv_times.iter().all(|t| !(5.0..10.0).contains(t)));
        assert!(ugv_times.iter().any(|t| *t < 5.0) && ugv_times.iter().any(|t| *t >= 10.0));
        let to_operator = got
            .iter()
            .filter(|(to, ..)| *to == Sender::Operator)
            .count();
        assert_eq!(to_operator, 200, "the operator hears everything");
    }

    #[test]
    fn reordering_lets_later_messages_overtake() {
        let config = ChannelConfig {
            jitter_s: 0.0,
            reorder_prob: 0.3,
            ..ChannelConfig::default()
        };
        let seqs: Vec<u32> = heartbeats(config)
            .iter()
            .filter(|(to, ..)| *to == Sender::Ugv)
            .map(|(_, s, _)| *s)
            .collect();
        assert_eq!(seqs.len(), 200, "nothing lost");
        assert!(seqs.windows(2).filter(|w| w[1] < w[0]).count() > 10);
        let no_reorder = ChannelConfig {
            jitter_s: 0.0,
            ..ChannelConfig::default()
        };
        let plain: Vec<u32> = heartbeats(no_reorder)
            .iter()
            .filter(|(to, ..)| *to == Sender::Ugv)
            .map(|(_, s, _)| *s)
            .collect();
        assert!(plain.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn bad_numbers_are_refused_by_name() {
        let bad = [
            ChannelConfig {
                drop_prob: 1.5,
                ..ChannelConfig::default()
            },
            ChannelConfig {
                latency_s: f32::NAN,
                ..ChannelConfig::default()
            },
            ChannelConfig {
                outages: vec![Outage {
                    robot: Sender::Uav,
                    from_s: 10.0,
                    to_s: 5.0,
                }],
                ..ChannelConfig::default()
            },
        ];
        for (c, word) in bad.iter().zip(["drop", "delay", "outage"]) {
            let e = c.validate().unwrap_err();
            assert!(e.contains(word), "{e}");
        }
        assert!(ChannelConfig::default().validate().is_ok());
    }
}
