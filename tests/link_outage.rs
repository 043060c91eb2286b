//! A link outage: the robot that hears nothing notices its silent partner from the missed
//! [POSITION] heartbeats and acts on it (the UAV flies a relay leg to the UGV's last known
//! position), hears it again when the window ends, and the other robot stays controllable
//! by the operator throughout. With no fault the rule never fires.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::agent::AgentEvent;
use heroic_engine::mission::{audit_saved, Event, Mission, MissionConfig, Mode};
use heroic_engine::protocol::{ChannelConfig, Outage, Sender};
use heroic_engine::scene::{Scene, Tier};

fn mission(tier: Tier, seed: u64, channel: ChannelConfig) -> Mission {
    let config = MissionConfig {
        budget_s: 400.0,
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

fn decisions(events: &[Event], robot: Sender) -> Vec<(f32, AgentEvent)> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Agent {
                t_s,
                robot: r,
                decision,
            } if *r == robot => Some((*t_s, decision.clone())),
            _ => None,
        })
        .collect()
}

#[test]
fn the_uav_notices_a_silent_ugv_relays_and_hears_it_again() {
    let outage = Outage {
        robot: Sender::Uav,
        from_s: 30.0,
        to_s: 150.0,
    };
    let channel = ChannelConfig {
        outages: vec![outage],
        ..ChannelConfig::default()
    };
    // Standard seed 1: the UAV is sweeping when the outage begins.
    let mut m = mission(Tier::Standard, 1, channel);
    let mut events = Vec::new();
    let mut redirected = None;
    let mut relaying_seen = false;
    while !m.done() && m.t_s() < 250.0 {
        if (m.t_s() - 100.0).abs() < 0.05 {
            m.send_operator("go to 20, -20", &mut events);
        }
        m.step(&mut events).unwrap();
        let [uav, ugv] = m.agents();
        relaying_seen |= uav.link().relaying;
        if m.t_s() > 110.0 && redirected.is_none() {
            redirected = ugv.redirect_m();
        }
        if m.t_s() > 60.0 && m.t_s() < 150.0 {
            assert!(uav.link().silent, "t = {}", m.t_s());
            assert!(!ugv.link().silent, "the UGV still hears the UAV");
        }
    }
    let uav = decisions(&events, Sender::Uav);
    let lost = uav
        .iter()
        .find(|(_, d)| matches!(d, AgentEvent::LinkLost { .. }))
        .expect("the UAV notices the silence");
    assert!(
        lost.0 > 30.0 && lost.0 <= 30.0 + 20.0 + 8.5 + 1.0,
        "{lost:?}"
    );
    assert!(uav
        .iter()
        .any(|(_, d)| matches!(d, AgentEvent::RelayLeg { .. })));
    assert!(relaying_seen);
    let back = uav
        .iter()
        .find(|(_, d)| matches!(d, AgentEvent::LinkRestored { .. }))
        .expect("heard again after the window");
    assert!(back.0 >= 150.0 && back.0 < 160.0, "{back:?}");
    // The operator's redirect during the outage reached the UGV (the UAV heard nothing);
    // it takes it once its investigation then is done.
    let p = redirected.expect("the UGV took the operator's redirect");
    assert!((p.x - 20.0).abs() < 1.0 && (p.y + 20.0).abs() < 1.0, "{p}");
}

#[test]
fn without_faults_no_robot_ever_falls_silent() {
    for (tier, seed) in [(Tier::Disaster, 2), (Tier::Forest, 4), (Tier::Farm, 1)] {
        let mut m = mission(tier, seed, ChannelConfig::default());
        let (_, events) = m.run().unwrap();
        let silent = events.iter().any(|e| {
            matches!(
                e,
                Event::Agent {
                    decision: AgentEvent::LinkLost { .. },
                    ..
                }
            )
        });
        assert!(!silent, "{tier} seed {seed}");
    }
}

#[test]
fn half_the_deliveries_lost_still_ends_every_mission_with_a_complete_log() {
    let channel = ChannelConfig {
        drop_prob: 0.5,
        latency_s: 2.0,
        duplicate_prob: 0.2,
        reorder_prob: 0.3,
        ..ChannelConfig::default()
    };
    for seed in 0..3 {
        let mut m = mission(Tier::Disaster, seed, channel.clone());
        let (outcome, events) = m.run().unwrap();
        assert!(outcome.ended_s > 0.0);
        assert!(m.deliveries_lost() > 0, "the faults were in force");
        assert_eq!(
            audit_saved(&events, m.deliveries()),
            Vec::new(),
            "seed {seed}"
        );
    }
}
