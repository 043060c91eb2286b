//! Fuzzing scene files (`heroic run --in FILE`, `heroic scene --in FILE`), JSON and TOML,
//! and preset files (`heroic scene --preset FILE`): arbitrary bytes, and real generated
//! scenes and the built-in presets, serialised, mutated ([`heroic_tests::fuzz_support`])
//! and damaged. Loading never panics; what it refuses is an error that names the file;
//! what it accepts builds a world, runs a few lite steps and draws its map.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::sync::OnceLock;

use heroic_engine::mission::{Mission, MissionConfig, Mode, Site};
use heroic_engine::scene::{map, Preset, Scene, Tier};
use heroic_tests::fuzz_support::{
    apply, config, damage, damaged, edits, tally, to_json, to_toml, watched, Damage, Edit,
    ODD_INTEGERS, ODD_NUMBERS,
};
use proptest::prelude::*;
use toml::Value;

const JSON: &str = "fuzz.json";
const TOML: &str = "fuzz.toml";

/// Generated scenes of every tier (seeds 0 and 1), as document trees: whole, and trimmed
/// to the targets, the cue and a few other entities (cheap enough for a million cases).
struct Fixtures {
    whole: Vec<Value>,
    small: Vec<Value>,
    presets: Vec<Value>,
}

fn fixtures() -> &'static Fixtures {
    static F: OnceLock<Fixtures> = OnceLock::new();
    F.get_or_init(|| {
        let mut whole = Vec::new();
        let mut small = Vec::new();
        let mut presets = Vec::new();
        for tier in Tier::ALL {
            for seed in 0..2 {
                let scene = Scene::generate(tier, seed).unwrap();
                small.push(Value::try_from(trimmed(&scene)).unwrap());
                whole.push(Value::try_from(&scene).unwrap());
            }
            let text = std::fs::read_to_string(
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join(format!("../scenes/{}.toml", tier.name())),
            )
            .unwrap();
            presets.push(toml::from_str::<Value>(&text).unwrap());
        }
        Fixtures {
            whole,
            small,
            presets,
        }
    })
}

/// The scene with its targets, its cue and at most six other entities.
fn trimmed(scene: &Scene) -> Scene {
    let mut keep: Vec<u32> = scene.truth.target_ids.clone();
    keep.push(scene.truth.primary_id);
    if let Some(cue) = &scene.truth.cue {
        keep.extend([cue.cue_id, cue.building_id]);
    }
    let mut others = 0;
    let mut s = scene.clone();
    s.entities.retain(|e| {
        let kept = keep.contains(&e.id) || others < 6;
        if !keep.contains(&e.id) && kept {
            others += 1;
        }
        kept
    });
    s.validate("trimmed").unwrap();
    s
}

/// Asserts an error is a clear one: one that names the file it came from, with a reason.
fn assert_clear(err: &heroic_engine::EngineError, source: &str) {
    let text = err.to_string();
    assert!(
        text.contains(source) && text.len() > source.len() + 2,
        "unclear error: {text:?}"
    );
}

/// Parses `text` as a scene file of the given kind.
fn load(text: &str, toml: bool) -> heroic_engine::Result<Scene> {
    if toml {
        Scene::from_toml(text, Path::new(TOML))
    } else {
        Scene::from_json(text, Path::new(JSON))
    }
}

/// The mutated, serialised, damaged text of fixture `pick`, if it has a text form.
fn mutated(
    trees: &[Value],
    pick: usize,
    edits: &[Edit],
    damage: &Damage,
    toml: bool,
) -> Option<String> {
    let mut tree = trees[pick % trees.len()].clone();
    apply(&mut tree, edits);
    let text = if toml {
        to_toml(&tree)?
    } else {
        to_json(&tree)?
    };
    Some(damaged(&text, damage))
}

/// What a loaded scene is used for: its map (`draw`: the slowest stage, 40 ms), the world
/// and a few lite mission steps.
fn use_scene(scene: Scene, steps: usize, draw: bool) {
    if draw {
        let _ = map::render(&scene);
    }
    let Ok(site) = Site::new(scene) else {
        tally("scene: no world");
        return;
    };
    let Ok(mut mission) = Mission::on_site(site, MissionConfig::default(), Mode::Lite, None) else {
        tally("scene: no mission");
        return;
    };
    tally("scene: ran");
    let mut events = Vec::new();
    for _ in 0..steps {
        if mission.step(&mut events).is_err() {
            break;
        }
    }
}

/// One of the odd floats or integers.
fn odd_number() -> impl Strategy<Value = Value> {
    prop_oneof![
        3 => proptest::sample::select(ODD_NUMBERS).prop_map(Value::Float),
        1 => proptest::sample::select(ODD_INTEGERS).prop_map(Value::Integer),
    ]
}

