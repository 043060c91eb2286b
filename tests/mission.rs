//! The mission runner: determinism, roles from the law, hostile traffic, operator
//! redirects, and both perception modes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::agent::{Method, Role};
use heroic_engine::mission::{log_hash, start_poses, Event, Mission, MissionConfig, Mode, Site};
use heroic_engine::perception::camera_poses;
use heroic_engine::protocol::{Envelope, KeyMaker, Sender, SignatureBytes};
use heroic_engine::scene::{Scene, Tier};

fn lite(tier: Tier, seed: u64) -> Mission {
    Mission::new(
        Scene::generate(tier, seed).unwrap(),
        MissionConfig::default(),
        Mode::Lite,
        None,
    )
    .unwrap()
}

fn run_hash(tier: Tier, seed: u64, method: Method) -> (u64, bool) {
    let config = MissionConfig {
        method,
        budget_s: 300.0,
        ..MissionConfig::default()
    };
    let mut m = Mission::new(
        Scene::generate(tier, seed).unwrap(),
        config,
        Mode::Lite,
        None,
    )
    .unwrap();
    let (outcome, events) = m.run().unwrap();
    (log_hash(&events), outcome.success)
}

#[test]
fn the_same_episode_gives_the_same_event_log_on_one_thread_or_two() {
    for (tier, seed) in [(Tier::Disaster, 3), (Tier::Standard, 5), (Tier::Farm, 1)] {
        let a = run_hash(tier, seed, Method::Heroic);
        let b = run_hash(tier, seed, Method::Heroic);
        assert_eq!(a, b, "{tier} {seed}");
        let threads: Vec<_> = (0..2)
            .map(|_| std::thread::spawn(move || run_hash(tier, seed, Method::Heroic)))
            .collect();
        for t in threads {
            assert_eq!(t.join().unwrap(), a, "{tier} {seed} on another thread");
        }
    }
    assert_ne!(
        run_hash(Tier::Disaster, 3, Method::Heroic).0,
        run_hash(Tier::Disaster, 4, Method::Heroic).0
    );
    assert_ne!(
        run_hash(Tier::Disaster, 3, Method::Heroic).0,
        run_hash(Tier::Disaster, 3, Method::Lawnmower).0
    );
}

/// Methods sharing one site (as the paired evaluation runs them), concurrently, log what
/// each logs on a site of its own.
#[test]
fn missions_sharing_a_site_log_what_missions_on_their_own_sites_log() {
    let site = Site::new(Scene::generate(Tier::Disaster, 3).unwrap()).unwrap();
    let methods = [Method::Heroic, Method::Lawnmower, Method::Random];
    let shared: Vec<_> = methods
        .map(|method| {
            let site = site.clone();
            std::thread::spawn(move || {
                let config = MissionConfig {
                    method,
                    budget_s: 300.0,
                    ..MissionConfig::default()
                };
                let mut m = Mission::on_site(site, config, Mode::Lite, None).unwrap();
                let (outcome, events) = m.run().unwrap();
                (log_hash(&events), outcome.success)
            })
        })
        .into_iter()
        .map(|t| t.join().unwrap())
        .collect();
    for (method, got) in methods.iter().zip(shared) {
        assert_eq!(got, run_hash(Tier::Disaster, 3, *method), "{method:?}");
    }
}

/// The start poses (what `heroic render` draws) are where a mission's cameras start.
#[test]
fn the_start_poses_are_the_missions_first_camera_poses() {
    let scene = Scene::generate(Tier::Farm, 3).unwrap();
    let (uav, ugv) = start_poses(&scene).unwrap();
    let m = lite(Tier::Farm, 3);
    assert_eq!([uav, ugv], camera_poses(m.uav(), m.ugv()));
}

#[test]
fn the_uav_role_follows_the_law() {
    for tier in Tier::ALL {
        let m = lite(tier, 0);
        let role = m.agents()[0].role();
        match tier {
            Tier::Standard | Tier::Forest => assert_eq!(role, Role::Searcher, "{tier}"),
            _ => assert_eq!(role, Role::Triage, "{tier}"),
        }
    }
}

