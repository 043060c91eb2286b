//! Regression (found by `fuzz_brief`): a brief stating a visible percentage so small that
//! it underflows as a fraction ("4.9e-44 percent", written out in digits) gave
//! `MissionBrief::visible_fraction` = 0, outside the (0, 1] it promises. Such a
//! percentage is now not read as one (the brief's other cues, or full visibility, apply).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use heroic_engine::scale_law::ScaleLaw;

#[test]
fn a_percentage_that_underflows_is_not_a_visible_fraction() {
    let tiny = format!("0.{}4942302179690441", "0".repeat(43));
    for brief in [
        format!("the person {tiny} percent person somewhere in the open field."),
        format!("Find the person, about {tiny}% visible, buried."),
    ] {
        let (parsed, law) = ScaleLaw::from_text(&brief).unwrap();
        let nu = parsed.visible_fraction;
        assert!(nu > 0.0 && nu <= 1.0, "{nu} from {brief:?}");
        assert!(law.r_max_m > 0.0);
    }
    // An ordinary small percentage still counts.
    let (parsed, _) = ScaleLaw::from_text("Find the person, about 5% visible.").unwrap();
    assert!((parsed.visible_fraction - 0.05).abs() < 1e-6);
}
