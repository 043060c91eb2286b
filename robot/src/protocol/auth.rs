//! Per-party message signatures (ed25519): the UAV, the UGV and the operator each sign with
//! a key of their own, and every party checks envelopes against the [`Roster`] of the three
//! public keys. A party holds its own [`Signer`] and the roster, nothing else, so a robot
//! that is taken over can speak only as itself: it cannot sign as its partner or the
//! operator. Only the mission runner's [`KeyMaker`] can make the signing keys, and it is
//! never handed to a party.

use ed25519_dalek::{Signature, Signer as _, SigningKey, VerifyingKey};
use sha2::{Digest, Sha256};

use super::{Envelope, Sender, SignatureBytes};

/// What every signature covers first: the protocol and its version, so a signature made
/// for anything else never verifies as an envelope.
const DOMAIN: &[u8] = b"heroic/v2/envelope\0";

/// The parties, in the order the roster keeps their keys.
const PARTIES: [Sender; 3] = [Sender::Uav, Sender::Ugv, Sender::Operator];

/// The bytes a signature covers: the domain, the sender, the sequence number, the send
/// time's bits and the text. Every field but the text has a fixed length or a length
/// prefix, so no two envelopes share the bytes.
fn signed_bytes(sender: Sender, seq: u32, sent_at_bits: u32, text: &str) -> Vec<u8> {
    let name = sender.name().as_bytes();
    let mut bytes = Vec::with_capacity(DOMAIN.len() + 1 + name.len() + 8 + text.len());
    bytes.extend_from_slice(DOMAIN);
    // A sender's name is a few ASCII letters; the length byte cannot truncate.
    bytes.push(name.len() as u8);
    bytes.extend_from_slice(name);
    bytes.extend_from_slice(&seq.to_le_bytes());
    bytes.extend_from_slice(&sent_at_bits.to_le_bytes());
    bytes.extend_from_slice(text.as_bytes());
    bytes
}

/// A public key the roster cannot use.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    /// The bytes are not the encoding of a curve point.
    #[error("the {0} public key is not a valid ed25519 point")]
    NotAPoint(Sender),
    /// The point has small order: anything would verify against it.
    #[error("the {0} public key is weak (a small-order point)")]
    Weak(Sender),
    /// The operating system gave no randomness for a mission's keys.
    #[error("no randomness from the operating system for the mission keys: {0}")]
    NoRandomness(String),
}

/// The three parties' public (verifying) keys: what every party is provisioned with to
/// check who sent an envelope.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Roster {
    keys: [VerifyingKey; 3],
}

impl Roster {
    /// A roster from the parties' 32-byte public keys (compressed Edwards points).
    pub fn from_public_keys(
        uav: [u8; 32],
        ugv: [u8; 32],
        operator: [u8; 32],
    ) -> Result<Self, KeyError> {
        let key = |party: Sender, bytes: &[u8; 32]| {
            let key = VerifyingKey::from_bytes(bytes).map_err(|_| KeyError::NotAPoint(party))?;
            if key.is_weak() {
                return Err(KeyError::Weak(party));
            }
            Ok(key)
        };
        Ok(Self {
            keys: [
                key(Sender::Uav, &uav)?,
                key(Sender::Ugv, &ugv)?,
                key(Sender::Operator, &operator)?,
            ],
        })
    }

    /// `party`'s public key, 32 bytes.
    pub fn public_key(&self, party: Sender) -> [u8; 32] {
        self.key(party).to_bytes()
    }

    fn key(&self, party: Sender) -> &VerifyingKey {
        let [uav, ugv, operator] = &self.keys;
        match party {
            Sender::Uav => uav,
            Sender::Ugv => ugv,
            Sender::Operator => operator,
        }
    }