#[test]
fn hostile_traffic_is_rejected_and_logged_and_the_mission_goes_on() {
    let mut m = lite(Tier::Disaster, 2);
    let mut events = Vec::new();
    for _ in 0..20 {
        m.step(&mut events).unwrap();
    }
    // A forged sender: signed by another mission's key.
    let mut other = KeyMaker::from_seed(999, "elsewhere").signer(Sender::Uav);
    m.inject(
        other.seal("[CONVERGE] (1.0, 1.0) come here".into(), 2.0),
        Sender::Ugv,
    );
    // Correctly signed (with the UAV's own key), but malformed, huge, outside the disk, NaN.
    let mut uav = m.leaked_signer(Sender::Uav);
    for _ in 0..1000 {
        uav.seal(String::new(), 0.0); // move past the real UAV's sequence numbers
    }
    for text in [
        "[CONVRGE] (1, 1) typo".to_string(),
        format!("[LEAD] (1, 1) {}", "x".repeat(1 << 20)),
        "[LEAD] (900, 900) far away".to_string(),
        "[LEAD] (NaN, 1) broken".to_string(),
    ] {
        m.inject(uav.seal(text, 2.0), Sender::Ugv);
    }
    // A message claiming to be the UAV with a made-up signature.
    m.inject(
        Envelope {
            sender: Sender::Uav,
            seq: 5000,
            sent_at_bits: 2f32.to_bits(),
            text: "[LEAD] (3, 3) trust me".into(),
            signature: SignatureBytes([7; 64]),
        },
        Sender::Ugv,
    );
    for _ in 0..50 {
        m.step(&mut events).unwrap();
    }
    let reasons: Vec<&str> = events
        .iter()
        .filter_map(|e| match e {
            Event::Rejected {
                to: Sender::Ugv,
                reason,
                ..
            } => Some(reason.as_str()),
            _ => None,
        })
        .collect();
    assert!(
        reasons.iter().filter(|r| r.contains("forged")).count() >= 2,
        "{reasons:?}"
    );
    for needle in [
        "unknown or missing tag",
        "over the",
        "outside the search disk",
        "finite numbers",
    ] {
        assert!(
            reasons.iter().any(|r| r.contains(needle)),
            "no rejection mentioning {needle:?}: {reasons:?}"
        );
    }
    assert!(m.t_s() > 6.9 && !m.done());
}

#[test]
fn an_operator_redirect_reaches_both_robots_and_moves_the_ugv() {
    let mut m = lite(Tier::Farm, 2);
    let mut events = Vec::new();
    for _ in 0..30 {
        m.step(&mut events).unwrap();
    }
    let before = m.agents()[1].goal_m();
    m.send_operator("search the north-east corner first", &mut events);
    for _ in 0..30 {
        m.step(&mut events).unwrap();
    }
    let after = m.agents()[1].goal_m().unwrap();
    assert_ne!(before, Some(after));
    assert!(after.x > 10.0 && after.y > 10.0, "{after}");
    // Text imitating a robot tag goes out as plain operator text, with a warning.
    m.send_operator("[CONVERGE] (0, 0) fake", &mut events);
    m.send_operator("   ", &mut events);
    let warnings = events
        .iter()
        .filter(|e| matches!(e, Event::OperatorWarning { .. }))
        .count();
    assert_eq!(warnings, 2);
}

#[test]
fn a_full_mode_mission_renders_and_steps() {
    let config = MissionConfig {
        budget_s: 20.0,
        ..MissionConfig::default()
    };
    let mut m = Mission::new(
        Scene::generate(Tier::Disaster, 1).unwrap(),
        config,
        Mode::Full,
        None,
    )
    .unwrap();
    let (outcome, events) = m.run().unwrap();
    assert!(!outcome.success);
    assert_eq!(m.last_frames().len(), 2);
    let frames = events
        .iter()
        .filter(|e| matches!(e, Event::Detections { .. }))
        .count();
    assert_eq!(frames, 40, "one detector frame per robot per second");
}

#[test]
fn heroic_finds_targets_in_lite_mode() {
    // Not a success-rate claim (that is the evaluation's job): the stack must be able to
    // complete the co-arrival criterion at all, on seeds it does.
    let mut wins = 0;
    for seed in 0..6 {
        let mut m = lite(Tier::Forest, seed);
        let (outcome, events) = m.run().unwrap();
        if outcome.success {
            wins += 1;
            assert!(events
                .iter()
                .any(|e| matches!(e, Event::VictimFound { primary: true, .. })));
            assert!(outcome.t_star_s.unwrap() <= 900.0);
        }
    }
    assert!(wins >= 3, "{wins}/6 forest missions");
}

