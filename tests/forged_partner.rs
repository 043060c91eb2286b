//! A robot taken over cannot speak for its partner: the UAV's own signing key, used to
//! forge the UGV's [CONVERGE] and [MISSION COMPLETE], gets both rejected and logged while
//! the mission goes on to its outcome; the same [CONVERGE] signed with the UGV's key is
//! accepted and acted on.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::Vec2;
use heroic_engine::mission::{Event, Mission, MissionConfig, Mode};
use heroic_engine::protocol::{Envelope, Sender, SignatureBytes, Signer};
use heroic_engine::scene::{Scene, Tier};

const TIER: Tier = Tier::Disaster;
const SEED: u64 = 2;

fn lite() -> Mission {
    Mission::new(
        Scene::generate(TIER, SEED).unwrap(),
        MissionConfig::default(),
        Mode::Lite,
        None,
    )
    .unwrap()
}

/// A site inside the search disk, away from both robots' start.
fn site_m(m: &Mission) -> Vec2 {
    let disk = &m.scene().search_disk;
    disk.centre_m + Vec2::new(0.6 * disk.radius_m, 0.0)
}

/// An envelope that claims to come from the UGV, with `seq`, sent now, signed by `key`
/// over exactly the fields the UGV would have signed.
fn claiming_ugv(key: &Signer, m: &Mission, seq: u32, text: String) -> Envelope {
    let mut envelope = Envelope {
        sender: Sender::Ugv,
        seq,
        sent_at_bits: m.t_s().to_bits(),
        text,
        signature: SignatureBytes([0; 64]),
    };
    envelope.signature = key.signature_over(&envelope);
    envelope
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

fn step(m: &mut Mission, n: usize, events: &mut Vec<Event>) {
    for _ in 0..n {
        m.step(events).unwrap();
    }
}

#[test]
fn the_uavs_key_cannot_forge_the_ugvs_converge_or_mission_complete() {
    let mut m = lite();
    let mut events = Vec::new();
    step(&mut m, 20, &mut events);
    let p = site_m(&m);
    // What a compromised UAV holds: its own signer, nothing else.
    let uav_key = m.leaked_signer(Sender::Uav);
    // Sequence numbers just ahead of the UGV's, as a forger would pick them (were they
    // accepted, the UGV's own next messages would be refused as duplicates).
    let ugv_next = m.leaked_signer(Sender::Ugv).next_seq();
    let forged = [
        claiming_ugv(
            &uav_key,
            &m,
            ugv_next,
            format!(
                "[CONVERGE] ({:.1}, {:.1}) verified victim, come now",
                p.x, p.y
            ),
        ),
        claiming_ugv(
            &uav_key,
            &m,
            ugv_next + 1,
            format!("[MISSION COMPLETE] ({:.1}, {:.1}) victim found", p.x, p.y),
        ),
    ];
    for envelope in &forged {
        // The signature is a real one, by the UAV, over the UGV's claim; it just is not
        // the UGV's.
        assert!(!m.roster().verify(envelope));
        // To the partner that would act on it, and to the UGV it pretends to be (not an
        // echo there: the signature is checked first).
        m.inject(envelope.clone(), Sender::Uav);
        m.inject(envelope.clone(), Sender::Ugv);
    }
    step(&mut m, 20, &mut events);
    let forged_reason = "forged or corrupted message claiming to be from UGV".to_string();
    let mut got = rejections(&events);
    got.sort();
    assert_eq!(
        got,
        [
            (Sender::Uav, forged_reason.clone()),
            (Sender::Uav, forged_reason.clone()),
            (Sender::Ugv, forged_reason.clone()),
            (Sender::Ugv, forged_reason.clone()),
        ]
    );
    // Neither reached the UAV's agent: it did not turn toward the forged site.
    let uav_goal = m.agents()[0].goal_m();
    assert!(
        uav_goal.is_none_or(|g| g.distance(p) > 5.0),
        "{uav_goal:?} near {p}"
    );
    // The mission goes on to an outcome, the UGV's real traffic still accepted (the
    // forgeries did not move its replay window), and no further rejection.
    while !m.done() {
        m.step(&mut events).unwrap();
    }
    assert!(matches!(events.last(), Some(Event::Outcome { .. })));
    assert_eq!(rejections(&events).len(), 4);
    let ugv_sent_after = events
        .iter()
        .filter(|e| matches!(e, Event::Message { from: Sender::Ugv, t_s, .. } if *t_s > 4.0))
        .count();
    assert!(ugv_sent_after > 0, "the UGV kept talking");
}

#[test]
fn the_same_converge_signed_by_the_ugv_is_accepted_and_acted_on() {
    let mut m = lite();
    let mut events = Vec::new();
    step(&mut m, 20, &mut events);
    let p = site_m(&m);
    let ugv_key = m.leaked_signer(Sender::Ugv);
    let seq = ugv_key.next_seq();
    let genuine = claiming_ugv(
        &ugv_key,
        &m,
        seq,
        format!(
            "[CONVERGE] ({:.1}, {:.1}) verified victim, come now",
            p.x, p.y
        ),
    );
    assert!(m.roster().verify(&genuine));
    m.inject(genuine, Sender::Uav);
    step(&mut m, 20, &mut events);
    assert_eq!(rejections(&events), []);
    let uav_goal = m.agents()[0].goal_m().expect("the UAV heads somewhere");
    assert!(uav_goal.distance(p) < 5.0, "{uav_goal} vs {p}");
}

/// The keys are not a function of anything a party knows: two missions on the same scene
/// get different rosters (fresh randomness), yet the same event log, since signatures
/// never enter it. Keys derived from the mission's inputs would let a robot that knows its
/// tier and seed sign as its partner.
#[test]
fn keys_are_fresh_and_the_log_does_not_depend_on_them() {
    let config = MissionConfig {
        budget_s: 120.0,
        ..MissionConfig::default()
    };
    let run = || {
        let scene = Scene::generate(TIER, SEED).unwrap();
        let mut m = Mission::new(scene, config.clone(), Mode::Lite, None).unwrap();
        let roster = m.roster().clone();
        let (_, events) = m.run().unwrap();
        (roster, heroic_engine::mission::log_hash(&events))
    };
    let (a, b) = (run(), run());
    assert_ne!(a.0, b.0, "fresh keys each mission");
    assert_eq!(a.1, b.1, "the same log");
}
