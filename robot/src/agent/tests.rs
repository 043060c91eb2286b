//! The agent's behaviour through its public tick: roles, heartbeats, leads, redirects,
//! the sweep's patience and the wedge escape.

use glam::Vec3;

use super::*;
use crate::protocol::{Message, Tag};

/// A HEROIC setup on a 40 m disk round the origin, for `brief`.
pub(super) fn setup(robot: Sender, brief: &str) -> AgentSetup {
    let (brief, law) = ScaleLaw::from_text(brief).unwrap();
    AgentSetup {
        robot,
        brief,
        law,
        disk_centre_m: Vec2::ZERO,
        disk_radius_m: 40.0,
        method: Method::Heroic,
        seed: 1,
        ablations: Default::default(),
        cue_prior: None,
    }
}

/// A HEROIC agent on a 40 m disk round the origin, for `brief`.
pub(super) fn agent(robot: Sender, brief: &str) -> Agent {
    Agent::new(setup(robot, brief))
}

/// One tick of `agent` at time `t` and position `p` with `messages` delivered.
pub(super) fn tick_at(agent: &mut Agent, t: f32, p: Vec3, messages: &[Message]) -> Act {
    agent.tick(&Tick {
        t_s: t,
        state: RobotState {
            position_m: p,
            heading_rad: 0.0,
        },
        observation: None,
        messages,
        partner_heard: false,
        stalled: false,
        verdict: None,
    })
}

#[test]
fn roles_follow_the_blind_bit() {
    assert_eq!(
        agent(Sender::Uav, "Find the church.").role(),
        Role::Searcher
    );
    assert_eq!(
        agent(
            Sender::Uav,
            "Find the person trapped in the collapsed house."
        )
        .role(),
        Role::Triage
    );
    assert_eq!(agent(Sender::Ugv, "Find the church.").role(), Role::Ground);
}

/// Only a robot that may plan a ground route keeps a height map: the UGV and a blind
/// UAV (the route guide). A searcher UAV stays a searcher whatever it is told (a
/// [HELP], empty sweeps that lower nu), so its map would never be read.
#[test]
fn only_route_planners_keep_a_height_map() {
    let blind = agent(
        Sender::Uav,
        "Find the person trapped in the collapsed house.",
    );
    assert!(blind.belief.keeps_height_map);
    assert!(
        agent(Sender::Ugv, "Find the church.")
            .belief
            .keeps_height_map
    );
    let mut searcher = agent(Sender::Uav, "Find the church.");
    assert!(!searcher.belief.keeps_height_map);
    let help = Message::new(Sender::Ugv, Tag::Help, Some(Vec2::new(5.0, 5.0)), "stuck");
    for t in 0..3000 {
        let heard = if t % 50 == 0 {
            vec![help.clone()]
        } else {
            Vec::new()
        };
        let p = Vec3::new((t % 80) as f32 - 40.0, ((t / 80) % 80) as f32 - 40.0, 20.0);
        tick_at(&mut searcher, t as f32, p, &heard);
        assert_eq!(searcher.role(), Role::Searcher, "t = {t}");
    }
    assert!(!searcher.belief.keeps_height_map);
}

#[test]
fn heartbeats_every_eight_seconds() {
    let mut a = agent(Sender::Ugv, "Find the church.");
    let beats: usize = (0..40)
        .map(|t| {
            tick_at(&mut a, t as f32, Vec3::ZERO, &[])
                .outbox
                .iter()
                .filter(|m| m.tag == Some(Tag::Position))
                .count()
        })
        .sum();
    assert_eq!(beats, 5);
}

#[test]
fn a_partner_converge_pre_empts_the_sweep() {
    let mut a = agent(Sender::Ugv, "Find the church.");
    tick_at(&mut a, 0.0, Vec3::ZERO, &[]);
    let msg = Message::new(
        Sender::Uav,
        Tag::Converge,
        Some(Vec2::new(20.0, 5.0)),
        "verified church, holding",
    );
    let act = tick_at(&mut a, 1.0, Vec3::ZERO, &[msg]);
    assert_eq!(a.state_name(), "investigate");
    assert!(
        act.command
            .target_m
            .truncate()
            .distance(Vec2::new(20.0, 5.0))
            < 3.0
    );
}

