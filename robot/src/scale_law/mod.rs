//! The scale law and the search parameters derived from it (paper, Secs. "The Scale Law"
//! and "Scale-Derived Search Parameters").
//!
//! From the detector's minimum pixel extent `px_min` and the camera's `f_y`, a goal of
//! visible height `h_vis = nu h` is resolvable out to
//! `R_max = f_y h_vis / px_min` (Eq. law). Everything below is computed once per mission
//! from the brief alone; nothing depends on the scene instance.

pub mod brief;
pub mod table;

use serde::Serialize;

pub use brief::{GoalMatch, MissionBrief, SettingMatch};
pub use table::{GoalEntry, HeightTable, SettingEntry};

use crate::camera::Intrinsics;
use crate::error::Result;
use crate::paper;

/// The role the blind bit implies for the UAV (Sec. "Role Assignment Derived from the Law").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AerialRole {
    /// beta = 0: cruise at altitude a, sweep at spacing s, broadcast leads.
    Searcher,
    /// beta = 1: aerial triage, escort and route guide for the ground robot.
    Blind,
}

impl std::fmt::Display for AerialRole {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Searcher => "searcher",
            Self::Blind => "blind (aerial triage, escort, route guide)",
        })
    }
}

/// What the law takes: the goal's height and visible fraction, and what the UAV must clear.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LawInputs {
    /// Goal height h, metres.
    pub height_m: f32,
    /// Visible fraction nu in (0, 1].
    pub visible_fraction: f32,
    /// Highest structure or canopy top the UAV must fly over, metres (None on open ground).
    pub overhead_m: Option<f32>,
    /// Whether the overhead is a canopy (60 deg camera decline, lift above it).
    pub canopy: bool,
    /// Which cruise altitude the law commands: the paper's balanced a* (Eq. alt), or the
    /// degenerate a = R_max of the scale-altitude ablation.
    #[serde(skip_serializing_if = "AltitudeRule::is_balanced")]
    pub altitude_rule: AltitudeRule,
}

/// The cruise altitude the law commands before the flight band and the lowest safe
/// altitude clamp it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AltitudeRule {
    /// a* = R_max cos(phi / 2): the detectable disk balanced against the footprint.
    #[default]
    Balanced,
    /// a = R_max, the "obvious" choice the paper calls degenerate (d = 0): the ablation
    /// without scale-aware altitude. Still clamped to the [6, 25] m flight band and never
    /// below the lowest safe altitude (a UAV does not fly into the crowns for an ablation).
    AtRangeLimit,
}

impl AltitudeRule {
    /// Whether this is the paper's rule.
    pub fn is_balanced(&self) -> bool {
        *self == AltitudeRule::Balanced
    }
}

/// The scale law's outputs for one mission.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ScaleLaw {
    /// The inputs these were derived from.
    pub inputs: LawInputs,
    /// Visible height h_vis = nu h, metres.
    pub visible_height_m: f32,
    /// Maximum resolvable range R_max = f_y h_vis / px_min, metres (Eq. law).
    pub r_max_m: f32,
    /// The balanced cruise altitude a* = R_max cos(phi / 2), metres (Eq. alt).
    pub balanced_altitude_m: f32,
    /// The commanded altitude: a* clamped to [6, 25] m, never below the lowest safe
    /// altitude (over a canopy: canopy + 4 m), metres.
    pub altitude_m: f32,
    /// The lowest altitude the UAV may fly: never below 6 m, and 4 m above what it must
    /// clear, metres.
    pub lowest_safe_altitude_m: f32,
    /// Detectable ground radius d(a) = sqrt(R_max^2 - a^2) at the commanded altitude, metres.
    pub detectable_radius_m: f32,
    /// d at the lowest safe altitude; the blind bit compares it with 2 m.
    pub detectable_radius_at_lowest_m: f32,
    /// The blind bit beta = 1[d(a_low) < 2 m] (Eq. blind).
    pub blind: bool,
    /// Sweep spacing s = max(4 m, 0.75 R_max), the same for both robots, metres.
    pub sweep_spacing_m: f32,
    /// UGV sensing radius min(R_max, 15 m), metres.
    pub ugv_sensing_radius_m: f32,
    /// UAV camera decline below the horizon, radians (90 deg = nadir; 60 deg on canopy).
    pub camera_decline_rad: f32,
}

/// Detectable ground radius d(a) = sqrt(R_max^2 - a^2), zero where a >= R_max.
pub fn detectable_radius_m(r_max_m: f32, altitude_m: f32) -> f32 {
    (r_max_m * r_max_m - altitude_m * altitude_m)
        .max(0.0)
        .sqrt()
}

/// R_max = f_y h_vis / px_min (Eq. law).
pub fn r_max_m(intrinsics: &Intrinsics, visible_height_m: f32) -> f32 {
    intrinsics.fy_px * visible_height_m / paper::PX_MIN
}

