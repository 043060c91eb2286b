//! How a mission ended ([`Outcome`]): co-arrival success (the paper's metric), and beside
//! it the team's own claim. Its JSON, field by field, is documented in docs/OUTCOME.md; the
//! format carries its version ([`OUTCOME_FORMAT_VERSION`]).

use serde::{Deserialize, Serialize};

use crate::mission::claim::Claims;
use crate::mission::failure::FailureCause;

/// The version of the [`Outcome`] format this build writes: 2 added the team's claim
/// (`declared`, `false_declarations`, `mission_complete_messages`, `identified`), 3 a
/// failure's cause (`failure_cause`), 4 scores gate (iv) as a declaration and names a
/// building within the arrival radius of its footprint (docs/OUTCOME.md).
pub const OUTCOME_FORMAT_VERSION: u32 = 4;

/// The format version of an outcome written without one (before the claim was scored).
fn format_1() -> u32 {
    1
}

/// How a mission ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The format's version, [`OUTCOME_FORMAT_VERSION`] when written by this build (1 when
    /// read from an outcome without one).
    #[serde(default = "format_1")]
    pub format_version: u32,
    /// Both robots held the primary victim's radii for the dwell within the budget.
    pub success: bool,
    /// T*, the time the dwell completed, seconds.
    pub t_star_s: Option<f32>,
    /// Mission time at the end, seconds.
    pub ended_s: f32,
    /// Final planar distance of the UAV to the primary victim, metres.
    pub uav_distance_m: f32,
    /// Final planar distance of the UGV, metres.
    pub ugv_distance_m: f32,
    /// Every victim co-arrived at, in order.
    pub victims_found: Vec<u32>,
    /// A success in which, by T*, the team had declared a true target: gate condition (iv)
    /// held at a site naming one, or a [MISSION COMPLETE] named one (within the UGV's
    /// arrival radius of its position, or of a building target's footprint).
    #[serde(default)]
    pub declared: bool,
    /// [MISSION COMPLETE] messages, to the mission's end, naming no true target (or no
    /// point).
    #[serde(default)]
    pub false_declarations: u32,
    /// Every [MISSION COMPLETE] message, to the mission's end, by either robot.
    #[serde(default)]
    pub mission_complete_messages: u32,
    /// An arrival gate passed at a site naming a true target, by T* (by the end, without
    /// success).
    #[serde(default)]
    pub identified: bool,
    /// Why a mission without success failed, the furthest stage it reached ([`FailureCause`]);
    /// none for a success (and in formats before 3).
    #[serde(default)]
    pub failure_cause: Option<FailureCause>,
}

impl Outcome {
    /// The outcome at `ended_s` with `success` and the team's `claims` so far, with no
    /// distances or victims yet.
    pub(crate) fn scored(success: bool, ended_s: f32, claims: &Claims) -> Self {
        Self {
            format_version: OUTCOME_FORMAT_VERSION,
            success,
            t_star_s: success.then_some(ended_s),
            ended_s,
            uav_distance_m: f32::NAN,
            ugv_distance_m: f32::NAN,
            victims_found: Vec::new(),
            declared: success && claims.first_true_declaration_s.is_some(),
            false_declarations: claims.false_declarations,
            mission_complete_messages: claims.messages,
            identified: claims.identified_s.is_some(),
            failure_cause: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An outcome written before the claim was scored reads back as format 1, with no
    /// claim; this build writes format 2 with every field.
    #[test]
    fn an_outcome_without_a_version_reads_as_format_1() {
        let v1 = r#"{"success":true,"t_star_s":12.5,"ended_s":12.5,"uav_distance_m":1.0,"ugv_distance_m":2.0,"victims_found":[3]}"#;
        let Ok(old) = serde_json::from_str::<Outcome>(v1) else {
            panic!("format 1 does not read");
        };
        assert_eq!(old.format_version, 1);
        assert!(old.success && !old.declared && !old.identified);
        let new = Outcome::scored(true, 12.5, &Claims::default());
        let Ok(json) = serde_json::to_value(&new) else {
            panic!("no json");
        };
        assert_eq!(json["format_version"], OUTCOME_FORMAT_VERSION);
        for field in [
            "declared",
            "false_declarations",
            "mission_complete_messages",
            "identified",
        ] {
            assert!(json.get(field).is_some(), "{field}: {json}");
        }
    }
}
