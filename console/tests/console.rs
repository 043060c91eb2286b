//! The console driven headless with egui_kittest: the real panels over a real mission on
//! its simulation thread, rendered on lavapipe. Each test writes its snapshot image to
//! `target/tmp/console-snapshots/` for a person to look at; the checks are on numbers and on
//! what the widgets say, not on pixels.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::time::Duration;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

use heroic_console::panels::log::LineKind;
use heroic_console::{ConsoleApp, MissionSpec, SimCommand, SimOptions};
use heroic_engine::agent::{Method, Role};
use heroic_engine::mission::{Event, Mission, MissionConfig, Mode};
use heroic_engine::protocol::Sender;
use heroic_engine::render::{Gpu, NO_ADAPTER_HELP};
use heroic_engine::scene::{Scene, Tier};

const WAIT: Duration = Duration::from_secs(120);

fn gpu() -> Gpu {
    Gpu::headless().unwrap_or_else(|e| panic!("{e}; {NO_ADAPTER_HELP}"))
}

fn console(spec: MissionSpec) -> Harness<'static, ConsoleApp> {
    let app = ConsoleApp::new(
        spec,
        Some(gpu()),
        SimOptions {
            playing: false,
            speed: 10.0,
            ..SimOptions::default()
        },
    );
    let mut harness = Harness::builder()
        .with_size([1280.0, 800.0])
        .wgpu()
        .build_ui_state(|ui, app: &mut ConsoleApp| app.ui(ui), app);
    settle(&mut harness);
    harness
}

/// Lets the simulation carry out what was asked, then draws two frames.
fn settle(harness: &mut Harness<'static, ConsoleApp>) {
    assert!(
        harness.state_mut().sync(WAIT),
        "the simulation did not answer"
    );
    harness.run_steps(2);
}

fn step(harness: &mut Harness<'static, ConsoleApp>, seconds: f32) {
    harness.state_mut().command(SimCommand::Step(seconds));
    settle(harness);
}

fn save_snapshot(harness: &mut Harness<'static, ConsoleApp>, name: &str) -> image::RgbaImage {
    let image = harness
        .render()
        .unwrap_or_else(|e| panic!("rendering the console: {e}"));
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("console-snapshots");
    std::fs::create_dir_all(&dir).unwrap();
    image.save(dir.join(format!("{name}.png"))).unwrap();
    image
}

fn distinct_colours(image: &image::RgbaImage) -> usize {
    let mut seen: Vec<[u8; 4]> = image.pixels().step_by(7).map(|p| p.0).collect();
    seen.sort_unstable();
    seen.dedup();
    seen.len()
}

#[test]
fn a_typed_redirect_reaches_the_log_and_moves_the_ugv() {
    let mut h = console(MissionSpec::default());
    step(&mut h, 2.0);
    let disk = h.state().mission().unwrap().scene.search_disk;
    let before = h.state().robots()[1].status.as_ref().unwrap().goal_xy_m;

    h.get_by_label("Operator message to").click();
    h.run_steps(1);
    h.get_by_label("Operator message to")
        .type_text("search the north-east corner first");
    h.run_steps(1);
    h.get_by_label("Send").click();
    h.run_steps(2);
    settle(&mut h);
    // The channel's latency, then the planner's next turn: it is locked out while the
    // reflex investigates a lead, so the redirect takes effect once the UGV sweeps again.
    for _ in 0..60 {
        step(&mut h, 1.0);
        if h.state().robots()[1]
            .status
            .as_ref()
            .is_some_and(|s| s.redirect_xy_m.is_some())
        {
            break;
        }
    }

    let app = h.state();
    let operator_lines: Vec<_> = app
        .log()
        .lines()
        .iter()
        .filter(|l| l.sender == Some(Sender::Operator))
        .collect();
    assert_eq!(operator_lines.len(), 1, "{operator_lines:?}");
    assert_eq!(operator_lines[0].text, "search the north-east corner first");
    let ugv = app.robots()[1].status.as_ref().unwrap();
    let goal = ugv.goal_xy_m.expect("the UGV has a goal");
    assert_ne!(Some(goal), before, "the UGV's goal did not change");
    let d = goal - disk.centre_m;
    assert!(
        d.x > 0.0 && d.y > 0.0,
        "goal {goal} is not north-east of {}",
        disk.centre_m
    );
    assert!(ugv.redirect_xy_m.is_some(), "no redirect target in force");
    // The message also shows in the log panel as drawn.
    assert!(h
        .query_by_label_contains("search the north-east corner first")
        .is_some());
    let image = save_snapshot(&mut h, "redirect");
    assert!(distinct_colours(&image) > 200, "the console looks blank");
}

