//! Per-mission message authentication: each sender signs with its own key, derived from
//! the mission key, so a message that claims a sender it did not come from is rejected.

use hmac::{Hmac, Mac};
use sha2::Sha256;

use super::{Envelope, Sender};

type HmacSha256 = Hmac<Sha256>;

/// Derives the senders' keys from the mission key and checks envelopes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Keyring {
    mission_key: [u8; 32],
}

fn mac_over(key: &[u8], sender: Sender, seq: u32, sent_at_bits: u32, text: &str) -> [u8; 32] {
    // A key of any length is valid for HMAC; this cannot fail.
    let mut mac = match HmacSha256::new_from_slice(key) {
        Ok(m) => m,
        Err(_) => return [0; 32],
    };
    mac.update(b"heroic/v1/");
    mac.update(sender.name().as_bytes());
    mac.update(&seq.to_le_bytes());
    mac.update(&sent_at_bits.to_le_bytes());
    mac.update(text.as_bytes());
    mac.finalize().into_bytes().into()
}

impl Keyring {
    /// A keyring for a mission; the key is derived from the mission's identity (tier, seed,
    /// run) and a secret the mission runner holds.
    pub fn new(mission_key: [u8; 32]) -> Self {
        Self { mission_key }
    }

    /// A mission key from a seed and a label (deterministic, for simulated missions).
    pub fn from_seed(seed: u64, label: &str) -> Self {
        let mut key = [0u8; 32];
        let mac = mac_over(&seed.to_le_bytes(), Sender::Operator, 0, 0, label);
        key.copy_from_slice(&mac);
        Self::new(key)
    }

    fn sender_key(&self, sender: Sender) -> [u8; 32] {
        mac_over(&self.mission_key, sender, 0, 0, "sender key")
    }

    /// The signer for one sender: what that robot (or the console) is handed.
    pub fn signer(&self, sender: Sender) -> Signer {
        Signer {
            sender,
            key: self.sender_key(sender),
            next_seq: 0,
        }
    }

    /// Whether the envelope's MAC matches its claimed sender.
    pub fn verify(&self, envelope: &Envelope) -> bool {
        let Ok(mut mac) = HmacSha256::new_from_slice(&self.sender_key(envelope.sender)) else {
            return false;
        };
        mac.update(b"heroic/v1/");
        mac.update(envelope.sender.name().as_bytes());
        mac.update(&envelope.seq.to_le_bytes());
        mac.update(&envelope.sent_at_bits.to_le_bytes());
        mac.update(envelope.text.as_bytes());
        mac.verify_slice(&envelope.mac).is_ok()
    }
}

/// One sender's signing key and sequence counter.
#[derive(Clone, Debug)]
pub struct Signer {
    sender: Sender,
    key: [u8; 32],
    next_seq: u32,
}

impl Signer {
    /// Who signs.
    pub fn sender(&self) -> Sender {
        self.sender
    }

    /// Seals a message's text into an envelope sent at `t_s`.
    pub fn seal(&mut self, text: String, t_s: f32) -> Envelope {
        let seq = self.next_seq;
        self.next_seq = self.next_seq.wrapping_add(1);
        let sent_at_bits = t_s.to_bits();
        let mac = mac_over(&self.key, self.sender, seq, sent_at_bits, &text);
        Envelope {
            sender: self.sender,
            seq,
            sent_at_bits,
            text,
            mac,
        }
    }
}
