//! The hold's vetoes (paper, Sec. "Committed Hold"): a committed hold is released when
//! (1) the partner has been co-located for 20 s without success, (2) nothing was detected
//! for 30 s after the robot faced the site twice, or (3) the hold clock reaches its cap.
//! [`veto`] is a pure function; the hold acts on the [`Veto`] it returns.

use crate::agent::tuning::HOLD_CAP_S;
use crate::paper;

/// Why a hold is released.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Veto {
    /// Veto 1: the partner has been on station [`paper::VETO_COLOCATED_S`] and the
    /// episode goes on (a success would have ended it: the one implicit feedback the paper
    /// allows the robots).
    PartnerColocated,
    /// The hold clock reached [`HOLD_CAP_S`].
    ClockCap,
    /// Veto 2: no fresh goal ray at the site for [`paper::VETO_NOTHING_S`] after facing it
    /// twice.
    NothingDetected,
}

impl Veto {
    /// The words in the event log and the [NOT FOUND] message.
    pub fn reason(self) -> &'static str {
        match self {
            Veto::PartnerColocated => "partner co-located 20 s without success",
            Veto::ClockCap => "hold clock cap",
            Veto::NothingDetected => "nothing detected for 30 s after facing the site twice",
        }
    }
}

impl std::fmt::Display for Veto {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.reason())
    }
}

/// What the vetoes read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VetoInputs {
    /// Sim time, seconds.
    pub t_s: f32,
    /// When the hold (or its latest side) began, seconds.
    pub hold_since_s: f32,
    /// Since when the partner has been within its arrival radius of the site, seconds.
    pub partner_close_since_s: Option<f32>,
    /// How often the robot has turned to face the site.
    pub faces: u32,
    /// Goal rays at the site in the last [`paper::VETO_NOTHING_S`].
    pub fresh_rays: usize,
}

/// The first veto that applies, in the order co-location, clock cap, nothing detected.
pub fn veto(v: &VetoInputs) -> Option<Veto> {
    if v.partner_close_since_s
        .is_some_and(|s| v.t_s - s >= paper::VETO_COLOCATED_S)
    {
        Some(Veto::PartnerColocated)
    } else if v.t_s - v.hold_since_s >= HOLD_CAP_S {
        Some(Veto::ClockCap)
    } else if v.t_s - v.hold_since_s >= paper::VETO_NOTHING_S && v.faces >= 2 && v.fresh_rays == 0 {
        Some(Veto::NothingDetected)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hold that began at 100 s, faced twice, with a fresh ray and no partner.
    fn holding(t_s: f32) -> VetoInputs {
        VetoInputs {
            t_s,
            hold_since_s: 100.0,
            partner_close_since_s: None,
            faces: 2,
            fresh_rays: 1,
        }
    }

    #[test]
    fn veto_1_partner_co_located_20_s() {
        let at = |since| VetoInputs {
            partner_close_since_s: Some(since),
            ..holding(130.0)
        };
        assert_eq!(veto(&at(110.0)), Some(Veto::PartnerColocated));
        assert_eq!(veto(&at(110.5)), None);
        assert_eq!(veto(&holding(130.0)), None);
    }

    #[test]
    fn veto_2_nothing_detected_after_facing_twice() {
        let quiet = |t_s, faces| VetoInputs {
            faces,
            fresh_rays: 0,
            ..holding(t_s)
        };
        assert_eq!(veto(&quiet(130.0, 2)), Some(Veto::NothingDetected));
        assert_eq!(veto(&quiet(129.0, 2)), None, "before 30 s");
        assert_eq!(veto(&quiet(130.0, 1)), None, "faced only once");
        assert_eq!(veto(&holding(130.0)), None, "a fresh ray");
    }

    #[test]
    fn veto_3_hold_clock_cap() {
        assert_eq!(veto(&holding(100.0 + HOLD_CAP_S)), Some(Veto::ClockCap));
        assert_eq!(veto(&holding(99.0 + HOLD_CAP_S)), None);
    }

    #[test]
    fn co_location_outranks_the_others_and_the_words_are_the_logs() {
        let all = VetoInputs {
            partner_close_since_s: Some(0.0),
            faces: 2,
            fresh_rays: 0,
            ..holding(100.0 + HOLD_CAP_S)
        };
        assert_eq!(veto(&all), Some(Veto::PartnerColocated));
        assert_eq!(
            Veto::PartnerColocated.to_string(),
            "partner co-located 20 s without success"
        );
        assert_eq!(Veto::ClockCap.to_string(), "hold clock cap");
    }
}