#[test]
fn an_operator_redirect_changes_the_next_goal() {
    let mut a = agent(Sender::Ugv, "Find the church.");
    tick_at(&mut a, 0.0, Vec3::ZERO, &[]);
    let before = a.goal_m();
    let msg = Message {
        tag: None,
        ..Message::new(
            Sender::Operator,
            Tag::Lead,
            None,
            "search the north-east corner first",
        )
    };
    let act = tick_at(&mut a, 1.0, Vec3::ZERO, &[msg]);
    let after = a.goal_m().unwrap();
    assert_ne!(before, Some(after));
    assert!(after.x > 15.0 && after.y > 15.0, "{after}");
    assert!(act
        .events
        .iter()
        .any(|e| matches!(e, AgentEvent::PlannerTool { .. })));
}

#[test]
fn a_sweep_point_never_neared_is_given_up() {
    // A UGV held at a wall (its position never changes) gives up its sweep point after
    // the patience, once, and makes for another; a UGV still closing in does not.
    let mut a = agent(Sender::Ugv, "Find the person.");
    let here = Vec3::new(-30.0, -30.0, 0.0);
    tick_at(&mut a, 0.0, here, &[]);
    let first = a.goal_m();
    assert!(first.is_some());
    let mut abandoned = Vec::new();
    for k in 1..=40 {
        let act = tick_at(&mut a, k as f32, here, &[]);
        for e in &act.events {
            if let AgentEvent::SweepPointAbandoned { point_m } = e {
                abandoned.push((k, *point_m));
            }
        }
    }
    assert_eq!(abandoned.len(), 1, "{abandoned:?}");
    let (when, point) = abandoned[0];
    assert_eq!(Some(point), first);
    assert!((SWEEP_PATIENCE_S as i32..=SWEEP_PATIENCE_S as i32 + 1).contains(&when));
    assert_ne!(a.goal_m(), first);

    let mut b = agent(Sender::Ugv, "Find the person.");
    tick_at(&mut b, 0.0, here, &[]);
    let goal = b.goal_m().unwrap_or_default();
    for k in 1..=40 {
        // A metre closer every few seconds: slow progress is progress.
        let p = here
            .truncate()
            .lerp(goal, (k / 3) as f32 * 1.2 / here.truncate().distance(goal));
        let act = tick_at(&mut b, k as f32, p.extend(0.0), &[]);
        assert!(!act
            .events
            .iter()
            .any(|e| matches!(e, AgentEvent::SweepPointAbandoned { .. })));
    }
}

#[test]
fn a_wedged_ugv_retraces_its_trail() {
    // Ten metres east along y = -20, then held at a wall for a minute while its sweep
    // goal lies elsewhere: once the wedge window has passed it makes back along the
    // way it came, to a crumb six metres off.
    let mut a = agent(Sender::Ugv, "Find the person.");
    let mut t = 0.0;
    for k in 0..=10 {
        tick_at(&mut a, t, Vec3::new(-30.0 + k as f32, -20.0, 0.0), &[]);
        t += 1.0;
    }
    let wall = Vec3::new(-20.0, -20.0, 0.0);
    let mut escape = None;
    for _ in 0..60 {
        let act = tick_at(&mut a, t, wall, &[]);
        for e in &act.events {
            if let AgentEvent::WedgeEscape { from_m, to_m } = e {
                escape = Some((t, *from_m, *to_m, act.command.target_m.truncate()));
            }
        }
        if escape.is_some() {
            break;
        }
        t += 1.0;
    }
    let Some((when, from, to, target)) = escape else {
        panic!("no escape");
    };
    // (The last two metres of the approach count as time at the wall.)
    assert!(when >= 10.0 + WEDGE_WINDOW_S - 3.0, "escaped at {when} s");
    assert_eq!(from, wall.truncate());
    assert!(
        to.distance(from) >= 6.0 && (to.y + 20.0).abs() < 1e-4,
        "{to}"
    );
    // The first crumb back toward it, on the trail.
    assert!(
        target.x < wall.x && (target.y + 20.0).abs() < 1e-4,
        "{target}"
    );
    // Held fast: the escape runs out without moving it, and it stands still a while.
    let mut trapped = None;
    for _ in 0..40 {
        t += 1.0;
        let act = tick_at(&mut a, t, wall, &[]);
        if act
            .events
            .iter()
            .any(|e| matches!(e, AgentEvent::Trapped { .. }))
        {
            trapped = Some(t);
            break;
        }
    }
    let Some(since) = trapped else {
        panic!("never trapped");
    };
    assert!(
        since >= when + 29.0,
        "trapped at {since} s, escape at {when} s"
    );
    for _ in 0..10 {
        t += 1.0;
        let act = tick_at(&mut a, t, wall, &[]);
        assert_eq!(act.command.target_m.truncate(), wall.truncate());
    }
}

