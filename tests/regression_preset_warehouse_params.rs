//! Regression (found by `fuzz_scene`): the warehouse preset's `[params]` were checked only
//! in part. `size_m = [40, nan]` passed (the check took the min and max of the pair, which
//! drop a NaN), and with `corner_m = -inf` the generator never finished; the other lengths
//! (`wall_height_m`, `bay_depth_m`, `crack_width_m`, `corner_m`) were not checked at all,
//! and a huge `bays` allocated a list of that many bays. Each is now checked, naming it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use heroic_engine::scene::{Preset, Scene};
use toml::Value;

fn warehouse_with(edits: &[(&str, Value)]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/warehouse.toml");
    let mut preset: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    let params = preset.get_mut("params").unwrap().as_table_mut().unwrap();
    for (key, value) in edits {
        params.insert((*key).into(), value.clone());
    }
    toml::to_string(&preset).unwrap()
}

fn generate_error(edits: &[(&str, Value)]) -> String {
    let preset = Preset::parse(&warehouse_with(edits), Path::new("edited.toml")).unwrap();
    match Scene::generate_with(&preset, 1) {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_fuzzed_warehouse_preset_is_refused_at_its_size() {
    let size = Value::Array(vec![Value::Float(40.0), Value::Float(f64::NAN)]);
    let err = generate_error(&[
        ("size_m", size),
        ("corner_m", Value::Float(f64::NEG_INFINITY)),
    ]);
    assert!(err.contains("params.size_m"), "{err}");
}

#[test]
fn every_warehouse_length_and_the_bay_count_are_checked() {
    for key in ["wall_height_m", "bay_depth_m", "crack_width_m", "corner_m"] {
        for x in [f64::NAN, f64::NEG_INFINITY, -1.0, 1e9] {
            let err = generate_error(&[(key, Value::Float(x))]);
            assert!(err.contains(&format!("params.{key}")), "{key} = {x}: {err}");
        }
    }
    let err = generate_error(&[("bays", Value::Integer(1 << 40))]);
    assert!(err.contains("params.bays"), "{err}");
    assert_eq!(
        generate_error(&[]),
        "",
        "the built-in values still generate"
    );
}
