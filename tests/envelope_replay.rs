//! The inbox's replay window in a running mission: a captured envelope re-sent after the
//! window has moved past it is refused as stale, a repeat inside the window is a duplicate,
//! and what the channel merely reordered is all accepted.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};

use heroic_engine::mission::{Delivery, Event, Mission, MissionConfig, Mode};
use heroic_engine::protocol::{ChannelConfig, Envelope, Sender, Signer, REPLAY_WINDOW};
use heroic_engine::scene::{Scene, Tier};

fn lite(tier: Tier, seed: u64, channel: ChannelConfig) -> Mission {
    let config = MissionConfig {
        channel,
        ..MissionConfig::default()
    };
    Mission::new(
        Scene::generate(tier, seed).unwrap(),
        config,
        Mode::Lite,
        None,
    )
    .unwrap()
}

fn rejections(events: &[Event]) -> Vec<(Sender, String)> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Rejected { to, reason, .. } => Some((*to, reason.clone())),
            _ => None,
        })
        .collect()
}

/// The envelopes `from` put on the channel, in order: a copy of its signer taken at the
/// mission's start re-seals each message it logged (same text, time and sequence number;
/// ed25519 signatures are deterministic), which stands for an eavesdropper's recording.
fn recorded(events: &[Event], from: Sender, recorder: &mut Signer) -> Vec<Envelope> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Message {
                t_s, from: f, text, ..
            } if *f == from => Some(recorder.seal(text.clone(), *t_s)),
            _ => None,
        })
        .collect()
}

#[test]
fn a_captured_envelope_replayed_after_the_window_moved_on_is_refused() {
    // A seed whose mission runs long enough for the window to move on.
    let mut m = lite(Tier::Standard, 0, ChannelConfig::default());
    let mut recorder = m.leaked_signer(Sender::Uav);
    let mut events = Vec::new();
    let wanted = REPLAY_WINDOW as usize + 8;
    let sent_by_uav = |events: &[Event]| {
        events
            .iter()
            .filter(|e| {
                matches!(
                    e,
                    Event::Message {
                        from: Sender::Uav,
                        ..
                    }
                )
            })
            .count()
    };
    while sent_by_uav(&events) < wanted && !m.done() {
        m.step(&mut events).unwrap();
    }
    // Let the last of them arrive.
    for _ in 0..10 {
        m.step(&mut events).unwrap();
    }
    assert!(
        !m.done(),
        "the mission ended before the UAV sent {wanted} messages"
    );
    let captured = recorded(&events, Sender::Uav, &mut recorder);
    for (k, envelope) in captured.iter().enumerate() {
        assert_eq!(envelope.seq, k as u32);
        assert!(
            m.roster().verify(envelope),
            "#{k} is the UAV's own envelope"
        );
    }
    let newest = captured.last().unwrap().seq;
    assert_eq!(rejections(&events), []);

    // Re-sent to the UGV: the oldest has left the window, the newest is still in it.
    m.inject(captured[0].clone(), Sender::Ugv);
    m.inject(captured[captured.len() - 1].clone(), Sender::Ugv);
    for _ in 0..10 {
        m.step(&mut events).unwrap();
    }
    let mut got = rejections(&events);
    got.sort();
    assert_eq!(
        got,
        [
            (Sender::Ugv, format!("duplicate of UAV message #{newest}")),
            (
                Sender::Ugv,
                format!(
                    "replayed or stale UAV message #0: more than {REPLAY_WINDOW} behind #{newest}"
                )
            ),
        ]
    );
    // The mission goes on to its outcome.
    while !m.done() {
        m.step(&mut events).unwrap();
    }
    assert!(matches!(events.last(), Some(Event::Outcome { .. })));
}

#[test]
fn envelopes_the_channel_reorders_are_all_accepted_and_its_duplicates_are_not() {
    // Jitter of 8 s reorders messages sent seconds apart; some arrive twice.
    let channel = ChannelConfig {
        latency_s: 0.3,
        jitter_s: 8.0,
        duplicate_prob: 0.2,
        ..ChannelConfig::default()
    };
    let mut m = lite(Tier::Warehouse, 0, channel);
    let mut recorders = [Sender::Uav, Sender::Ugv].map(|s| m.leaked_signer(s));
    let (_, events) = m.run().unwrap();

    // Each robot envelope's sequence number, by what a delivery records of it.
    let mut seq_of = BTreeMap::new();
    for (from, recorder) in [Sender::Uav, Sender::Ugv].into_iter().zip(&mut recorders) {
        for envelope in recorded(&events, from, recorder) {
            let d = Delivery::of(Sender::Operator, &envelope);
            let key = (d.from, d.sent_at_bits, d.text_hash);
            assert!(seq_of.insert(key, envelope.seq).is_none(), "{key:?} twice");
        }
    }

    // What the channel handed each robot, in order.
    let mut inversions = 0;
    let mut expected = Vec::new();
    let mut seen = BTreeSet::new();
    let mut newest = BTreeMap::new();
    for d in m.deliveries().iter().filter(|d| d.to != Sender::Operator) {
        let seq = seq_of[&(d.from, d.sent_at_bits, d.text_hash)];
        if !seen.insert((d.to, d.from, seq)) {
            expected.push((d.to, format!("duplicate of {} message #{seq}", d.from)));
            continue;
        }
        let newest = newest.entry((d.to, d.from)).or_insert(seq);
        if seq < *newest {
            inversions += 1; // a later envelope of the same sender arrived first
        }
        *newest = seq.max(*newest);
    }
    assert!(inversions >= 5, "only {inversions} reordered deliveries");
    assert!(!expected.is_empty(), "the channel duplicated nothing");
    // Every reordered envelope was accepted; the only rejections are the duplicates, in
    // delivery order.
    assert_eq!(rejections(&events), expected);
    assert!(matches!(events.last(), Some(Event::Outcome { .. })));
}
