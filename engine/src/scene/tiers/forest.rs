//! Forest tier: a hut under a random sparse or dense 24-30 m conifer canopy.

use serde::Deserialize;

use super::{check, check_n, choose_spawn, conifer_stand, count, scatter, start};
use crate::error::Result;
use crate::scene::objects::{self, place};
use crate::scene::{EntityKind, GroundTruth, Preset, Scene, Tier};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Stem density, drawn per seed between sparse and dense.
    stems_per_ha: [f32; 2],
    canopy_top_m: [f32; 2],
    stem_radius_m: [f32; 2],
    crown_radius_m: [f32; 2],
    margin_m: f32,
    clutter: [usize; 2],
    props: [usize; 2],
}

pub(super) fn generate(preset: &Preset, seed: u64) -> Result<Scene> {
    let p: Params = preset.tier_params()?;
    check(preset, "stems_per_ha", p.stems_per_ha, 0.0, 2000.0)?;
    check(preset, "canopy_top_m", p.canopy_top_m, 5.0, 60.0)?;
    check(preset, "stem_radius_m", p.stem_radius_m, 0.05, 1.5)?;
    check(preset, "crown_radius_m", p.crown_radius_m, 0.5, 10.0)?;
    check_n(preset, "clutter", p.clutter, 200)?;
    check_n(preset, "props", p.props, 200)?;
    let mut b = start(preset, seed);

    let spot = b.free_spot_in_disk(0.8, 4.0).unwrap_or_default();
    let yaw = b.rng.angle();
    let hut = place(
        &mut b,
        "hut",
        EntityKind::Target,
        spot,
        yaw,
        4.0,
        objects::hut,
    );
    if let Some(e) = b.entities.last_mut() {
        e.visible_fraction = Some(1.0);
    }
    let spawn = choose_spawn(&mut b, preset, spot);

    let n = count(&mut b, p.clutter);
    scatter(&mut b, &["shed", "woodpile"], n, EntityKind::Clutter, 0.95);
    let n = count(&mut b, p.props);
    scatter(&mut b, &["rock", "log", "stump"], n, EntityKind::Prop, 1.0);

    let density = b.rng.range(p.stems_per_ha[0], p.stems_per_ha[1]);
    let stems = conifer_stand(
        &mut b,
        density,
        p.margin_m,
        p.canopy_top_m,
        p.stem_radius_m,
        p.crown_radius_m,
        &|_| false,
    );
    let truth = GroundTruth {
        target_ids: vec![hut],
        primary_id: hut,
        description: format!("a hut under a {density:.0} stems/ha conifer canopy ({stems} stems)"),
        cue: None,
        entries: Vec::new(),
    };
    Ok(b.finish(
        Tier::Forest,
        seed,
        "Find the hut in the forest.".to_string(),
        spawn,
        truth,
    ))
}