/// The numeric leaves of a tree, in pre-order.
fn numbers(v: &mut Value) -> Vec<&mut Value> {
    match v {
        Value::Float(_) | Value::Integer(_) => vec![v],
        Value::Array(a) => a.iter_mut().flat_map(numbers).collect(),
        Value::Table(t) => t.iter_mut().flat_map(|(_, x)| numbers(x)).collect(),
        _ => Vec::new(),
    }
}

proptest! {
    #![proptest_config(config(1024, 1))]

    /// Arbitrary bytes (as the loader sees them once read as UTF-8) are refused clearly.
    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2048), toml in any::<bool>()) {
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = load(&text, toml) {
            assert_clear(&e, if toml { TOML } else { JSON });
        }
    }

    /// Small generated scenes, mutated and damaged: loaded or refused clearly, never a
    /// panic; a scene loaded is valid again.
    #[test]
    fn mutated_small_scenes(pick in any::<usize>(), edits in edits(6, 40), damage in damage(), toml in any::<bool>()) {
        let Some(text) = mutated(&fixtures().small, pick, &edits, &damage, toml) else {
            return Ok(());
        };
        match load(&text, toml) {
            Ok(scene) => {
                tally("small: loaded");
                prop_assert!(scene.validate("again").is_ok());
            }
            Err(e) => {
                tally("small: refused");
                assert_clear(&e, if toml { TOML } else { JSON });
            }
        }
    }

    /// The built-in presets, mutated and damaged: a preset is refused clearly, or
    /// generates a scene (or refuses to, clearly).
    #[test]
    fn mutated_presets(pick in any::<usize>(), edits in edits(4, 8), damage in damage(), seed in 0u64..4) {
        let Some(text) = mutated(&fixtures().presets, pick, &edits, &damage, true) else {
            return Ok(());
        };
        match Preset::parse(&text, Path::new(TOML)) {
            Ok(preset) => {
                tally("preset: parsed");
                let generated = watched(|| format!("seed {seed}, preset:\n{text}"), || Scene::generate_with(&preset, seed));
                match generated {
                    Ok(_) => tally("preset: generated"),
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
            }
            Err(e) => assert_clear(&e, TOML),
        }
    }
}

proptest! {
    #![proptest_config(config(64, 100))]

    /// Whole generated scenes, mutated and damaged; what loads builds a world, runs two
    /// seconds of a lite mission and draws its map.
    #[test]
    fn mutated_whole_scenes_run(pick in any::<usize>(), edits in edits(4, 3), damage in damage(), toml in any::<bool>()) {
        let Some(text) = mutated(&fixtures().whole, pick, &edits, &damage, toml) else {
            return Ok(());
        };
        match load(&text, toml) {
            Ok(scene) => watched(|| text.clone(), || use_scene(scene, 20, true)),
            Err(e) => assert_clear(&e, if toml { TOML } else { JSON }),
        }
    }

    /// Whole generated scenes with odd numbers ([`odd_numbers_case`]): what loads has its
    /// map drawn, builds a world and runs two seconds.
    #[test]
    fn odd_numbers_in_whole_scenes_draw_and_run(
        pick in any::<usize>(),
        changes in proptest::collection::vec((any::<usize>(), odd_number()), 1..4),
        toml in any::<bool>(),
    ) {
        odd_numbers_case(&fixtures().whole, pick, &changes, toml, true);
    }
}

/// Fixture `pick` of `trees` with the numbers at `changes` replaced, loaded and (if it
/// loads) used.
fn odd_numbers_case(
    trees: &[Value],
    pick: usize,
    changes: &[(usize, Value)],
    toml: bool,
    draw: bool,
) {
    let mut tree = trees[pick % trees.len()].clone();
    for (at, odd) in changes {
        let mut leaves = numbers(&mut tree);
        let n = leaves.len();
        if let Some(leaf) = leaves.get_mut(at % n.max(1)) {
            **leaf = odd.clone();
        }
    }
    let text = if toml { to_toml(&tree) } else { to_json(&tree) };
    let Some(text) = text else { return };
    match load(&text, toml) {
        Ok(scene) => {
            tally("odd numbers: loaded");
            watched(|| text.clone(), || use_scene(scene, 20, draw));
        }
        Err(e) => {
            tally("odd numbers: refused");
            assert_clear(&e, if toml { TOML } else { JSON });
        }
    }
}

proptest! {
    #![proptest_config(config(256, 5))]

    /// Small scenes with only their numbers changed (so most still parse): NaN, the
    /// infinities, huge, tiny, negative and zero values in any field. What validation
    /// lets through builds a world and runs a lite mission for two seconds.
    #[test]
    fn odd_numbers_in_small_scenes_run(
        pick in any::<usize>(),
        changes in proptest::collection::vec((any::<usize>(), odd_number()), 1..4),
        toml in any::<bool>(),
    ) {
        odd_numbers_case(&fixtures().small, pick, &changes, toml, false);
    }

}