impl ScaleLaw {
    /// Derives every scale parameter from the inputs and the camera.
    pub fn derive(inputs: LawInputs, intrinsics: &Intrinsics) -> Self {
        let nu = inputs.visible_fraction.clamp(1e-3, 1.0);
        let visible_height_m = nu * inputs.height_m;
        let r_max = r_max_m(intrinsics, visible_height_m);
        let half_fov = 0.5 * intrinsics.vertical_fov_rad();
        let balanced = r_max * half_fov.cos();
        let wanted = match inputs.altitude_rule {
            AltitudeRule::Balanced => balanced,
            AltitudeRule::AtRangeLimit => r_max,
        };

        let clearance = inputs.overhead_m.map(|h| h + paper::OVERHEAD_CLEARANCE_M);
        let lowest_safe = clearance.map_or(paper::ALTITUDE_MIN_M, |c| c.max(paper::ALTITUDE_MIN_M));

        // a* in the flight band, never below the lowest safe altitude: over a canopy that
        // is the lift the paper asks for (canopy + 4 m); where the target is not resolvable
        // from there the blind bit says so, and the UAV still does not fly into the crowns.
        let altitude = wanted
            .clamp(paper::ALTITUDE_MIN_M, paper::ALTITUDE_MAX_M)
            .max(lowest_safe);
        let detectable_at_lowest = detectable_radius_m(r_max, lowest_safe);
        let camera_decline_deg = if inputs.canopy {
            paper::CANOPY_CAMERA_DECLINE_DEG
        } else {
            90.0
        };
        Self {
            inputs: LawInputs {
                visible_fraction: nu,
                ..inputs
            },
            visible_height_m,
            r_max_m: r_max,
            balanced_altitude_m: balanced,
            altitude_m: altitude,
            lowest_safe_altitude_m: lowest_safe,
            detectable_radius_m: detectable_radius_m(r_max, altitude),
            detectable_radius_at_lowest_m: detectable_at_lowest,
            blind: detectable_at_lowest < paper::BLIND_DISK_RADIUS_M,
            sweep_spacing_m: (paper::SWEEP_SPACING_FACTOR * r_max).max(paper::SWEEP_SPACING_MIN_M),
            ugv_sensing_radius_m: r_max.min(paper::UGV_SENSING_RADIUS_MAX_M),
            camera_decline_rad: camera_decline_deg.to_radians(),
        }
    }

    /// Derives the law from a parsed brief.
    pub fn from_brief(brief: &MissionBrief, intrinsics: &Intrinsics) -> Self {
        Self::derive(
            LawInputs {
                height_m: brief.goal.height_m,
                visible_fraction: brief.visible_fraction,
                overhead_m: brief.overhead_m(),
                canopy: brief.canopy(),
                altitude_rule: AltitudeRule::Balanced,
            },
            intrinsics,
        )
    }

    /// Parses a brief with the built-in table and the paper's camera, then derives the law.
    pub fn from_text(brief: &str) -> Result<(MissionBrief, Self)> {
        Self::from_text_with(brief, &[])
    }

    /// [`ScaleLaw::from_text`] with `extra_goals` after the built-in table's (a language
    /// model's estimate for a goal noun the table lacks; each entry is validated).
    pub fn from_text_with(brief: &str, extra_goals: &[GoalEntry]) -> Result<(MissionBrief, Self)> {
        for g in extra_goals {
            g.validate("the estimated goal")?;
        }
        let table = HeightTable::builtin()?.with_goals(extra_goals);
        let brief = MissionBrief::parse(brief, &table)?;
        let law = Self::from_brief(&brief, &Intrinsics::PAPER);
        Ok((brief, law))
    }

    /// The role the blind bit selects.
    pub fn role(&self) -> AerialRole {
        if self.blind {
            AerialRole::Blind
        } else {
            AerialRole::Searcher
        }
    }

    /// The nu-lowering rule: when a sweep of the area found nothing at 50% visible (or
    /// less), re-derive with nu lowered to 30%. Returns `None` when the rule does not apply
    /// (nu above 50%, or already at the floor).
    pub fn after_empty_sweep(&self, intrinsics: &Intrinsics) -> Option<Self> {
        let nu = self.inputs.visible_fraction;
        if nu <= paper::NU_LOWERING_AT + 1e-6 && nu > paper::NU_FLOOR + 1e-6 {
            Some(Self::derive(
                LawInputs {
                    visible_fraction: paper::NU_FLOOR,
                    ..self.inputs
                },
                intrinsics,
            ))
        } else {
            None
        }
    }

    /// The same law commanding the cruise altitude by `rule` (the scale-altitude
    /// ablation's a = R_max); re-derivations after it keep the rule.
    pub fn with_altitude_rule(&self, rule: AltitudeRule, intrinsics: &Intrinsics) -> Self {
        Self::derive(
            LawInputs {
                altitude_rule: rule,
                ..self.inputs
            },
            intrinsics,
        )
    }

