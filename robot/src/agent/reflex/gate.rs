//! The arrival gate (paper, Sec. "Arrival Gate"): a robot commits to a site only when
//! (i) it is within its arrival radius, (ii) close-range rays from at least two poses
//! support the site, and (iii) the verifier has confirmed it and not since rejected it.
//! Condition (iv), co-arrival with the partner for the dwell ([`co_arrived`]), is checked
//! by the hold, which then declares [MISSION COMPLETE].
//!
//! [`arrival_gate`] is a pure function of what the robot knows; the investigation reads
//! the belief into a [`CloseEvidence`] and acts on the [`GateDecision`].

use glam::Vec2;

use crate::agent::tuning::GATE_MAX_REJECTIONS;
use crate::belief::RayTracker;
use crate::paper;
use crate::perception::Verdict;

/// Close-range goal evidence at a site (condition ii), read from the ray tracker.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CloseEvidence {
    /// A track at the site has close rays from two poses at least the gate's separation
    /// apart since the investigation began (condition ii).
    pub support: bool,
    /// A track at the site has any close ray: worth asking the verifier about.
    pub any_ray: bool,
}

impl CloseEvidence {
    /// The evidence at `site_m` from rays within `range_m`, since `since_s`, from poses at
    /// least `min_apart_m` apart.
    pub fn read(
        tracks: &RayTracker,
        site_m: Vec2,
        range_m: f32,
        since_s: f32,
        min_apart_m: f32,
    ) -> Self {
        let near = || tracks.tracks_near(site_m, paper::VETO_EVIDENCE_RADIUS_M);
        Self {
            support: near().any(|tr| tr.close_support(range_m, since_s, min_apart_m)),
            any_ray: near().any(|tr| tr.close_rays(range_m).next().is_some()),
        }
    }
}

/// The verifier's answers about the site under investigation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Verdicts {
    /// Confirmations so far.
    pub confirmed: u32,
    /// Rejections so far.
    pub rejected: u32,
    /// This tick's answer, if one came.
    pub latest: Option<Verdict>,
}

impl Verdicts {
    /// Condition (iii): confirmed, and not rejected since (this tick).
    pub fn verified(&self) -> bool {
        self.confirmed > 0 && self.latest != Some(Verdict::Rejected)
    }

    /// The verifier has rejected the site [`GATE_MAX_REJECTIONS`] times and never confirmed.
    pub fn exhausted(&self) -> bool {
        self.rejected >= GATE_MAX_REJECTIONS && self.confirmed == 0
    }
}

/// What the gate decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GateDecision {
    /// (i) fails: not yet within the arrival radius.
    Outside,
    /// All of (i)-(iii) hold: commit (hold and announce [CONVERGE]).
    Pass,
    /// Within the radius with close evidence but not (ii) and (iii) together: ask the
    /// verifier about the site; `exhausted` when it has rejected it too often (give up).
    Ask {
        /// The verifier has rejected the site [`GATE_MAX_REJECTIONS`] times, never confirming.
        exhausted: bool,
    },
    /// Within the radius but no close ray yet: keep looking.
    Wait,
}

/// The arrival gate for a robot `dist_m` from the site with arrival radius `radius_m`.
/// `evidence` is read only within the radius.
pub fn arrival_gate(
    dist_m: f32,
    radius_m: f32,
    evidence: impl FnOnce() -> CloseEvidence,
    verdicts: Verdicts,
) -> GateDecision {
    if dist_m > radius_m {
        return GateDecision::Outside;
    }
    let evidence = evidence();
    if evidence.support && verdicts.verified() {
        GateDecision::Pass
    } else if evidence.any_ray {
        GateDecision::Ask {
            exhausted: verdicts.exhausted(),
        }
    } else {
        GateDecision::Wait
    }
}

/// Condition (iv), co-arrival: the partner has been within its arrival radius of the held
/// site (since `partner_close_since_s`) for the dwell [`paper::DWELL_S`] at `t_s`. The
/// hold then declares [MISSION COMPLETE].
pub fn co_arrived(partner_close_since_s: Option<f32>, t_s: f32) -> bool {
    partner_close_since_s.is_some_and(|s| t_s - s >= paper::DWELL_S)
}

/// The log's words for a passed gate.
pub const PASSED: &str = "within radius, close support from two poses, verifier confirmed";

#[cfg(test)]
mod tests {
    use super::*;

    const SUPPORTED: CloseEvidence = CloseEvidence {
        support: true,
        any_ray: true,
    };
    const CONFIRMED: Verdicts = Verdicts {
        confirmed: 1,
        rejected: 0,
        latest: None,
    };

    #[test]
    fn condition_i_within_the_arrival_radius() {
        assert_eq!(
            arrival_gate(4.9, 5.0, || SUPPORTED, CONFIRMED),
            GateDecision::Pass
        );
        assert_eq!(
            arrival_gate(5.0, 5.0, || SUPPORTED, CONFIRMED),
            GateDecision::Pass
        );
        // Outside, the evidence is not even read.
        let unread = || -> CloseEvidence { panic!("read outside the radius") };
        assert_eq!(
            arrival_gate(5.1, 5.0, unread, CONFIRMED),
            GateDecision::Outside
        );
    }

    #[test]
    fn condition_ii_close_support_from_two_poses() {
        let one_pose = CloseEvidence {
            support: false,
            any_ray: true,
        };
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, CONFIRMED),
            GateDecision::Pass
        );
        assert_eq!(
            arrival_gate(1.0, 5.0, || one_pose, CONFIRMED),
            GateDecision::Ask { exhausted: false }
        );
        assert_eq!(
            arrival_gate(1.0, 5.0, CloseEvidence::default, CONFIRMED),
            GateDecision::Wait
        );
    }

    #[test]
    fn condition_iii_verifier_confirmed_and_not_since_rejected() {
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, CONFIRMED),
            GateDecision::Pass
        );
        let never = Verdicts::default();
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, never),
            GateDecision::Ask { exhausted: false }
        );
        let rejected_now = Verdicts {
            confirmed: 2,
            rejected: 1,
            latest: Some(Verdict::Rejected),
        };
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, rejected_now),
            GateDecision::Ask { exhausted: false }
        );
        let rejected_before = Verdicts {
            latest: Some(Verdict::Confirmed),
            ..rejected_now
        };
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, rejected_before),
            GateDecision::Pass
        );
    }

    #[test]
    fn condition_iv_co_arrival_for_the_dwell() {
        assert!(co_arrived(Some(100.0), 100.0 + paper::DWELL_S));
        assert!(
            !co_arrived(Some(100.0), 99.0 + paper::DWELL_S),
            "not yet the dwell"
        );
        assert!(!co_arrived(None, 1000.0), "partner not on station");
    }

    #[test]
    fn a_site_rejected_three_times_and_never_confirmed_is_exhausted() {
        let twice = Verdicts {
            confirmed: 0,
            rejected: 2,
            latest: Some(Verdict::Rejected),
        };
        let ask = |v| arrival_gate(1.0, 5.0, || SUPPORTED, v);
        assert_eq!(ask(twice), GateDecision::Ask { exhausted: false });
        let thrice = Verdicts {
            rejected: 3,
            ..twice
        };
        assert_eq!(ask(thrice), GateDecision::Ask { exhausted: true });
        // One confirmation keeps it alive.
        let confirmed_once = Verdicts {
            confirmed: 1,
            ..thrice
        };
        assert_eq!(ask(confirmed_once), GateDecision::Ask { exhausted: false });
    }
}