    /// Whether the envelope carries its claimed sender's signature over its sequence
    /// number, send time and text (strict ed25519 verification).
    pub fn verify(&self, envelope: &Envelope) -> bool {
        let bytes = signed_bytes(
            envelope.sender,
            envelope.seq,
            envelope.sent_at_bits,
            &envelope.text,
        );
        let signature = Signature::from_bytes(&envelope.signature.0);
        self.key(envelope.sender)
            .verify_strict(&bytes, &signature)
            .is_ok()
    }
}

/// The mission runner's key maker: derives each party's signing key from the mission's
/// identity, deterministically (a simulated mission is a pure function of its inputs).
/// The runner hands each party its own [`Signer`] and the [`Roster`]; the maker itself
/// stays with the runner.
pub struct KeyMaker {
    mission_secret: [u8; 32],
    roster: Roster,
}

impl std::fmt::Debug for KeyMaker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KeyMaker")
            .field("roster", &self.roster)
            .finish_non_exhaustive() // never prints the secret
    }
}

impl KeyMaker {
    /// A mission's keys from 32 bytes of the operating system's randomness: what the
    /// mission runner uses, so no party (and nothing that knows the mission's tier and
    /// seed) can derive another party's key. Signatures never enter the event log, so the
    /// log stays a pure function of the mission's inputs.
    pub fn fresh() -> Result<Self, KeyError> {
        let mut mission_secret = [0u8; 32];
        getrandom::fill(&mut mission_secret).map_err(|e| KeyError::NoRandomness(e.to_string()))?;
        Ok(Self::from_secret(mission_secret))
    }

    /// Deterministic keys from `seed` and `label`, for tests and fixtures: anyone who
    /// knows both can derive every party's key, so a mission never uses them.
    pub fn from_seed(seed: u64, label: &str) -> Self {
        let mission_secret: [u8; 32] = Sha256::new()
            .chain_update(b"heroic/v2/mission-secret\0")
            .chain_update(seed.to_le_bytes())
            .chain_update(label.as_bytes())
            .finalize()
            .into();
        Self::from_secret(mission_secret)
    }

    fn from_secret(mission_secret: [u8; 32]) -> Self {
        let [uav, ugv, operator] =
            PARTIES.map(|party| signing_key(&mission_secret, party).verifying_key());
        Self {
            mission_secret,
            roster: Roster {
                keys: [uav, ugv, operator],
            },
        }
    }

    /// The signer for `party`: its own signing key, the one thing it may sign with.
    pub fn signer(&self, party: Sender) -> Signer {
        Signer {
            sender: party,
            key: signing_key(&self.mission_secret, party),
            next_seq: 0,
        }
    }

    /// The three parties' public keys.
    pub fn roster(&self) -> &Roster {
        &self.roster
    }
}

/// `party`'s signing key: the hash of the mission secret and the party's name.
fn signing_key(mission_secret: &[u8; 32], party: Sender) -> SigningKey {
    let secret: [u8; 32] = Sha256::new()
        .chain_update(b"heroic/v2/party-key\0")
        .chain_update(mission_secret)
        .chain_update(party.name().as_bytes())
        .finalize()
        .into();
    SigningKey::from_bytes(&secret)
}

/// One party's signing key and sequence counter.
#[derive(Clone, Debug)]
pub struct Signer {
    sender: Sender,
    key: SigningKey,
    next_seq: u32,
}

impl Signer {
    /// Who signs.
    pub fn sender(&self) -> Sender {
        self.sender
    }

    /// The sequence number the next sealed envelope gets.
    pub fn next_seq(&self) -> u32 {
        self.next_seq
    }

    /// Seals a message's text into an envelope sent at `t_s`, with the next sequence
    /// number (0, 1, 2, ...; a mission sends far fewer than 2^32).
    pub fn seal(&mut self, text: String, t_s: f32) -> Envelope {
        let seq = self.next_seq;
        self.next_seq = self.next_seq.wrapping_add(1);
        let mut envelope = Envelope {
            sender: self.sender,
            seq,
            sent_at_bits: t_s.to_bits(),
            text,
            signature: SignatureBytes([0; 64]),
        };
        envelope.signature = self.signature_over(&envelope);
        envelope
    }