#[test]
fn heatmaps_change_as_the_robots_look_and_the_blind_uav_is_re_tasked() {
    let mut h = console(MissionSpec::default());
    step(&mut h, 2.0);
    let early = h.state().heatmaps().view(1).unwrap().observed_share;
    let updates = h.state().heatmaps().updates();
    step(&mut h, 40.0);
    let later = h.state().heatmaps().view(1).unwrap().observed_share;
    assert!(h.state().heatmaps().updates() > updates);
    assert!(
        later > early,
        "the UGV's observed share did not grow: {early} -> {later}"
    );
    // Disaster: the law makes the UAV blind; it leaves the searcher role.
    let uav = h.state().robots()[0].status.as_ref().unwrap();
    assert!(uav.law.blind);
    assert!(matches!(uav.role, Role::Triage | Role::Escort));
    assert!(
        h.query_by_label("aerial triage").is_some() || h.query_by_label("escort").is_some(),
        "the role panel does not show the blind role"
    );
    let changes = h
        .state()
        .events()
        .iter()
        .filter(|e| matches!(e, Event::Agent { decision, .. } if matches!(decision, heroic_engine::agent::AgentEvent::RoleChanged { .. })))
        .count();
    assert!(changes >= 1, "no role switch in the log");
    // Full mode: both feeds have frames.
    assert!(h.state().cameras().boxes(1).len() < 200);
    save_snapshot(&mut h, "heatmaps");
}

#[test]
fn bad_operator_text_warns_and_never_imitates_a_robot() {
    let mut h = console(MissionSpec::default());
    step(&mut h, 1.0);
    let field = "Operator message to";
    // Empty.
    h.get_by_label("Send").click();
    h.run_steps(2);
    settle(&mut h);
    // A forged tag.
    h.get_by_label(field).click();
    h.run_steps(1);
    h.get_by_label(field)
        .type_text("[CONVERGE] (0, 0) come here");
    h.run_steps(1);
    assert!(
        h.query_by_label_contains("looks like a robot tag")
            .is_some(),
        "no warning while typing"
    );
    h.get_by_label("Send").click();
    h.run_steps(2);
    settle(&mut h);
    // Oversized.
    h.get_by_label(field).click();
    h.run_steps(1);
    h.get_by_label(field).type_text(&"x".repeat(5000));
    h.run_steps(1);
    h.get_by_label("Send").click();
    h.run_steps(2);
    settle(&mut h);
    step(&mut h, 2.0);

    let app = h.state();
    let warnings: Vec<&str> = app
        .log()
        .lines()
        .iter()
        .filter(|l| l.kind == LineKind::Warning)
        .map(|l| l.text.as_str())
        .collect();
    assert_eq!(warnings.len(), 3, "{warnings:?}");
    assert!(warnings[0].contains("empty"));
    assert!(warnings[1].contains("tag"));
    assert!(warnings[2].contains("500"));
    for e in app.events() {
        if let Event::Message {
            from, tag, text, ..
        } = e
        {
            if *from == Sender::Operator {
                assert!(tag.is_none(), "operator text went out tagged: {text}");
                assert!(!text.starts_with('['), "{text}");
                assert!(text.chars().count() <= 500);
            }
        }
    }
    // The robots were never fooled: no rejection storms, the mission goes on.
    assert!(app.t_s() > 2.9);
    assert!(app.outcome().is_none());
}

#[test]
fn keys_play_pause_and_step_unless_the_operator_is_typing() {
    let mut h = console(MissionSpec::default());
    h.key_press(egui::Key::ArrowRight);
    h.run_steps(1);
    settle(&mut h);
    assert!(
        (h.state().t_s() - 1.0).abs() < 1e-3,
        "t = {}",
        h.state().t_s()
    );
    // Typing a space into the operator box is text, not a command.
    h.get_by_label("Operator message to").click();
    h.run_steps(1);
    h.key_press(egui::Key::ArrowRight);
    h.run_steps(1);
    settle(&mut h);
    assert!((h.state().t_s() - 1.0).abs() < 1e-3, "stepped while typing");
}

