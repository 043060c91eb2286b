//! The language protocol (paper, Sec. "Language Protocol"): plain-language messages that
//! open with one of eight tags (and the baselines' two, [CLAIM] and [GRAPH]). The reflex reads only the tag and the coordinates; the body
//! is free text for the planner and the operator.
//!
//! Messages travel as authenticated [`Envelope`]s (HMAC-SHA256 with a per-sender key
//! derived from the mission key) over a [`Channel`] with latency, drops, duplicates and
//! reordering. A receiving [`Inbox`] rejects forged senders, malformed tags, oversized
//! bodies, non-finite or out-of-disk coordinates and duplicates, and says why.

mod auth;
mod channel;
mod message;

pub use auth::{Keyring, Signer};
pub use channel::{Channel, ChannelConfig, Outage, REORDER_HOLD_S};
pub use message::{
    format, graph_body, graph_nodes, parse, GraphNode, Message, ParseError, Sender, Tag,
    MAX_BODY_BYTES,
};

use glam::Vec2;
use serde::{Deserialize, Serialize};

/// A message on the wire: who claims to send it, its sequence number and send time, the
/// formatted text, and the MAC over all of them.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Envelope {
    /// Claimed sender.
    pub sender: Sender,
    /// The sender's sequence number (for de-duplication).
    pub seq: u32,
    /// Send time, as f32 bits so the envelope stays `Eq` and hashes exactly.
    pub sent_at_bits: u32,
    /// The message text: tag, body, coordinates.
    pub text: String,
    /// HMAC-SHA256 tag.
    pub mac: [u8; 32],
}

impl Envelope {
    /// Send time, seconds.
    pub fn sent_at_s(&self) -> f32 {
        f32::from_bits(self.sent_at_bits)
    }
}

/// Why an inbox refused an envelope.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Rejection {
    /// The MAC does not match the claimed sender's key.
    #[error("forged or corrupted message claiming to be from {0}")]
    Forged(Sender),
    /// The same (sender, seq) arrived before.
    #[error("duplicate of {0} message #{1}")]
    Duplicate(Sender, u32),
    /// The text does not parse.
    #[error("{0}")]
    Malformed(ParseError),
    /// A coordinate lies outside the search disk.
    #[error("coordinate ({0:.1}, {1:.1}) lies outside the search disk")]
    OutsideDisk(f32, f32),
    /// A robot sent its own message back.
    #[error("echo of our own message")]
    Echo,
}

/// A robot's (or the console's) receiving end.
#[derive(Clone, Debug)]
pub struct Inbox {
    owner: Sender,
    keyring: Keyring,
    disk_centre_m: Vec2,
    disk_radius_m: f32,
    seen: Vec<(Sender, u32)>,
}

impl Inbox {
    /// An inbox for `owner` that checks MACs with `keyring` and coordinates against the
    /// search disk (with a 10 m margin).
    pub fn new(owner: Sender, keyring: Keyring, disk_centre_m: Vec2, disk_radius_m: f32) -> Self {
        Self {
            owner,
            keyring,
            disk_centre_m,
            disk_radius_m,
            seen: Vec::new(),
        }
    }