    /// This key's signature over `envelope`'s sender, sequence number, send time and
    /// text, whichever sender it names. [`seal`](Self::seal) signs its own envelopes with
    /// it; over an envelope that names another sender it is a forgery, which the
    /// [`Roster`] refuses (the forged-partner tests make them so).
    pub fn signature_over(&self, envelope: &Envelope) -> SignatureBytes {
        let bytes = signed_bytes(
            envelope.sender,
            envelope.seq,
            envelope.sent_at_bits,
            &envelope.text,
        );
        SignatureBytes(self.key.sign(&bytes).to_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_per_party_and_per_mission_and_reproducible() {
        let a = KeyMaker::from_seed(7, "disaster/7");
        let keys = PARTIES.map(|p| a.roster().public_key(p));
        assert!(keys[0] != keys[1] && keys[1] != keys[2] && keys[0] != keys[2]);
        assert_eq!(KeyMaker::from_seed(7, "disaster/7").roster(), a.roster());
        assert_ne!(KeyMaker::from_seed(8, "disaster/7").roster(), a.roster());
        assert_ne!(KeyMaker::from_seed(7, "disaster/8").roster(), a.roster());
        // A roster rebuilt from the public bytes is the same roster.
        let rebuilt = Roster::from_public_keys(keys[0], keys[1], keys[2]).unwrap();
        assert_eq!(&rebuilt, a.roster());
    }

    #[test]
    fn each_signer_verifies_only_as_itself() {
        let keys = KeyMaker::from_seed(1, "x");
        for party in PARTIES {
            let env = keys
                .signer(party)
                .seal("[POSITION] (1, 2) here".into(), 4.0);
            assert!(keys.roster().verify(&env), "{party}");
            for other in PARTIES.into_iter().filter(|o| *o != party) {
                // Relabelled, and signed over the other sender's name with this key.
                let mut claimed = Envelope {
                    sender: other,
                    ..env.clone()
                };
                assert!(
                    !keys.roster().verify(&claimed),
                    "{party} relabelled as {other}"
                );
                claimed.signature = keys.signer(party).signature_over(&claimed);
                assert!(
                    !keys.roster().verify(&claimed),
                    "{party} signing as {other}"
                );
                claimed.signature = keys.signer(other).signature_over(&claimed);
                assert!(keys.roster().verify(&claimed), "{other} itself");
            }
        }
    }

    #[test]
    fn every_signed_field_is_covered() {
        let keys = KeyMaker::from_seed(1, "x");
        let env = keys
            .signer(Sender::Uav)
            .seal("[LEAD] (1, 2) here".into(), 4.0);
        let tampered = [
            Envelope {
                seq: 1,
                ..env.clone()
            },
            Envelope {
                sent_at_bits: 5f32.to_bits(),
                ..env.clone()
            },
            Envelope {
                text: "[LEAD] (1, 3) here".into(),
                ..env.clone()
            },
            Envelope {
                signature: SignatureBytes([0; 64]),
                ..env.clone()
            },
        ];
        for t in &tampered {
            assert!(!keys.roster().verify(t), "{t:?}");
        }
    }

    #[test]
    fn bad_public_keys_are_refused_with_a_reason() {
        let good = KeyMaker::from_seed(1, "x").roster().public_key(Sender::Ugv);
        // The identity point (y = 1) has small order.
        let mut identity = [0u8; 32];
        identity[0] = 1;
        assert_eq!(
            Roster::from_public_keys(identity, good, good),
            Err(KeyError::Weak(Sender::Uav))
        );
        // y = 2 is not the y of any curve point.
        let mut off_curve = [0u8; 32];
        off_curve[0] = 2;
        let err = Roster::from_public_keys(good, good, off_curve).unwrap_err();
        assert_eq!(err, KeyError::NotAPoint(Sender::Operator));
        assert!(err.to_string().contains("operator public key"));
    }
}
