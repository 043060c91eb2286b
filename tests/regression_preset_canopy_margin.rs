//! Regression (found by `fuzz_scene`): a preset file (`heroic scene --preset FILE`) whose
//! conifer stand reached an unbounded distance past the disk (`[params] margin_m =
//! -3.4e38`) made the forest and hiker generators plant trees over an infinite area: the
//! stem count overflowed (a panic in a debug build, a loop without end in release). The
//! margin must now be between 0 and 100 m, and the error names it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use heroic_engine::scene::{Preset, Scene};

fn preset_with_margin(tier: &str, margin_m: f64) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../scenes/{tier}.toml"));
    let mut preset: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    let params = preset.get_mut("params").unwrap().as_table_mut().unwrap();
    params.insert("margin_m".into(), toml::Value::Float(margin_m));
    toml::to_string(&preset).unwrap()
}

#[test]
fn a_stand_margin_out_of_range_is_refused_by_name() {
    for tier in ["forest", "hiker"] {
        for margin_m in [-3.4e38, 3.4e38, f64::NAN, -1.0, 101.0] {
            let text = preset_with_margin(tier, margin_m);
            let preset = Preset::parse(&text, Path::new("edited.toml")).unwrap();
            let err = Scene::generate_with(&preset, 1).unwrap_err().to_string();
            assert!(err.contains("params.margin_m"), "{tier} {margin_m}: {err}");
        }
        let preset = Preset::parse(&preset_with_margin(tier, 10.0), Path::new("e.toml")).unwrap();
        assert!(Scene::generate_with(&preset, 1).is_ok());
    }
}