    /// Accepts or rejects one envelope.
    pub fn accept(&mut self, envelope: &Envelope) -> Result<Message, Rejection> {
        if !self.keyring.verify(envelope) {
            return Err(Rejection::Forged(envelope.sender));
        }
        if envelope.sender == self.owner {
            return Err(Rejection::Echo);
        }
        let key = (envelope.sender, envelope.seq);
        if self.seen.contains(&key) {
            return Err(Rejection::Duplicate(envelope.sender, envelope.seq));
        }
        let message = parse(envelope.sender, &envelope.text).map_err(Rejection::Malformed)?;
        for p in message.point_m.iter().chain(&message.waypoints_m) {
            if p.distance(self.disk_centre_m) > self.disk_radius_m + 10.0 {
                return Err(Rejection::OutsideDisk(p.x, p.y));
            }
        }
        self.seen.push(key);
        Ok(Message {
            sent_at_s: envelope.sent_at_s(),
            seq: envelope.seq,
            ..message
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn setup() -> (Keyring, Signer, Signer, Inbox) {
        let keys = Keyring::from_seed(7, "disaster/7");
        let uav = keys.signer(Sender::Uav);
        let op = keys.signer(Sender::Operator);
        let inbox = Inbox::new(Sender::Ugv, keys.clone(), Vec2::ZERO, 40.0);
        (keys, uav, op, inbox)
    }

    #[test]
    fn a_signed_message_is_accepted_once() {
        let (_, mut uav, _, mut inbox) = setup();
        let text = format(&Message::new(
            Sender::Uav,
            Tag::Lead,
            Some(Vec2::new(5.0, 6.0)),
            "rubble pile, possible victim",
        ));
        let env = uav.seal(text, 12.5);
        let m = inbox.accept(&env).unwrap();
        assert_eq!(
            (m.tag, m.point_m, m.sent_at_s),
            (Some(Tag::Lead), Some(Vec2::new(5.0, 6.0)), 12.5)
        );
        assert_eq!(
            inbox.accept(&env),
            Err(Rejection::Duplicate(Sender::Uav, 0))
        );
    }

    #[test]
    fn a_forged_sender_is_rejected() {
        let (keys, _, mut op, mut inbox) = setup();
        // The operator's console signs a message but claims to be the UAV.
        let mut env = op.seal("[CONVERGE] (1.0, 1.0) come here".into(), 3.0);
        env.sender = Sender::Uav;
        assert_eq!(inbox.accept(&env), Err(Rejection::Forged(Sender::Uav)));
        // A message from another mission's keys.
        let mut other = Keyring::from_seed(8, "disaster/8").signer(Sender::Uav);
        let env = other.seal("[LEAD] (1.0, 1.0) here".into(), 3.0);
        assert!(!keys.verify(&env));
        assert_eq!(inbox.accept(&env), Err(Rejection::Forged(Sender::Uav)));
        // Tampered text.
        let mut uav = keys.signer(Sender::Uav);
        let mut env = uav.seal("[LEAD] (1.0, 1.0) here".into(), 3.0);
        env.text = "[LEAD] (9.0, 9.0) here".into();
        assert_eq!(inbox.accept(&env), Err(Rejection::Forged(Sender::Uav)));
    }

    #[test]
    fn bad_content_is_rejected_with_a_reason() {
        let (_, mut uav, mut op, mut inbox) = setup();
        let cases = [
            "[LAED] (1, 2) typo".to_string(),
            format!("[LEAD] (1, 2) {}", "x".repeat(1 << 20)),
            "[LEAD] (500, 2) far away".to_string(),
            "[LEAD] (NaN, 2) broken".to_string(),
        ];
        for text in cases {
            let env = uav.seal(text.clone(), 1.0);
            let err = inbox.accept(&env).unwrap_err();
            assert!(!err.to_string().is_empty(), "{text:.40}");
        }
        // The operator may write plain text; text imitating a tag still parses as tagged.
        let env = op.seal("search the north-east corner first".into(), 2.0);
        assert_eq!(inbox.accept(&env).unwrap().tag, None);
    }

    #[test]
    fn the_channel_is_deterministic_and_impaired_as_configured() {
        let config = ChannelConfig {
            latency_s: 0.5,
            jitter_s: 1.0,
            drop_prob: 0.2,
            duplicate_prob: 0.2,
            ..ChannelConfig::default()
        };
        let run = || {
            let keys = Keyring::from_seed(1, "x");
            let mut uav = keys.signer(Sender::Uav);
            let mut ch = Channel::new(config.clone(), Rng::new(3, "channel"));
            let mut got = Vec::new();
            for k in 0..200 {
                let t = k as f32 * 0.1;
                ch.send(uav.seal(format!("[POSITION] ({k}, 0) heartbeat"), t), t);
                got.extend(ch.deliver(t).into_iter().map(|(to, e)| (to, e.seq)));
            }
            got.extend(ch.deliver(1e9).into_iter().map(|(to, e)| (to, e.seq)));
            got
        };
        let a = run();
        assert_eq!(a, run());
        let to_ugv: Vec<u32> = a
            .iter()
            .filter(|(to, _)| *to == Sender::Ugv)
            .map(|(_, s)| *s)
            .collect();
        let unique: std::collections::BTreeSet<u32> = to_ugv.iter().copied().collect();
        assert!(unique.len() < 200, "some dropped");
        assert!(to_ugv.len() > unique.len(), "some duplicated");
        assert!(to_ugv.windows(2).any(|w| w[1] < w[0]), "some reordered");
        assert!(
            a.iter().all(|(to, _)| *to != Sender::Uav),
            "no echo to the sender"
        );
    }
}