    /// The same law with a measured overhead (for example the canopy top the UAV's depth
    /// camera measured in flight) in place of the brief's table value.
    pub fn with_measured_overhead(&self, overhead_m: f32, intrinsics: &Intrinsics) -> Self {
        Self::derive(
            LawInputs {
                overhead_m: Some(overhead_m),
                ..self.inputs
            },
            intrinsics,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(h: f32, nu: f32) -> ScaleLaw {
        ScaleLaw::derive(
            LawInputs {
                height_m: h,
                visible_fraction: nu,
                overhead_m: None,
                canopy: false,
                altitude_rule: AltitudeRule::Balanced,
            },
            &Intrinsics::PAPER,
        )
    }

    #[test]
    fn paper_r_max_numbers() {
        assert!((law(15.0, 1.0).r_max_m - 122.15).abs() < 0.1);
        assert!((law(1.7, 1.0).r_max_m - 13.84).abs() < 0.05);
        assert!((law(1.7, 0.55).r_max_m - 7.61).abs() < 0.05);
        assert!((law(1.7, 0.30).r_max_m - 4.15).abs() < 0.05);
    }

    #[test]
    fn altitude_spacing_and_ground_radius() {
        let church = law(15.0, 1.0);
        assert_eq!(church.altitude_m, 25.0);
        assert!((church.sweep_spacing_m - 91.6).abs() < 0.1);
        assert_eq!(church.ugv_sensing_radius_m, 15.0);
        let person = law(1.7, 1.0);
        assert!((person.balanced_altitude_m - 9.87).abs() < 0.05);
        assert!((person.sweep_spacing_m - 10.38).abs() < 0.05);
        let buried = law(1.7, 0.3);
        assert_eq!(buried.sweep_spacing_m, 4.0);
        assert_eq!(buried.altitude_m, 6.0);
        assert!(buried.blind);
    }

    #[test]
    fn blind_bit_from_the_law() {
        assert!(!law(15.0, 1.0).blind);
        assert!(!law(1.7, 1.0).blind);
        // 55% visible is resolvable at 6 m, but not above a 4 m collapsed house.
        assert!(!law(1.7, 0.55).blind);
        let over_house = ScaleLaw::derive(
            LawInputs {
                height_m: 1.7,
                visible_fraction: 0.55,
                overhead_m: Some(4.0),
                canopy: false,
                altitude_rule: AltitudeRule::Balanced,
            },
            &Intrinsics::PAPER,
        );
        assert_eq!(over_house.lowest_safe_altitude_m, 8.0);
        assert!(over_house.blind);
    }

    #[test]
    fn canopy_lift() {
        let hut = ScaleLaw::derive(
            LawInputs {
                height_m: 4.0,
                visible_fraction: 1.0,
                overhead_m: Some(24.0),
                canopy: true,
                altitude_rule: AltitudeRule::Balanced,
            },
            &Intrinsics::PAPER,
        );
        assert_eq!(hut.altitude_m, 28.0);
        assert!(!hut.blind);
        assert!((hut.camera_decline_rad.to_degrees() - 60.0).abs() < 1e-3);
    }

    /// The law never commands an altitude below its own lowest safe one (regression: the
    /// hiker brief commanded 9.9 m under a 24 m canopy, lowest safe 28 m).
    #[test]
    fn the_commanded_altitude_is_never_below_the_lowest_safe() {
        for (h, nu, overhead, canopy) in [
            (1.7, 1.0, Some(24.0), true),
            (4.0, 1.0, Some(30.0), true),
            (1.7, 0.5, Some(4.0), false),
            (15.0, 1.0, None, false),
            (1.7, 0.3, Some(40.0), false),
        ] {
            let law = ScaleLaw::derive(
                LawInputs {
                    height_m: h,
                    visible_fraction: nu,
                    overhead_m: overhead,
                    canopy,
                    altitude_rule: AltitudeRule::Balanced,
                },
                &Intrinsics::PAPER,
            );
            assert!(law.altitude_m >= law.lowest_safe_altitude_m, "{law:?}");
        }
        let (_, hiker) = ScaleLaw::from_text("Find the hiker lost under the dense forest canopy.")
            .expect("the hiker brief parses");
        assert_eq!(hiker.altitude_m, 28.0);
        assert!(hiker.blind);
    }

    #[test]
    fn nu_lowering() {
        let half = law(1.7, 0.5);
        let lowered = half.after_empty_sweep(&Intrinsics::PAPER).unwrap();
        assert!((lowered.inputs.visible_fraction - 0.3).abs() < 1e-6);
        assert!(lowered.r_max_m < half.r_max_m);
        assert!(lowered.after_empty_sweep(&Intrinsics::PAPER).is_none());
        assert!(law(1.7, 1.0)
            .after_empty_sweep(&Intrinsics::PAPER)
            .is_none());
    }

    #[test]
    fn briefs_of_every_tier() {
        let cases = [
            ("Find the church.", false),
            ("Find the person standing in the open field.", false),
            ("Find the hut in the forest.", false),
            ("Find the person trapped in the collapsed house.", true),
            ("Find the 4 workers trapped in and around the collapsed warehouse.", true),
            ("Find the hiker lost in the dense forest.", true),
            (
                "Find the farmer: they are inside the farmhouse, in the open barn, or behind the shed.",
                true,
            ),
        ];
        for (text, blind) in cases {
            let (_, law) = ScaleLaw::from_text(text).unwrap();
            assert_eq!(law.blind, blind, "{text}: {law:?}");
        }
    }
}