/// A partner's [CONVERGE] the UGV cannot reach is given up after
/// [`tuning::CONVERGE_TIMEOUT_S`] (regression: the approach had no timeout), and a
/// [NOT FOUND] for the site cancels the approach (regression: it did not).
#[test]
fn a_converge_times_out_and_a_not_found_cancels_it() {
    let site = Vec2::new(30.0, 0.0);
    let converge = Message::new(Sender::Uav, Tag::Converge, Some(site), "verified");
    let stuck = Vec3::new(-20.0, 0.0, 0.0);
    let mut ugv = agent(Sender::Ugv, "Find the person in the open field.");
    tick_at(&mut ugv, 1.0, stuck, std::slice::from_ref(&converge));
    assert_eq!(ugv.goal_m(), Some(site));
    let mut gave_up_s = None;
    for t in 2..400 {
        let act = tick_at(&mut ugv, t as f32, stuck, &[]);
        if act.outbox.iter().any(|m| m.tag == Some(Tag::Unreached)) {
            gave_up_s = Some(t as f32);
            break;
        }
    }
    let gave_up_s = gave_up_s.expect("the approach never timed out");
    assert!(gave_up_s > tuning::CONVERGE_TIMEOUT_S, "{gave_up_s}");

    let mut ugv = agent(Sender::Ugv, "Find the person in the open field.");
    tick_at(&mut ugv, 1.0, stuck, std::slice::from_ref(&converge));
    let not_found = Message::new(Sender::Uav, Tag::NotFound, Some(site), "released");
    tick_at(&mut ugv, 2.0, stuck, std::slice::from_ref(&not_found));
    assert_eq!(ugv.state_name(), "sweep");
    assert_ne!(ugv.goal_m(), Some(site));
}

/// The UGV's value-ordered sweep is spaced at the law's s, below the old 6 m floor where
/// the law says so (a person half visible: s = 5.2 m).
#[test]
fn the_ground_sweep_is_spaced_at_s() {
    let setup = setup(
        Sender::Ugv,
        "Find the person trapped in the collapsed house.",
    );
    let s = setup.law.sweep_spacing_m;
    assert!(s < 6.0, "{s}");
    let points = reflex::sweep_points::sweep_points(setup.disk_centre_m, setup.disk_radius_m, s);
    let nearest = points[1..]
        .iter()
        .map(|p| p.distance(points[0]))
        .fold(f32::INFINITY, f32::min);
    assert!(
        (nearest - s).abs() < 0.3,
        "neighbours {nearest} m apart, s = {s}"
    );
    let sweeper = reflex::sweep::Sweeper::new(&setup, Role::Ground);
    assert_eq!(sweeper.point_count(), points.len());
}

/// `method`'s agent on a 40 m disk round the origin, for `brief`.
fn agent_of(method: Method, robot: Sender, brief: &str) -> Agent {
    Agent::new(AgentSetup {
        method,
        ..setup(robot, brief)
    })
}

/// Marks the belief's cells within `half_m` of the origin (a square) observed.
fn observe_square(a: &mut Agent, half_m: f32) {
    let g = &mut a.belief.grid;
    for k in 0..g.side() * g.side() {
        if g.inside()[k] && g.cell_centre(k).abs().max_element() < half_m {
            g.set_observed(k);
        }
    }
}

fn sent(act: &Act, tag: Tag) -> bool {
    act.outbox.iter().any(|m| m.tag == Some(tag))
}

/// SemGraph-LLM's UGV ranks the UAV's graph against the mission (the goal class first,
/// then the container the brief names; a rock it leaves out), visits the nodes in that
/// order, then explores its own frontiers, claiming them.
#[test]
fn semgraph_visits_the_ranked_graph_nodes_then_explores_frontiers() {
    use crate::protocol::{graph_body, GraphNode};
    let brief = "Find the person trapped in the collapsed house.";
    let mut ugv = agent_of(Method::SemGraph, Sender::Ugv, brief);
    observe_square(&mut ugv, 8.0);
    let node = |label: &str, x: f32, y: f32| GraphNode {
        label: label.into(),
        position_m: Vec2::new(x, y),
    };
    let nodes = [
        node("rock", 20.0, 20.0),
        node("collapsed house", -20.0, 10.0),
        node("person", 15.0, -20.0),
    ];
    let graph = Message::new(
        Sender::Uav,
        Tag::Graph,
        Some(nodes[0].position_m),
        graph_body(&nodes),
    );
    tick_at(&mut ugv, 0.0, Vec3::ZERO, &[graph]);
    assert_eq!(ugv.goal_m(), Some(Vec2::new(15.0, -20.0)));
    tick_at(&mut ugv, 1.0, Vec3::new(15.0, -19.0, 0.0), &[]);
    assert_eq!(ugv.goal_m(), Some(Vec2::new(-20.0, 10.0)));
    let act = tick_at(&mut ugv, 2.0, Vec3::new(-19.0, 10.0, 0.0), &[]);
    let frontier = ugv.goal_m().unwrap();
    assert!(frontier.abs().max_element() < 10.0, "{frontier}");
    assert!(frontier.distance(Vec2::new(20.0, 20.0)) > 10.0);
    assert!(sent(&act, Tag::Claim));
}

