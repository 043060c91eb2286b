//! Forest tier: a hut under a random sparse or dense 24-30 m conifer canopy.

use serde::Deserialize;

use super::{check_n, choose_spawn, place_target, scatter_some, start, Canopy};
use crate::error::Result;
use crate::scene::objects;
use crate::scene::{EntityKind, GroundTruth, Preset, Scene, Tier};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    #[serde(flatten)]
    canopy: Canopy,
    clutter: [usize; 2],
    props: [usize; 2],
}

pub(super) fn generate(preset: &Preset, seed: u64) -> Result<Scene> {
    let p: Params = preset.tier_params()?;
    p.canopy.check(preset)?;
    check_n(preset, "clutter", p.clutter, 200)?;
    check_n(preset, "props", p.props, 200)?;
    let mut b = start(preset, seed);

    let spot = b.free_spot_in_disk(0.8, 4.0).unwrap_or_default();
    let hut = place_target(&mut b, "hut", spot, 4.0, objects::hut);
    let spawn = choose_spawn(&mut b, preset, spot);

    scatter_some(
        &mut b,
        &["shed", "woodpile"],
        p.clutter,
        EntityKind::Clutter,
        0.95,
    );
    scatter_some(
        &mut b,
        &["rock", "log", "stump"],
        p.props,
        EntityKind::Prop,
        1.0,
    );

    let (density, stems) = p.canopy.plant(&mut b, &|_| false);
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
