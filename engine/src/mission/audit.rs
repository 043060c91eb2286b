//! The completeness audit of one mission's event log (the soak's `incomplete` count): a
//! complete log ends with its outcome, and every envelope the channel handed to a party
//! was logged as sent, by the sender it names, at the time it carries, with the text it
//! carries. A delivery with no such send is traffic the log lost (or a forgery, which
//! only tests inject).

use heroic_robot::protocol::{Envelope, Sender};

use super::events::{Event, Fnv1a};

/// One envelope the channel handed over, as the audit reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Delivery {
    /// Who it was handed to.
    pub to: Sender,
    /// Who it names as its sender.
    pub from: Sender,
    /// Its send time, as f32 bits.
    pub sent_at_bits: u32,
    /// FNV-1a of its text.
    pub text_hash: u64,
}

impl Delivery {
    /// The delivery of `envelope` to `to`.
    pub fn of(to: Sender, envelope: &Envelope) -> Self {
        Self {
            to,
            from: envelope.sender,
            sent_at_bits: envelope.sent_at_bits,
            text_hash: text_hash(&envelope.text),
        }
    }
}

fn text_hash(text: &str) -> u64 {
    let mut h = Fnv1a::default();
    h.write(text.as_bytes());
    h.finish()
}

/// What makes a log incomplete.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Incomplete {
    /// An event of the saved log does not read back (its JSON line, as "Save log" and
    /// `run --json` write it).
    #[error("event {index} of the saved log does not read back: {reason}")]
    Unreadable {
        /// Its index in the log.
        index: usize,
        /// What the parser said.
        reason: String,
    },
    /// The log has no outcome, or the outcome is not its last event.
    #[error("the log does not end with the mission's outcome")]
    NoOutcome,
    /// A delivered envelope matches no logged send.
    #[error("a message from {from} sent at {sent_at_s:.1} s was delivered to {to} but never logged as sent")]
    UnloggedDelivery {
        /// Its claimed sender.
        from: Sender,
        /// Who got it.
        to: Sender,
        /// Its send time, seconds.
        sent_at_s: f32,
    },
}

/// [`audit`] of the log as saved: each event written as its JSON line and read back, the
/// read-back log audited (an event that does not survive the trip is a problem too, and the
/// trip makes the audit independent of the in-memory log the sends were logged into).
pub fn audit_saved(events: &[Event], deliveries: &[Delivery]) -> Vec<Incomplete> {
    let mut problems = Vec::new();
    let mut saved = Vec::with_capacity(events.len());
    for (index, e) in events.iter().enumerate() {
        let back = serde_json::to_string(e)
            .map_err(|err| err.to_string())
            .and_then(|line| serde_json::from_str::<Event>(&line).map_err(|err| err.to_string()));
        match back {
            Ok(e) => saved.push(e),
            Err(reason) => problems.push(Incomplete::Unreadable { index, reason }),
        }
    }
    problems.extend(audit(&saved, deliveries));
    problems
}

/// Every way `events` is incomplete given the channel's `deliveries` (empty: complete).
/// Unlogged deliveries are reported once per distinct message.
pub fn audit(events: &[Event], deliveries: &[Delivery]) -> Vec<Incomplete> {
    let mut problems = Vec::new();
    if !matches!(events.last(), Some(Event::Outcome { .. })) {
        problems.push(Incomplete::NoOutcome);
    }
    let mut sent: Vec<(Sender, u32, u64)> = events
        .iter()
        .filter_map(|e| match e {
            Event::Message {
                t_s, from, text, ..
            } => Some((*from, t_s.to_bits(), text_hash(text))),
            _ => None,
        })
        .collect();
    sent.sort_unstable();
    let mut reported: Vec<(Sender, u32, u64)> = Vec::new();
    for d in deliveries {
        let key = (d.from, d.sent_at_bits, d.text_hash);
        let logged = sent.binary_search(&key).is_ok();
        if !logged && !reported.contains(&key) {
            reported.push(key);
            problems.push(Incomplete::UnloggedDelivery {
                from: d.from,
                to: d.to,
                sent_at_s: f32::from_bits(d.sent_at_bits),
            });
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::{Mission, MissionConfig, Mode};
    use crate::protocol::KeyMaker;
    use crate::scene::{Scene, Tier};

    fn short_mission() -> Mission {
        let config = MissionConfig {
            budget_s: 60.0,
            ..MissionConfig::default()
        };
        let scene = Scene::generate(Tier::Forest, 1).unwrap_or_else(|e| panic!("{e}"));
        Mission::new(scene, config, Mode::Lite, None).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn a_finished_mission_is_complete() {
        let mut m = short_mission();
        let (_, events) = m.run().unwrap_or_else(|e| panic!("{e}"));
        assert!(!m.deliveries().is_empty());
        assert_eq!(audit(&events, m.deliveries()), Vec::new());
        assert_eq!(audit_saved(&events, m.deliveries()), Vec::new());
    }

    /// An event that does not survive its JSON line (a NaN written as null) is caught, and
    /// the sends it hid show as unlogged deliveries.
    #[test]
    fn an_event_that_does_not_read_back_is_incomplete() {
        let mut m = short_mission();
        let (_, mut events) = m.run().unwrap_or_else(|e| panic!("{e}"));
        let k = events
            .iter()
            .position(|e| matches!(e, Event::Message { .. }))
            .unwrap_or_else(|| panic!("no message"));
        if let Event::Message { t_s, .. } = &mut events[k] {
            *t_s = f32::NAN;
        }
        let problems = audit_saved(&events, m.deliveries());
        assert!(
            matches!(problems.first(), Some(Incomplete::Unreadable { index, .. }) if *index == k)
        );
        assert!(problems
            .iter()
            .any(|p| matches!(p, Incomplete::UnloggedDelivery { .. })));
    }

    #[test]
    fn a_cut_log_or_an_unlogged_delivery_is_incomplete() {
        let mut m = short_mission();
        let mut events = Vec::new();
        for _ in 0..200 {
            m.step(&mut events).unwrap_or_else(|e| panic!("{e}"));
        }
        assert_eq!(audit(&events, m.deliveries()), vec![Incomplete::NoOutcome]);
        // A message the log never saw sent.
        let mut ugv = KeyMaker::from_seed(1, "elsewhere").signer(Sender::Ugv);
        let forged = ugv.seal("[POSITION] (1.0, 1.0) here".into(), 3.0);
        let mut deliveries = m.deliveries().to_vec();
        deliveries.push(Delivery::of(Sender::Uav, &forged));
        let problems = audit(&events, &deliveries);
        assert!(problems.iter().any(|p| matches!(
            p,
            Incomplete::UnloggedDelivery {
                from: Sender::Ugv,
                to: Sender::Uav,
                ..
            }
        )));
        // Losing one logged send makes its deliveries unlogged.
        let cut: Vec<Event> = events
            .iter()
            .filter(|e| {
                !matches!(
                    e,
                    Event::Message {
                        from: Sender::Uav,
                        ..
                    }
                )
            })
            .cloned()
            .collect();
        assert!(audit(&cut, m.deliveries()).len() > 1);
    }
}