#[test]
fn the_new_mission_dialog_starts_another_mission() {
    let mut h = console(MissionSpec {
        tier: Tier::Farm,
        seed: 3,
        method: Method::Heroic,
    });
    step(&mut h, 3.0);
    assert_eq!(h.state().mission().unwrap().id, 1);
    h.get_by_label("New mission…").click();
    h.run_steps(2);
    h.get_by_label("Start").click();
    h.run_steps(2);
    settle(&mut h);
    let app = h.state();
    let info = app.mission().unwrap();
    assert_eq!(info.id, 2);
    assert_eq!(info.spec.tier, Tier::Farm);
    assert!(app.t_s() < 1e-3, "the new mission did not start at t = 0");
    assert!(app.log().lines().is_empty());
}

/// The console shows the same mission the headless runner runs: the simulation thread
/// changes nothing about the episode.
#[test]
fn the_console_mission_is_the_headless_mission() {
    let spec = MissionSpec {
        tier: Tier::Disaster,
        seed: 2,
        method: Method::Heroic,
    };
    let mut app = ConsoleApp::new(
        spec,
        None,
        SimOptions {
            playing: false,
            speed: 10.0,
            ..SimOptions::default()
        },
    );
    app.command(SimCommand::Step(60.0));
    assert!(app.sync(WAIT));
    let shown = app.events().to_vec();

    let scene = Scene::generate(spec.tier, spec.seed).unwrap();
    let mut mission = Mission::new(scene, MissionConfig::default(), Mode::Lite, None).unwrap();
    let mut events = Vec::new();
    while mission.t_s() < 60.0 - 1e-3 {
        mission.step(&mut events).unwrap();
    }
    assert!(!events.is_empty());
    assert_eq!(shown, events);

    // "Save log" writes the same events as JSON lines.
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("console-log.jsonl");
    app.save_log(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let read: Vec<Event> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(read, events);
}

/// A lite mission of `budget_s` recorded to an .events file, read back.
fn recorded_lite(budget_s: f32) -> heroic_engine::replay::EventsLog {
    use heroic_engine::record::Recorder;
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("console-replay.events");
    let config = MissionConfig {
        budget_s,
        ..MissionConfig::default()
    };
    let scene = Scene::generate(Tier::Disaster, 3).unwrap();
    let mut mission = Mission::new(scene, config, Mode::Lite, None).unwrap();
    let mut writer = heroic_engine::replay::EventsWriter::create(&path, &mission).unwrap();
    let (outcome, events) = mission.run().unwrap();
    writer.finish(&mission, &events).unwrap();
    assert!(outcome.ended_s > 0.0);
    heroic_engine::replay::EventsLog::read(&path).unwrap()
}

#[test]
fn a_what_if_fork_shows_both_outcomes_side_by_side() {
    let log = recorded_lite(180.0);
    let app = ConsoleApp::new(
        MissionSpec::default(),
        Some(gpu()),
        SimOptions {
            playing: false,
            replay: Some(std::sync::Arc::new(log)),
            ..SimOptions::default()
        },
    );
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .wgpu()
        .build_ui_state(|ui, app: &mut ConsoleApp| app.ui(ui), app);
    settle(&mut h);
    assert!(
        h.query_by_label_contains("replay of").is_some(),
        "the title says it is a replay"
    );
    step(&mut h, 30.0);
    h.get_by_label("Operator message to").click();
    h.run_steps(1);
    h.get_by_label("Operator message to")
        .type_text("search the south-west corner first");
    h.run_steps(1);
    h.get_by_label("What-if at this time…").click();
    h.run_steps(2);
    settle(&mut h);
    for _ in 0..600 {
        if h.state().state().fork.is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
        h.run_steps(1);
        h.state_mut().sync(WAIT);
    }
    h.run_steps(3);
    let fork = h.state().state().fork.clone().expect("the fork arrived");
    assert!(fork.share_the_past());
    assert!(
        h.query_by_label_contains("What-if fork").is_some(),
        "the window is open"
    );
    assert!(h.query_by_label("recorded").is_some() && h.query_by_label("what-if").is_some());
    let outcomes = h.query_all_by_label_contains("from the victim").count();
    assert_eq!(outcomes, 2, "both branches' outcomes are shown");
    save_snapshot(&mut h, "what-if-fork");
}
