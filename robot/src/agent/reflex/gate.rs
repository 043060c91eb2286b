//! The arrival gate (paper, Sec. "Arrival Gate"): a robot commits to a site only when
//! (i) it is within its arrival radius, (ii) close-range rays from at least two poses
//! support the site, and (iii) the verifier, asked about it, has not rejected it (its last
//! answer is a confirmation or unsure). Condition (iv), the partner within its radius of
//! the site ([`partner_on_station`]), is checked by the hold, which then declares
//! [MISSION COMPLETE].
//!
//! [`arrival_gate`] is a pure function of what the robot knows; the investigation reads
//! the belief into a [`CloseEvidence`] and acts on the [`GateDecision`].

use glam::{Vec2, Vec3};

use crate::agent::tuning::{
    DECLARE_CONFIRMATIONS, GATE_MAX_REJECTIONS, GATE_POSE_SEPARATION_M, VERIFY_HEIGHT_M,
};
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
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Verdicts {
    /// Confirmations so far.
    pub confirmed: u32,
    /// Rejections so far.
    pub rejected: u32,
    /// Rejections from distinct poses (see [`Verdicts::count`]): what giving a site up
    /// counts ([`Verdicts::exhausted`]).
    pub rejected_views: u32,
    /// The latest answer so far (this tick's, if one came), if any.
    pub last: Option<Verdict>,
    /// Where the robot stood for the last rejection counted, world x and y.
    pub rejected_from_m: Option<Vec2>,
}

impl Verdicts {
    /// Condition (iii): the verifier has been asked and has not rejected the site: its
    /// last answer is a confirmation or unsure.
    pub fn not_rejected(&self) -> bool {
        matches!(self.last, Some(Verdict::Confirmed | Verdict::Unsure))
    }

    /// Enough to declare [MISSION COMPLETE] on: [`DECLARE_CONFIRMATIONS`] confirmations
    /// from this robot's own verifier, more than its rejections (a verifier fooled now and
    /// then is rarely fooled twice).
    pub fn declarable(&self) -> bool {
        self.confirmed >= DECLARE_CONFIRMATIONS && self.confirmed > self.rejected
    }

    /// Counts one answer, if one came, from a robot standing at `at_m`. A rejection is a
    /// new view only from a pose at least [`GATE_POSE_SEPARATION_M`] from the last one
    /// counted so: a view that did not show the goal, asked again from the same place, is
    /// the same view (behind a wall it stays hidden), not fresh grounds to give the site
    /// up. Every rejection still counts against a declaration ([`Verdicts::declarable`])
    /// and stands as the last answer (condition iii).
    pub fn count(&mut self, verdict: Option<Verdict>, view_from_m: Option<Vec2>) {
        match verdict {
            Some(Verdict::Confirmed) => self.confirmed += 1,
            Some(Verdict::Rejected) => {
                self.rejected += 1;
                let new_view = view_from_m.filter(|at| {
                    self.rejected_from_m
                        .is_none_or(|p| p.distance(*at) >= GATE_POSE_SEPARATION_M)
                });
                if let Some(at_m) = new_view {
                    self.rejected_views += 1;
                    self.rejected_from_m = Some(at_m);
                }
            }
            _ => {}
        }
        self.last = verdict.or(self.last);
    }

