//! HEROIC's four ablations (paper, Sec. "Comparison Methods") and the common random
//! numbers that pair them: an ablation that changes nothing changes no event, and each
//! ablation takes out what it names.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::agent::{Ablation, Ablations, AgentEvent, Method, Role};
use heroic_engine::mission::{log_hash, Event, Mission, MissionConfig, Mode, Site};
use heroic_engine::scene::{Scene, Tier};

/// The event log of `tier` and `seed` run with `method` and `ablations`.
fn run(tier: Tier, seed: u64, method: Method, ablations: Ablations) -> (Mission, Vec<Event>) {
    let site = Site::new(Scene::generate(tier, seed).unwrap()).unwrap();
    let config = MissionConfig {
        method,
        ablations,
        ..MissionConfig::default()
    };
    let mut m = Mission::on_site(site, config, Mode::Lite, None).unwrap();
    let (_, events) = m.run().unwrap();
    (m, events)
}

/// Where the UAV can see the person (standard tier) the role switch never fires: without
/// it the mission is the same mission, event for event (the paper's 0:0). Only common
/// random numbers make that exact: every stream is keyed by the tier and seed alone.
#[test]
fn an_inert_ablation_changes_no_event() {
    for seed in [0, 3] {
        let (m, full) = run(Tier::Standard, seed, Method::Heroic, Ablations::NONE);
        assert!(
            !m.agents()[0].law().blind,
            "seed {seed}: pick a seeing brief"
        );
        let no_switch = Ablations::one(Ablation::NoAirRoleSwitch);
        let (_, ablated) = run(Tier::Standard, seed, Method::Heroic, no_switch);
        assert_eq!(log_hash(&full), log_hash(&ablated), "seed {seed}");
    }
}

/// Where the UAV is blind (disaster) the ablation keeps it a searcher, and the missions
/// differ.
#[test]
fn without_the_role_switch_a_blind_uav_searches() {
    let (m, full) = run(Tier::Disaster, 1, Method::Heroic, Ablations::NONE);
    assert!(m.agents()[0].law().blind);
    assert_ne!(m.agents()[0].role(), Role::Searcher);
    let no_switch = Ablations::one(Ablation::NoAirRoleSwitch);
    let (m, ablated) = run(Tier::Disaster, 1, Method::Heroic, no_switch);
    assert_eq!(m.agents()[0].role(), Role::Searcher);
    assert_ne!(log_hash(&full), log_hash(&ablated));
}

/// Without the commit gate every gate pass is the ablated one, on arrival alone.
#[test]
fn without_the_commit_gate_arrival_alone_commits() {
    let (_, events) = run(
        Tier::Standard,
        1,
        Method::Heroic,
        Ablations::one(Ablation::NoCommitGate),
    );
    let reasons: Vec<&str> = events
        .iter()
        .filter_map(|e| match e {
            Event::Agent {
                decision:
                    AgentEvent::Gate {
                        passed: true,
                        reason,
                        ..
                    },
                ..
            } => Some(reason.as_str()),
            _ => None,
        })
        .collect();
    assert!(!reasons.is_empty());
    assert!(reasons.iter().all(|r| r.contains("ablated")), "{reasons:?}");
}

/// Without scale-aware altitude the UAV flies at R_max, clamped to the flight band: higher
/// than a* wherever R_max is below the band's top (a person, a bench: R_max 13.8 m), the
/// same where both clamp to 25 m (a church's R_max is 122 m).
#[test]
fn without_scale_altitude_the_uav_flies_at_the_range_limit() {
    let config = |ablations| MissionConfig {
        ablations,
        ..MissionConfig::default()
    };
    let at_r_max = Ablations::one(Ablation::NoScaleAltitude);
    let mut small_targets = 0;
    for seed in 0..12 {
        let site = Site::new(Scene::generate(Tier::Standard, seed).unwrap()).unwrap();
        let paper =
            Mission::on_site(site.clone(), config(Ablations::NONE), Mode::Lite, None).unwrap();
        let ablated = Mission::on_site(site, config(at_r_max), Mode::Lite, None).unwrap();
        let (a, b) = (paper.agents()[0].law(), ablated.agents()[0].law());
        assert_eq!(
            b.altitude_m,
            b.r_max_m.clamp(6.0, 25.0).max(b.lowest_safe_altitude_m)
        );
        let climbed_m = ablated.uav().position_m.z - paper.uav().position_m.z;
        assert!(
            (climbed_m - (b.altitude_m - a.altitude_m)).abs() < 1e-3,
            "{climbed_m}"
        );
        if a.r_max_m < 25.0 {
            small_targets += 1;
            assert!(
                b.altitude_m > a.altitude_m + 1.0,
                "seed {seed}: {} vs {}",
                b.altitude_m,
                a.altitude_m
            );
        } else {
            assert_eq!(
                b.altitude_m, a.altitude_m,
                "seed {seed}: both clamp to the band"
            );
        }
    }
    assert!(
        small_targets > 0,
        "no person or bench on these seeds: pick others"
    );
}

/// Ablations are HEROIC's: a baseline with one is refused, with a message naming why.
#[test]
fn a_baseline_with_an_ablation_is_refused() {
    let site = Site::new(Scene::generate(Tier::Standard, 0).unwrap()).unwrap();
    let config = MissionConfig {
        method: Method::Random,
        ablations: Ablations::one(Ablation::NoRayBelief),
        ..MissionConfig::default()
    };
    let Err(e) = Mission::on_site(site, config, Mode::Lite, None) else {
        panic!("a random baseline ran with an ablation");
    };
    assert!(e.to_string().contains("heroic only"), "{e}");
}

/// The baselines get no turn loop (paper, Sec. "Comparison Methods"): the planner never
/// runs for them, so an operator's redirect that moves HEROIC's UGV leaves a baseline's
/// where its own chooser sends it.
#[test]
fn a_baseline_has_no_turn_loop() {
    let redirected = |method: Method| {
        let site = Site::new(Scene::generate(Tier::Farm, 2).unwrap()).unwrap();
        let config = MissionConfig {
            method,
            ..MissionConfig::default()
        };
        let mut m = Mission::on_site(site, config, Mode::Lite, None).unwrap();
        let mut events = Vec::new();
        for _ in 0..30 {
            m.step(&mut events).unwrap();
        }
        m.send_operator("search the north-east corner first", &mut events);
        for _ in 0..30 {
            m.step(&mut events).unwrap();
        }
        let planner_calls = events
            .iter()
            .filter(|e| {
                matches!(
                    e,
                    Event::Agent {
                        decision: AgentEvent::PlannerTool { .. },
                        ..
                    }
                )
            })
            .count();
        let goal = m.agents()[1].goal_m();
        (
            planner_calls,
            goal.is_some_and(|g| g.x > 10.0 && g.y > 10.0),
        )
    };
    let (heroic_calls, heroic_went) = redirected(Method::Heroic);
    assert!(heroic_calls > 0 && heroic_went);
    for method in [
        Method::Lawnmower,
        Method::Frontier,
        Method::Vlfm,
        Method::SemGraph,
    ] {
        let (calls, went) = redirected(method);
        assert_eq!(calls, 0, "{method}");
        assert!(!went, "{method} followed the operator's words");
    }
}