/// HEROIC neither sends the baselines' tags nor acts on them: with a partner's [CLAIM]
/// and [GRAPH] heard, both robots do exactly what they do without.
#[test]
fn heroic_neither_sends_nor_heeds_claim_or_graph() {
    use crate::protocol::{graph_body, GraphNode};
    for (robot, brief) in [
        (Sender::Ugv, "Find the church."),
        (Sender::Uav, "Find the church."),
        (
            Sender::Ugv,
            "Find the person trapped in the collapsed house.",
        ),
    ] {
        let partner = if robot == Sender::Uav {
            Sender::Ugv
        } else {
            Sender::Uav
        };
        let mut quiet = agent(robot, brief);
        let mut told = agent(robot, brief);
        observe_square(&mut quiet, 8.0);
        observe_square(&mut told, 8.0);
        let near = Vec2::new(-6.0, 4.0);
        let node = GraphNode {
            label: "church".into(),
            position_m: near,
        };
        let heard = [
            Message::new(partner, Tag::Claim, Some(near), "exploring frontier"),
            Message::new(partner, Tag::Graph, Some(near), graph_body(&[node])),
        ];
        for t in 0..40 {
            let p = Vec3::new(t as f32 * 0.5, 0.0, 0.0);
            let a = tick_at(&mut quiet, t as f32, p, &[]);
            let b = tick_at(&mut told, t as f32, p, if t == 1 { &heard } else { &[] });
            assert_eq!(a.command, b.command, "{robot} at {t}");
            assert_eq!(a.outbox, b.outbox, "{robot} at {t}");
            assert!(!sent(&b, Tag::Claim) && !sent(&b, Tag::Graph));
        }
    }
}

/// A frontier UGV heeds its partner's [CLAIM]: told the partner makes for the frontier it
/// would have chosen, it makes for another.
#[test]
fn a_frontier_robot_leaves_the_claimed_frontier_to_its_partner() {
    let brief = "Find the church.";
    let at = Vec3::new(-2.0, 0.0, 0.0);
    let mut free = agent_of(Method::Frontier, Sender::Ugv, brief);
    observe_square(&mut free, 8.0);
    let act = tick_at(&mut free, 0.0, at, &[]);
    let first = free.goal_m().unwrap();
    assert!(sent(&act, Tag::Claim));
    let mut told = agent_of(Method::Frontier, Sender::Ugv, brief);
    observe_square(&mut told, 8.0);
    let claim = Message::new(Sender::Uav, Tag::Claim, Some(first), "exploring frontier");
    tick_at(&mut told, 0.0, at, &[claim]);
    let second = told.goal_m().unwrap();
    assert!(second.distance(first) > 8.0, "{first} then {second}");
}

/// Round a site, the UGV makes for each orbit point and faces the site there (regression:
/// it faced along its path, and the verifier's frame, the robot's own, rarely showed the
/// site: lite disaster seed 93's UGV stood 2.3 m from the victim with nothing asked).
#[test]
fn the_orbiting_ugv_faces_the_site() {
    let site = Vec2::new(10.0, 0.0);
    let lead = Message::new(Sender::Uav, Tag::Lead, Some(site), "person at (10, 0)");
    let mut ugv = agent(Sender::Ugv, "Find the person in the open field.");
    let near = Vec3::new(12.0, 0.5, 0.0);
    let act = tick_at(&mut ugv, 1.0, near, std::slice::from_ref(&lead));
    assert_eq!(ugv.state_name(), "investigate");
    let target = act.command.target_m.truncate();
    let orbit_m = target.distance(site);
    assert!(
        (2.0..=6.0).contains(&orbit_m),
        "orbit point {target}, {orbit_m} m out"
    );
    let yaw = act.command.yaw_rad.expect("a heading to face the site");
    let facing = Vec2::from_angle(yaw);
    let to_site = (site - target).normalize();
    assert!(
        facing.dot(to_site) > 0.999,
        "faces {facing}, the site is {to_site}"
    );
}