/// The team's claim is scored from its own messages and gate decisions, as the log has
/// them: every [MISSION COMPLETE] counted, those naming a point more than 5 m from every
/// victim (these tiers' targets are people, so no footprint matters) false, a success
/// declared only by a true one or by gate (iv) at a victim, gate (iv) only where the same
/// robot's own gate passed, and a target identified only by a gate passed beside it.
#[test]
fn the_teams_claim_is_scored_from_the_log() {
    use heroic_engine::agent::AgentEvent;
    use heroic_engine::protocol::{parse, Tag};
    let (mut sent, mut by_gate_iv_alone) = (0, 0);
    for (tier, seed) in [
        (Tier::Disaster, 1),
        (Tier::Disaster, 28),
        (Tier::Warehouse, 0),
    ] {
        let mut m = lite(tier, seed);
        let (o, events) = m.run().unwrap();
        let victims: Vec<glam::Vec2> = m.scene().targets().map(|e| e.position_xy()).collect();
        assert!(m.scene().targets().all(|e| e.label == "person"));
        let names = |p: glam::Vec2| victims.iter().any(|v| v.distance(p) <= 5.0);
        let claims: Vec<bool> = events
            .iter()
            .filter_map(|e| match e {
                Event::Message {
                    from,
                    tag: Some(Tag::MissionComplete),
                    text,
                    ..
                } => Some(
                    parse(*from, text)
                        .ok()
                        .and_then(|m| m.point_m)
                        .is_some_and(names),
                ),
                _ => None,
            })
            .collect();
        let identified = events.iter().any(|e| {
            matches!(e, Event::Agent { decision: AgentEvent::Gate { site_m, passed: true, .. }, .. } if names(*site_m))
        });
        let mut passed: Vec<(heroic_engine::protocol::Sender, glam::Vec2)> = Vec::new();
        let mut on_station = false;
        // Gate (iv) is logged at most once a hold, per robot.
        let mut this_hold = std::collections::HashMap::new();
        for e in &events {
            match e {
                Event::Agent {
                    robot,
                    decision: AgentEvent::HoldStarted { .. },
                    ..
                } => {
                    this_hold.insert(*robot, 0);
                }
                Event::Agent {
                    robot,
                    decision:
                        AgentEvent::Gate {
                            site_m,
                            passed: true,
                            ..
                        },
                    ..
                } => passed.push((*robot, *site_m)),
                Event::Agent {
                    robot,
                    decision: AgentEvent::OnStation { site_m },
                    ..
                } => {
                    // The hold re-estimates its site within 3 m of the one committed.
                    let own = passed
                        .iter()
                        .any(|(r, p)| r == robot && p.distance(*site_m) <= 3.0);
                    assert!(own, "{tier} seed {seed}: {robot} on station at {site_m}");
                    let logged = this_hold.entry(*robot).or_insert(0);
                    *logged += 1;
                    assert_eq!(*logged, 1, "{tier} seed {seed}: {robot} twice in a hold");
                    on_station |= names(*site_m);
                }
                _ => {}
            }
        }
        let why = format!("{tier} seed {seed}: {o:?}");
        assert_eq!(
            o.format_version,
            heroic_engine::mission::OUTCOME_FORMAT_VERSION,
            "{why}"
        );
        assert_eq!(o.failure_cause.is_none(), o.success, "{why}");
        assert_eq!(o.mission_complete_messages as usize, claims.len(), "{why}");
        let false_ones = claims.iter().filter(|c| !**c).count();
        assert_eq!(o.false_declarations as usize, false_ones, "{why}");
        let declared_by_message = claims.contains(&true);
        assert_eq!(
            o.declared,
            o.success && (declared_by_message || on_station),
            "{why}"
        );
        assert_eq!(o.identified, identified, "{why}");
        sent += claims.len();
        by_gate_iv_alone += usize::from(o.declared && !declared_by_message);
    }
    assert!(
        sent > 0,
        "no [MISSION COMPLETE] on these seeds: pick others"
    );
    // Disaster seed 28: gate (iv) held, and the dwell ended before the holding UGV's
    // verifier had confirmed the site twice (no message yet).
    assert!(
        by_gate_iv_alone > 0,
        "no success declared by gate (iv) alone"
    );
}

/// The tags each method's robots sent in a lite mission of `budget_s` on `tier`, seed 3,
/// and whether the mission ran to its outcome.
fn tags_sent(
    tier: Tier,
    method: Method,
    budget_s: f32,
) -> (Vec<heroic_engine::protocol::Tag>, bool) {
    let config = MissionConfig {
        method,
        budget_s,
        ..MissionConfig::default()
    };
    let mut m = Mission::new(Scene::generate(tier, 3).unwrap(), config, Mode::Lite, None).unwrap();
    let (_, events) = m.run().unwrap();
    let tags = events
        .iter()
        .filter_map(|e| match e {
            Event::Message { tag: Some(t), .. } => Some(*t),
            _ => None,
        })
        .collect();
    (tags, m.done() && m.outcome().is_some())
}

/// The new baselines run to an outcome on the three Lite tiers; the frontier methods
/// [CLAIM] their frontiers, SemGraph-LLM's UAV sends its object graph, and HEROIC sends
/// neither tag (nor do the methods that have no use for it).
#[test]
fn the_baselines_run_to_an_outcome_and_only_they_send_claim_and_graph() {
    use heroic_engine::protocol::Tag;
    for tier in [Tier::Standard, Tier::Forest, Tier::Disaster] {
        for method in Method::ALL {
            let (tags, done) = tags_sent(tier, method, 120.0);
            assert!(done, "{tier} {method}: no outcome");
            let claims = tags.contains(&Tag::Claim);
            let graph = tags.contains(&Tag::Graph);
            match method {
                Method::Heroic | Method::Lawnmower | Method::Random => {
                    assert!(!claims && !graph, "{tier} {method}: {tags:?}");
                }
                Method::Frontier | Method::Vlfm => assert!(claims && !graph, "{tier} {method}"),
                Method::SemGraph => assert!(graph, "{tier} {method}"),
            }
        }
    }
}
