//! The language protocol (paper, Sec. "Language Protocol"): plain-language messages that
//! open with one of eight tags (and the baselines' two, [CLAIM] and [GRAPH]). The reflex reads only the tag and the coordinates; the body
//! is free text for the planner and the operator.
//!
//! Messages travel as signed [`Envelope`]s over a [`Channel`] with latency, drops,
//! duplicates and reordering. Each party (the UAV, the UGV, the operator) signs with its
//! own ed25519 key ([`Signer`]) and checks what it receives against the [`Roster`] of the
//! three public keys, so a robot can sign only as itself; the mission runner's
//! [`KeyMaker`] makes the keys and stays with the runner. A receiving [`Inbox`] rejects
//! forged senders, replays (a per-sender window of sequence numbers, [`REPLAY_WINDOW`]
//! wide, that still takes what the channel merely reordered), malformed tags, oversized
//! bodies, non-finite or out-of-disk coordinates and duplicates, and says why.

mod auth;
mod channel;
mod message;
mod replay;

pub use auth::{KeyError, KeyMaker, Roster, Signer};
pub use channel::{Channel, ChannelConfig, Outage, REORDER_HOLD_S};
pub use message::{
    format, graph_body, graph_nodes, parse, GraphNode, Message, ParseError, Sender, Tag,
    MAX_BODY_BYTES,
};
pub use replay::REPLAY_WINDOW;

use glam::Vec2;
use serde::{Deserialize, Serialize};

use replay::{Refusal, ReplayWindow};

/// A message on the wire: who claims to send it, its sequence number and send time, the
/// formatted text, and the sender's signature over all of them.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Envelope {
    /// Claimed sender.
    pub sender: Sender,
    /// The sender's sequence number (for de-duplication and the replay window).
    pub seq: u32,
    /// Send time, as f32 bits so the envelope stays `Eq` and hashes exactly.
    pub sent_at_bits: u32,
    /// The message text: tag, body, coordinates.
    pub text: String,
    /// The sender's ed25519 signature.
    pub signature: SignatureBytes,
}

impl Envelope {
    /// Send time, seconds.
    pub fn sent_at_s(&self) -> f32 {
        f32::from_bits(self.sent_at_bits)
    }
}

/// An ed25519 signature's 64 bytes; serialized as 128 lower-case hex digits.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct SignatureBytes(pub [u8; 64]);

impl std::fmt::Debug for SignatureBytes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SignatureBytes({self})")
    }
}

impl std::fmt::Display for SignatureBytes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.iter().try_for_each(|b| write!(f, "{b:02x}"))
    }
}

impl SignatureBytes {
    /// 128 hex digits (either case) to the 64 bytes; the error says what is wrong.
    fn from_hex(hex: &str) -> Result<Self, String> {
        let nibble = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
        if hex.len() != 128 {
            return Err(format!(
                "a signature is 128 hex digits, not {} characters",
                hex.chars().count()
            ));
        }
        let mut bytes = [0u8; 64];
        for (byte, pair) in bytes.iter_mut().zip(hex.as_bytes().chunks_exact(2)) {
            let (Some(hi), Some(lo)) = (
                pair.first().and_then(|c| nibble(*c)),
                pair.get(1).and_then(|c| nibble(*c)),
            ) else {
                return Err("a signature holds only hex digits".into());
            };
            *byte = hi << 4 | lo;
        }
        Ok(Self(bytes))
    }
}

impl Serialize for SignatureBytes {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for SignatureBytes {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let hex = std::borrow::Cow::<'de, str>::deserialize(deserializer)?;
        Self::from_hex(&hex).map_err(serde::de::Error::custom)
    }
}

/// Why an inbox refused an envelope.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Rejection {
    /// The signature is not the claimed sender's.
    #[error("forged or corrupted message claiming to be from {0}")]
    Forged(Sender),
    /// The same (sender, seq) arrived before.
    #[error("duplicate of {0} message #{1}")]
    Duplicate(Sender, u32),
    /// The sequence number lies below the sender's replay window: a replay, or a message
    /// held back longer than the window covers.
    #[error(
        "replayed or stale {sender} message #{seq}: more than {REPLAY_WINDOW} behind #{newest}"
    )]
    Replayed {
        /// Claimed (and verified) sender.
        sender: Sender,
        /// The envelope's sequence number.
        seq: u32,
        /// The newest sequence number accepted from that sender.
        newest: u32,
    },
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

