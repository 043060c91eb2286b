//! Regression: a blacklisted site's footprint had a radius of 6 m (the paper's "6 m
//! footprint" read as a radius), so a rejected site shut out everything within 6 m of it:
//! the neighbouring sites of the 6 m triage grid, and true targets beside a phantom. On
//! lite farm seed 124 the UGV's verifier rejected a sighting at (19.0, 18.0); the farmer,
//! 5.2 m away behind the shed, was then tracked, committable from 108 s on, and never
//! taken, because the track lay inside that footprint. The footprint is now 6 m across
//! (`paper::BLACKLIST_RADIUS_M`, 3 m), and the team finds and declares the farmer.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::mission::{Mission, MissionConfig, Mode};
use heroic_engine::scene::{Scene, Tier};

#[test]
fn a_track_beside_a_rejected_site_is_still_taken() {
    let scene = Scene::generate(Tier::Farm, 124).unwrap();
    let config = MissionConfig {
        budget_s: 300.0,
        ..MissionConfig::default()
    };
    let mut mission = Mission::new(scene, config, Mode::Lite, None).unwrap();
    let (outcome, _) = mission.run().unwrap();
    assert!(outcome.success, "{outcome:?}");
    assert!(
        outcome.identified,
        "the farmer was never identified: {outcome:?}"
    );
    assert!(outcome.declared, "{outcome:?}");
}
