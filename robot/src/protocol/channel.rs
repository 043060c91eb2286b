//! The peer-to-peer channel: every envelope is broadcast to the other parties after a
//! latency with jitter, and may be dropped or duplicated; jitter reorders. Delivery order
//! is a pure function of the seed and the send order.

use serde::{Deserialize, Serialize};

use super::{Envelope, Sender};
use crate::rng::Rng;

/// Channel impairments.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChannelConfig {
    /// Mean latency, seconds (a local radio link with an LLM-side queue: 0.3 s).
    pub latency_s: f32,
    /// Uniform jitter added to the latency, seconds (reorders close messages).
    pub jitter_s: f32,
    /// Probability a delivery is lost.
    pub drop_prob: f32,
    /// Probability a delivery arrives twice.
    pub duplicate_prob: f32,
}

impl Default for ChannelConfig {
    fn default() -> Self {
        Self {
            latency_s: 0.3,
            jitter_s: 0.2,
            drop_prob: 0.0,
            duplicate_prob: 0.0,
        }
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
}

impl Channel {
    /// A channel with impairments drawn from `rng`.
    pub fn new(config: ChannelConfig, rng: Rng) -> Self {
        Self {
            config,
            rng,
            in_flight: Vec::new(),
            counter: 0,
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
            return;
        }
        let copies = if self.rng.chance(self.config.duplicate_prob) {
            2
        } else {
            1
        };
        for _ in 0..copies {
            let delay =
                self.config.latency_s.max(0.0) + self.config.jitter_s.max(0.0) * self.rng.unit();
            self.counter += 1;
            self.in_flight.push(InFlight {
                deliver_at_s: now_s + delay,
                order: self.counter,
                to,
                envelope: envelope.clone(),
            });
        }
    }

    /// Everything due by `now_s`, in delivery order (time, then send order).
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
}