    /// The verifier has rejected the site from [`GATE_MAX_REJECTIONS`] views and never
    /// confirmed it.
    pub fn exhausted(&self) -> bool {
        self.rejected_views >= GATE_MAX_REJECTIONS && self.confirmed == 0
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
    if evidence.support && verdicts.not_rejected() {
        GateDecision::Pass
    } else if evidence.any_ray {
        GateDecision::Ask {
            exhausted: verdicts.exhausted(),
        }
    } else {
        GateDecision::Wait
    }
}

/// The gate of the ablation without it ([`Ablation::NoCommitGate`](crate::agent::Ablation)):
/// condition (i) alone, a commitment on arrival whatever the evidence.
pub fn ablated_gate(dist_m: f32, radius_m: f32) -> GateDecision {
    if dist_m > radius_m {
        GateDecision::Outside
    } else {
        GateDecision::Pass
    }
}

/// Condition (iv), for mission completion: the partner, last heard at `partner_m`, is
/// within its arrival radius `radius_m` of the held site. The hold then declares
/// [MISSION COMPLETE]. (The dwell of the success criterion is the scorer's, not the team's.)
pub fn partner_on_station(partner_m: Option<Vec2>, site_m: Vec2, radius_m: f32) -> bool {
    partner_m.is_some_and(|p| p.distance(site_m) <= radius_m)
}

/// The point the verifier is asked about at `site_m` (and that the robot's frame must show
/// for an answer to count): [`VERIFY_HEIGHT_M`] over the site.
pub fn verify_point(site_m: Vec2) -> Vec3 {
    site_m.extend(VERIFY_HEIGHT_M)
}

/// The log's words for a passed gate.
pub const PASSED: &str = "within radius, close support from two poses, verifier did not reject";
/// The log's words for the ablated gate's pass.
pub const PASSED_ABLATED: &str = "within radius (commit gate ablated)";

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
        last: Some(Verdict::Confirmed),
        rejected_views: 0,
        rejected_from_m: None,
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
    fn condition_iii_the_verifier_has_not_rejected_it() {
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, CONFIRMED),
            GateDecision::Pass
        );
        let never = Verdicts::default();
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, never),
            GateDecision::Ask { exhausted: false },
            "the verifier must have been asked"
        );
        // Unsure is not a rejection (regression: a confirmation was required).
        let unsure = Verdicts {
            last: Some(Verdict::Unsure),
            ..never
        };
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, unsure),
            GateDecision::Pass
        );
        let rejected_last = Verdicts {
            confirmed: 2,
            rejected: 1,
            last: Some(Verdict::Rejected),
            rejected_views: 0,
            rejected_from_m: None,
        };
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, rejected_last),
            GateDecision::Ask { exhausted: false },
            "the last answer a rejection"
        );
        let confirmed_since = Verdicts {
            last: Some(Verdict::Confirmed),
            ..rejected_last
        };
        assert_eq!(
            arrival_gate(1.0, 5.0, || SUPPORTED, confirmed_since),
            GateDecision::Pass
        );
    }

    /// The team declares [MISSION COMPLETE] only on its own repeated confirmation.
    #[test]
    fn a_declaration_needs_two_own_confirmations_and_more_than_rejections() {
        let v = |confirmed, rejected| Verdicts {
            confirmed,
            rejected,
            last: None,
            rejected_views: 0,
            rejected_from_m: None,
        };
        assert!(!v(1, 0).declarable());
        assert!(v(2, 0).declarable());
        assert!(!v(2, 2).declarable());
        assert!(v(3, 1).declarable());
    }

    #[test]
    fn condition_iv_the_partner_within_its_radius_of_the_site() {
        let site = Vec2::new(10.0, 0.0);
        assert!(partner_on_station(Some(Vec2::new(15.0, 0.0)), site, 5.0));
        assert!(!partner_on_station(Some(Vec2::new(15.1, 0.0)), site, 5.0));
        assert!(!partner_on_station(None, site, 5.0), "partner never heard");
    }

    #[test]
    fn a_site_rejected_three_times_and_never_confirmed_is_exhausted() {
        let twice = Verdicts {
            confirmed: 0,
            rejected: 2,
            last: Some(Verdict::Rejected),
            rejected_views: 2,
            rejected_from_m: None,
        };
        let ask = |v| arrival_gate(1.0, 5.0, || SUPPORTED, v);
        assert_eq!(ask(twice), GateDecision::Ask { exhausted: false });
        let thrice = Verdicts {
            rejected: 3,
            rejected_views: 3,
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

    /// Regression (lite disaster seed 1): a UGV asked three times in five seconds from one
    /// spot beside the rubble, the person hidden from there, gave the true site up.
    #[test]
    fn rejections_count_once_per_pose() {
        let mut v = Verdicts::default();
        let spot = Vec2::new(2.0, 3.0);
        for _ in 0..3 {
            v.count(Some(Verdict::Rejected), Some(spot));
        }
        assert_eq!(v.rejected_views, 1, "the same view asked again");
        assert_eq!(v.rejected, 3, "each still counts against a declaration");
        assert_eq!(v.last, Some(Verdict::Rejected));
        assert!(
            !v.not_rejected(),
            "the last answer still blocks condition (iii)"
        );
        let near = spot + Vec2::new(0.5 * GATE_POSE_SEPARATION_M, 0.0);
        v.count(Some(Verdict::Rejected), Some(near));
        assert_eq!(v.rejected_views, 1);
        let moved = spot + Vec2::new(1.1 * GATE_POSE_SEPARATION_M, 0.0);
        v.count(Some(Verdict::Rejected), Some(moved));
        v.count(Some(Verdict::Rejected), Some(spot));
        assert_eq!(
            v.rejected_views, 3,
            "three views, each a step from the one before"
        );
        assert!(v.exhausted());
        v.count(Some(Verdict::Confirmed), Some(spot));
        v.count(Some(Verdict::Confirmed), Some(spot));
        assert_eq!(v.confirmed, 2, "confirmations count from any pose");
    }
}
