//! Regression (found reading the generators while fixing `regression_preset_canopy_margin`):
//! a preset's terrain was unbounded before generation. `search_radius_m = 1e9` planted a
//! conifer stand over the whole disk (without end), and `[terrain] waves = 4294967296`
//! allocated that many waves; a scene that large is refused after generation anyway (its
//! terrain may be at most 2000 m either side). `Preset::parse` now refuses a disk plus
//! margin over 2000 m and more than 64 waves, naming the field.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use heroic_engine::scene::{Preset, Scene};
use toml::Value;

fn hiker_with(section: Option<&str>, key: &str, value: Value) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/hiker.toml");
    let mut preset: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    let table = match section {
        Some(s) => preset.get_mut(s).unwrap().as_table_mut().unwrap(),
        None => &mut preset,
    };
    table.insert(key.into(), value);
    toml::to_string(&preset).unwrap()
}

fn parse_error(text: &str) -> String {
    match Preset::parse(text, Path::new("edited.toml")) {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_disk_too_large_for_a_scene_is_refused_before_generating() {
    for r in [1e9, 1981.0] {
        let err = parse_error(&hiker_with(None, "search_radius_m", Value::Float(r)));
        assert!(
            err.contains("search_radius_m + terrain.margin_m"),
            "{r}: {err}"
        );
    }
    let err = parse_error(&hiker_with(Some("terrain"), "margin_m", Value::Float(1e30)));
    assert!(err.contains("terrain.margin_m"), "{err}");
}

#[test]
fn too_many_terrain_waves_are_refused() {
    let err = parse_error(&hiker_with(
        Some("terrain"),
        "waves",
        Value::Integer(1 << 32),
    ));
    assert!(err.contains("terrain.waves"), "{err}");
    let text = hiker_with(Some("terrain"), "waves", Value::Integer(64));
    assert_eq!(parse_error(&text), "");
    let preset = Preset::parse(&text, Path::new("edited.toml")).unwrap();
    assert!(Scene::generate_with(&preset, 0).is_ok());
}