/// A robot's (or the console's) receiving end: the roster of public keys, the search disk
/// and one replay window per sender.
#[derive(Clone, Debug)]
pub struct Inbox {
    owner: Sender,
    roster: Roster,
    disk_centre_m: Vec2,
    disk_radius_m: f32,
    /// Replay windows, UAV, UGV, operator.
    windows: [ReplayWindow; 3],
}

impl Inbox {
    /// An inbox for `owner` that checks signatures against `roster` and coordinates
    /// against the search disk (with a 10 m margin).
    pub fn new(owner: Sender, roster: Roster, disk_centre_m: Vec2, disk_radius_m: f32) -> Self {
        Self {
            owner,
            roster,
            disk_centre_m,
            disk_radius_m,
            windows: [ReplayWindow::default(); 3],
        }
    }

    fn window(&mut self, sender: Sender) -> &mut ReplayWindow {
        let [uav, ugv, operator] = &mut self.windows;
        match sender {
            Sender::Uav => uav,
            Sender::Ugv => ugv,
            Sender::Operator => operator,
        }
    }

    /// Accepts or rejects one envelope. Only an accepted envelope moves its sender's
    /// replay window.
    pub fn accept(&mut self, envelope: &Envelope) -> Result<Message, Rejection> {
        if !self.roster.verify(envelope) {
            return Err(Rejection::Forged(envelope.sender));
        }
        if envelope.sender == self.owner {
            return Err(Rejection::Echo);
        }
        let (sender, seq) = (envelope.sender, envelope.seq);
        match self.window(sender).check(seq) {
            Ok(()) => {}
            Err(Refusal::Duplicate) => return Err(Rejection::Duplicate(sender, seq)),
            Err(Refusal::Stale { newest }) => {
                return Err(Rejection::Replayed {
                    sender,
                    seq,
                    newest,
                })
            }
        }
        let message = parse(sender, &envelope.text).map_err(Rejection::Malformed)?;
        for p in message.point_m.iter().chain(&message.waypoints_m) {
            if p.distance(self.disk_centre_m) > self.disk_radius_m + 10.0 {
                return Err(Rejection::OutsideDisk(p.x, p.y));
            }
        }
        self.window(sender).mark(seq);
        Ok(Message {
            sent_at_s: envelope.sent_at_s(),
            seq,
            ..message
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn setup() -> (KeyMaker, Signer, Signer, Inbox) {
        let keys = KeyMaker::from_seed(7, "disaster/7");
        let uav = keys.signer(Sender::Uav);
        let op = keys.signer(Sender::Operator);
        let inbox = Inbox::new(Sender::Ugv, keys.roster().clone(), Vec2::ZERO, 40.0);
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
        let mut other = KeyMaker::from_seed(8, "disaster/8").signer(Sender::Uav);
        let env = other.seal("[LEAD] (1.0, 1.0) here".into(), 3.0);
        assert!(!keys.roster().verify(&env));
        assert_eq!(inbox.accept(&env), Err(Rejection::Forged(Sender::Uav)));
        // The UGV's own key cannot speak for its partner either (this inbox is the
        // operator's, so the UGV's message is not an echo there).
        let mut console = Inbox::new(Sender::Operator, keys.roster().clone(), Vec2::ZERO, 40.0);
        let mut ugv = keys.signer(Sender::Ugv);
        let mut env = ugv.seal("[MISSION COMPLETE] (1.0, 1.0) found".into(), 3.0);
        env.sender = Sender::Uav;
        assert_eq!(console.accept(&env), Err(Rejection::Forged(Sender::Uav)));
        // Tampered text.
        let mut uav = keys.signer(Sender::Uav);
        let mut env = uav.seal("[LEAD] (1.0, 1.0) here".into(), 3.0);
        env.text = "[LEAD] (9.0, 9.0) here".into();
        assert_eq!(inbox.accept(&env), Err(Rejection::Forged(Sender::Uav)));
    }

    #[test]
    fn reordered_envelopes_pass_and_replays_do_not() {
        let (_, mut uav, _, mut inbox) = setup();
        let sent: Vec<Envelope> = (0..100)
            .map(|k| uav.seal(format!("[POSITION] ({}, 0) heartbeat", k % 30), k as f32))
            .collect();
        let accept = |inbox: &mut Inbox, k: usize| inbox.accept(&sent[k]).map(|m| m.seq);
        // The channel reorders: 0..10 arrive backwards, then 10..70 in pairs swapped.
        for k in (0..10).rev() {
            assert_eq!(accept(&mut inbox, k), Ok(k as u32));
        }
        for pair in (10..70).step_by(2) {
            assert_eq!(accept(&mut inbox, pair + 1), Ok(pair as u32 + 1));
            assert_eq!(accept(&mut inbox, pair), Ok(pair as u32));
        }
        // A plain repeat inside the window is a duplicate.
        assert_eq!(
            accept(&mut inbox, 60),
            Err(Rejection::Duplicate(Sender::Uav, 60))
        );
        // A captured envelope re-sent after the window moved past it is refused.
        let err = accept(&mut inbox, 3).unwrap_err();
        assert_eq!(
            err,
            Rejection::Replayed {
                sender: Sender::Uav,
                seq: 3,
                newest: 69
            }
        );
        assert!(
            err.to_string().contains("replayed or stale UAV message #3"),
            "{err}"
        );
        // A held-back envelope still inside the window is accepted late.
        let mut late = Inbox::new(Sender::Ugv, inbox.roster.clone(), Vec2::ZERO, 40.0);
        for k in 1..REPLAY_WINDOW as usize {
            accept(&mut late, k).unwrap();
        }
        assert_eq!(accept(&mut late, 0), Ok(0));
        assert_eq!(
            accept(&mut late, 0),
            Err(Rejection::Duplicate(Sender::Uav, 0))
        );
        // A rejected envelope does not move the window: a correctly signed but malformed
        // message far ahead leaves the next real one acceptable.
        for _ in 0..1000 {
            uav.seal(String::new(), 0.0);
        }
        let bad = uav.seal("[LAED] (1, 2) typo".into(), 80.0);
        assert!(matches!(late.accept(&bad), Err(Rejection::Malformed(_))));
        assert_eq!(accept(&mut late, 65), Ok(65));
        // Each sender has a window of its own.
        let (keys, _, mut op, _) = setup();
        let mut inbox = Inbox::new(Sender::Ugv, keys.roster().clone(), Vec2::ZERO, 40.0);
        let mut uav = keys.signer(Sender::Uav);
        for k in 0..100 {
            inbox
                .accept(&uav.seal("[POSITION] (1, 0) heartbeat".into(), k as f32))
                .unwrap();
        }
        assert_eq!(
            inbox.accept(&op.seal("go north".into(), 1.0)).unwrap().seq,
            0
        );
    }

    #[test]
    fn an_envelope_round_trips_through_json_with_its_signature() {
        let (keys, mut uav, _, _) = setup();
        let env = uav.seal("[LEAD] (5.0, 6.0) rubble pile".into(), 12.5);
        let json = serde_json::to_string(&env).unwrap();
        assert!(
            json.contains(&format!("\"signature\":\"{}\"", env.signature)),
            "{json}"
        );
        let back: Envelope = serde_json::from_str(&json).unwrap();
        assert_eq!(back, env);
        assert!(keys.roster().verify(&back));
        for bad in ["\"abc\"", &format!("\"{}\"", "zz".repeat(64))] {
            let json = json.replace(&format!("\"{}\"", env.signature), bad);
            let err = serde_json::from_str::<Envelope>(&json).unwrap_err();
            assert!(err.to_string().contains("signature"), "{err}");
        }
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
            let keys = KeyMaker::from_seed(1, "x");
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
