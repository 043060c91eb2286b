//! Lead investigation (paper, Sec. "Lead Investigation"): approach the site, re-estimate it
//! from the track there, micro-orbit for pose diversity, pass the arrival gate or give the
//! site up (the 75 s refine window, a lead never reached, a sighting that did not recur, a
//! full orbit that saw nothing), and [HELP] once per site when the UGV cannot get there.

use glam::Vec2;

use super::gate::{self, arrival_gate, CloseEvidence, GateDecision, Verdicts};
use super::hold::start_hold;
use super::{ReflexCtx, Step};
use crate::agent::comms::VLM_CONFIRMED;
use crate::agent::leads::{Candidate, LabelKey, Source};
use crate::agent::me::Me;
use crate::agent::tuning::{
    APPROACH_REACHED_M, APPROACH_TURN_STEP_RAD, CLOSE_SIGHTING_M, CONVERGE_HOLD_FRACTION,
    CONVERGE_TIMEOUT_S, GATE_CLOSE_RANGE_UGV_M, GATE_POSE_SEPARATION_M, HELP_AFTER_STALLS,
    HELP_RETRY_FRACTION, LEAD_TIMEOUT_S, ORBIT_SIGHTING_MARGIN_M, SIGHTING_RECUR_S,
    UAV_ORBIT_PERIOD_S, UAV_ORBIT_RADIUS_M, UAV_ORBIT_START_M, UAV_ORBIT_STEP_RAD,
    UGV_ORBIT_PERIOD_S, UGV_ORBIT_RADIUS_M, UGV_ORBIT_STEP_RAD, UGV_TRIAGE_ORBIT_RADIUS_M,
};
use crate::agent::{Ablation, AgentEvent};
use crate::belief::RayTracker;
use crate::paper;
use crate::perception::Verdict;
use crate::protocol::Tag;
use crate::scale_law::ScaleLaw;

/// Why a lead is given up (or [HELP] asked for it). The words are the log's and the
/// message's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Why {
    /// The route stalled [`HELP_AFTER_STALLS`] times on the way in.
    RouteStalledTwice,
    /// The verifier rejected the site from
    /// [`GATE_MAX_REJECTIONS`](crate::agent::tuning::GATE_MAX_REJECTIONS) views, never
    /// confirming.
    VerifierRejected,
    /// The site was not reached within [`LEAD_TIMEOUT_S`].
    NeverReached,
    /// The refine window ([`paper::REFINE_WINDOW_S`]) after arrival expired.
    RefineWindowExpired,
    /// An own sighting brought no fresh ray on site after a rejection.
    SightingDidNotRecur,
    /// A full orbit of the site saw nothing of the goal.
    OrbitSawNothing,
}

impl Why {
    /// The words in the event log and the message.
    pub fn words(self) -> &'static str {
        match self {
            Why::RouteStalledTwice => "the route stalled twice",
            Why::VerifierRejected => "the verifier rejected it three times",
            Why::NeverReached => "could not reach the site",
            Why::RefineWindowExpired => "the refine window expired",
            Why::SightingDidNotRecur => "the sighting did not recur on site",
            Why::OrbitSawNothing => "a full orbit saw nothing of the goal",
        }
    }
}

impl std::fmt::Display for Why {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.words())
    }
}

/// The sites this UGV asked [HELP] for (once per site).
#[derive(Clone, Debug, Default)]
pub(crate) struct HelpLog {
    asked: Vec<Vec2>,
}

impl HelpLog {
    /// Whether this robot may ask a blind UAV partner for a route to `site` (not while the
    /// partner is silent: no [GUIDE] would come).
    pub fn may_ask(&self, me: &Me<'_>, law: &ScaleLaw, site: Vec2) -> bool {
        me.is_ugv()
            && law.blind
            && me.air_role_switch()
            && !me.partner_silent
            && !self
                .asked
                .iter()
                .any(|h| h.distance(site) < paper::TRIAGE_GRID_M)
    }
}

/// A lead under investigation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Investigation {
    /// The site, re-estimated from the track there.
    pub site_m: Vec2,
    source: Source,
    label: Option<LabelKey>,
    started_s: f32,
    arrived_s: Option<f32>,
    closest_m: f32,
    orbit_angle_rad: f32,
    orbited_rad: f32,
    next_orbit_s: f32,
    /// The verifier's answers about the site.
    verdicts: Verdicts,
    stalls: u32,
    /// Turn of the approach bearing away from the straight line in, radians (grows while
    /// the route parks the UGV short: come in from another side).
    approach_turn_rad: f32,
    /// Where the robot stood when it last asked the verifier (the answer's view).
    asked_from_m: Option<Vec2>,
    /// The partner's own verifier confirmed the lead (kept if it is put back).
    vlm_confirmed: bool,
}

impl Investigation {
    /// Starts investigating `lead` at `me`'s time and place.
    pub fn new(lead: Candidate, me: &Me<'_>) -> Self {
        Self {
            site_m: lead.site_m,
            source: lead.source,
            label: lead.label,
            started_s: me.t_s,
            arrived_s: None,
            closest_m: f32::INFINITY,
            orbit_angle_rad: (me.at_m - lead.site_m).to_angle(),
            orbited_rad: 0.0,
            next_orbit_s: me.t_s,
            verdicts: Verdicts::default(),
            stalls: 0,
            approach_turn_rad: 0.0,
            asked_from_m: None,
            vlm_confirmed: lead.vlm_confirmed,
        }
    }

    /// Whether this is the approach to a partner's [CONVERGE].
    pub fn is_converge(&self) -> bool {
        self.source == Source::Converge
    }

    /// One tick of the investigation.
    pub fn step(mut self, cx: &mut ReflexCtx<'_>, law: &ScaleLaw, help: &mut HelpLog) -> Step {
        let me = cx.me;
        // A partner's verified site is kept; an own lead follows its track.
        if self.source != Source::Converge {
            let rays = &cx.belief.rays;
            let radius = paper::VETO_EVIDENCE_RADIUS_M;
            let re = re_estimated_site(rays, self.site_m, radius, None);
            self.site_m = re.unwrap_or(self.site_m);
            // A triaged container whose site now has a goal track of the robot's own is
            // a sighting from here on: its clocks (the refine window) start again.
            if let (Source::Triage, Some(site)) = (self.source, re) {
                cx.said.event(AgentEvent::LeadTaken {
                    site_m: site,
                    source: Source::Own.name().into(),
                });
                self = Investigation::new(Candidate::plain(site, Source::Own), &me);
            }
        }
        if let Some(step) = self.preempted_by_sighting(cx, law, help) {
            return step;
        }
        let dist = me.at_m.distance(self.site_m);
        self.closest_m = self.closest_m.min(dist);
        // Parked short of the approach point: as good as a stall (the site is walled in).
        if me.stalled || (cx.parked_short && dist > APPROACH_REACHED_M) {
            self.stalls += 1;
            if self.stalls == HELP_AFTER_STALLS
                && dist > paper::UNREACHED_RADIUS_M
                && help.may_ask(&me, law, self.site_m)
            {
                return self.ask_help(cx, help, Why::RouteStalledTwice);
            }
        }
        let radius = me.arrival_radius_m();
        if dist <= radius && self.arrived_s.is_none() {
            self.arrived_s = Some(me.t_s);
        }
        // The verifier's answer about the frame the request was made on (one that showed
        // the site: the robot asks only then), if it was about this site. A rejection asked
        // from outside the arrival radius is not a view for giving the site up (an
        // approach from 10 m would count a view a tick, all from one bearing).
        let verdict = cx.verdict_about(self.site_m);
        let asked_from = self.asked_from_m.unwrap_or(me.at_m);
        let view = (asked_from.distance(self.site_m) <= radius).then_some(asked_from);
        self.verdicts.count(verdict, view);
        let first_confirmation =
            verdict == Some(Verdict::Confirmed) && self.verdicts.confirmed == 1;
        if first_confirmation && me.is_uav() && self.source == Source::Own {
            self.tell_confirmed(cx);
        }
        // Parked short on the way in: come in from another side. (Where a blind HEROIC UAV
        // can guide, a stall asks it for a route instead; a [CONVERGE] is always worth it.
        // Baselines and the role-switch ablation have no guide, so they turn.)
        let guide_may_come = law.blind && me.air_role_switch();
        if cx.parked_short && (self.source == Source::Converge || !guide_may_come) {
            self.approach_turn_rad += APPROACH_TURN_STEP_RAD;
        }
        // A partner's verified arrival is trusted: go and hold, within a time limit.
        if self.source == Source::Converge {
            if dist <= CONVERGE_HOLD_FRACTION * radius {
                return start_hold(self.site_m, &me, cx.said, None);
            }
            if me.t_s - self.started_s > CONVERGE_TIMEOUT_S {
                return self.give_up(cx, law, help, Why::NeverReached);
            }
            let target = approach(&me, self.site_m, self.approach_turn_rad);
            return Step::to(super::Mode::Investigate(self), target);
        }
        if let Some(step) = self.gate(cx, law, help, dist, radius) {
            return step;
        }
        if let Some(step) = self.windows(cx, law, help) {
            return step;
        }
        self.motion(cx, law, help, dist)
    }

    /// On the way to a site with no close goal evidence of the robot's own (a triaged
    /// container, a partner's lead, a far sighting), a close sighting of the goal
    /// elsewhere is investigated first; a lead of the partner's waits at the head of the
    /// queue. (A [CONVERGE] is a verified arrival: it is not pre-empted.)
    fn preempted_by_sighting(
        &self,
        cx: &mut ReflexCtx<'_>,
        law: &ScaleLaw,
        help: &mut HelpLog,
    ) -> Option<Step> {
        if self.source == Source::Converge {
            return None;
        }
        let radius = paper::VETO_EVIDENCE_RADIUS_M;
        let rays = &cx.belief.rays;
        let evidence_here = rays
            .tracks_near(self.site_m, radius)
            .any(|tr| tr.close_rays(CLOSE_SIGHTING_M).next().is_some());
        if evidence_here {
            return None;
        }
        let site = cx
            .leads
            .close_sighting_away_from(&cx.me, cx.belief, self.site_m, radius)?;
        if self.source != Source::Own {
            cx.leads.requeue(Candidate {
                site_m: self.site_m,
                source: self.source,
                label: self.label,
                vlm_confirmed: self.vlm_confirmed,
            });
        }
        cx.said.event(AgentEvent::LeadTaken {
            site_m: site,
            source: Source::Own.name().into(),
        });
        let lead = Candidate::plain(site, Source::Own);
        let mut step = Investigation::new(lead, &cx.me).step(cx, law, help);
        // The pre-empted lead's [GUIDE] route is not the way to the sighting.
        step.intent.gave_up = true;
        Some(step)
    }

    /// The arrival gate ([`gate`]): a pass starts the hold; close evidence asks the verifier.
    fn gate(
        &mut self,
        cx: &mut ReflexCtx<'_>,
        law: &ScaleLaw,
        help: &mut HelpLog,
        dist: f32,
        radius: f32,
    ) -> Option<Step> {
        let range = if cx.me.is_uav() {
            law.r_max_m.max(radius)
        } else {
            GATE_CLOSE_RANGE_UGV_M
        };
        let (site, since) = (self.site_m, self.started_s);
        let rays = &cx.belief.rays;
        let evidence = || CloseEvidence::read(rays, site, range, since, GATE_POSE_SEPARATION_M);
        let ablated = cx.me.setup.ablated(Ablation::NoCommitGate);
        let decision = if ablated {
            gate::ablated_gate(dist, radius)
        } else {
            arrival_gate(dist, radius, evidence, self.verdicts)
        };
        match decision {
            GateDecision::Pass => {
                let reason = if ablated {
                    gate::PASSED_ABLATED
                } else {
                    gate::PASSED
                };
                cx.said.event(AgentEvent::Gate {
                    site_m: site,
                    passed: true,
                    reason: reason.into(),
                });
                Some(start_hold(site, &cx.me, cx.said, Some(self.verdicts)))
            }
            GateDecision::Ask { exhausted } => {
                // The verifier looks at the robot's own frame: ask only when the site is in it.
                let point = gate::verify_point(site);
                if cx.me.in_view(point) {
                    cx.said.verify_at = Some(point);
                    self.asked_from_m = Some(cx.me.at_m);
                }
                exhausted.then(|| self.give_up(cx, law, help, Why::VerifierRejected))
            }
            GateDecision::Outside => {
                // Not yet within the radius, but the site in view within close range with
                // a close ray of its own: ask now. A victim behind a wall may show over it
                // only from farther out than the radius, and the answer stands (condition
                // iii) when the robot comes within it.
                let point = gate::verify_point(site);
                if cx.me.is_ugv() && dist <= range && cx.me.in_view(point) && evidence().any_ray {
                    cx.said.verify_at = Some(point);
                    self.asked_from_m = Some(cx.me.at_m);
                }
                None
            }
            GateDecision::Wait => None,
        }
    }

    /// The time windows: the refine window after arrival, a sighting that does not recur,
    /// a lead never reached.
    fn windows(self, cx: &mut ReflexCtx<'_>, law: &ScaleLaw, help: &mut HelpLog) -> Option<Step> {
        let t = cx.me.t_s;
        let Some(arrived) = self.arrived_s else {
            return (t - self.started_s > LEAD_TIMEOUT_S)
                .then(|| self.give_up(cx, law, help, Why::NeverReached));
        };
        if t - arrived > paper::REFINE_WINDOW_S {
            return Some(self.give_up(cx, law, help, Why::RefineWindowExpired));
        }
        // A sighting that does not recur on arrival was a phantom: rule it out once the
        // verifier has rejected it and 25 s on site brought no fresh goal evidence.
        let fresh = cx
            .belief
            .rays
            .tracks_near(self.site_m, paper::VETO_EVIDENCE_RADIUS_M)
            .any(|tr| tr.rays.iter().any(|r| r.t_s > t - SIGHTING_RECUR_S));
        let phantom = self.source == Source::Own
            && t - arrived > SIGHTING_RECUR_S
            && self.verdicts.rejected > 0
            && self.verdicts.confirmed == 0
            && !fresh;
        phantom.then(|| self.give_up(cx, law, help, Why::SightingDidNotRecur))
    }

    /// Motion: approach, then a micro-orbit for pose diversity (the UAV over the site; the
    /// UGV round it, giving up after a full orbit that saw nothing of the goal).
    fn motion(
        mut self,
        cx: &mut ReflexCtx<'_>,
        law: &ScaleLaw,
        help: &mut HelpLog,
        dist: f32,
    ) -> Step {
        let me = cx.me;
        let t = me.t_s;
        let target = if me.is_uav() {
            if dist > UAV_ORBIT_START_M {
                self.site_m
            } else {
                if t >= self.next_orbit_s {
                    self.orbit_angle_rad += UAV_ORBIT_STEP_RAD;
                    self.next_orbit_s = t + UAV_ORBIT_PERIOD_S;
                }
                self.site_m + Vec2::from_angle(self.orbit_angle_rad) * UAV_ORBIT_RADIUS_M
            }
        } else if dist > APPROACH_REACHED_M && !(cx.parked_short && self.arrived_s.is_some()) {
            approach(&me, self.site_m, self.approach_turn_rad)
        } else {
            // Close, or as close as the route gets (then orbit from here). An orbit point
            // the route cannot reach is skipped, not waited for.
            if t >= self.next_orbit_s || cx.parked_short {
                self.orbit_angle_rad += UGV_ORBIT_STEP_RAD;
                self.orbited_rad += UGV_ORBIT_STEP_RAD;
                self.next_orbit_s = t + UGV_ORBIT_PERIOD_S;
            }
            let reach = paper::VETO_EVIDENCE_RADIUS_M + ORBIT_SIGHTING_MARGIN_M;
            let sighted = cx
                .belief
                .rays
                .tracks_near(self.site_m, reach)
                .any(|tr| tr.rays.iter().any(|r| r.t_s >= self.started_s));
            if self.orbited_rad >= std::f32::consts::TAU && !sighted {
                return self.give_up(cx, law, help, Why::OrbitSawNothing);
            }
            // Tight around a sighting; wide around a triaged container, whose victim may
            // be anywhere inside it.
            let radius = if self.source == Source::Triage && self.verdicts.confirmed == 0 {
                UGV_TRIAGE_ORBIT_RADIUS_M
            } else {
                UGV_ORBIT_RADIUS_M
            };
            let orbit_point = self.site_m + Vec2::from_angle(self.orbit_angle_rad) * radius;
            // Make for the orbit point and face the site there: the verifier reads the
            // robot's own frame, which must show the site.
            return Step::to_facing(super::Mode::Investigate(self), orbit_point, self.site_m);
        };
        Step::to(super::Mode::Investigate(self), target)
    }

    /// The UAV's own verifier confirmed its lead: a [LEAD] tagged `VLM-confirmed`, which
    /// the UGV ranks first.
    fn tell_confirmed(&self, cx: &mut ReflexCtx<'_>) {
        let site = self.site_m;
        cx.said.send(cx.me.say(
            Tag::Lead,
            Some(site),
            format!(
                "{VLM_CONFIRMED}: my verifier confirmed the {} at ({:.1}, {:.1})",
                cx.me.goal_noun(),
                site.x,
                site.y
            ),
        ));
    }

    /// [HELP]: ask the UAV for a route to the site and keep at it for another window.
    fn ask_help(mut self, cx: &mut ReflexCtx<'_>, help: &mut HelpLog, why: Why) -> Step {
        help.asked.push(self.site_m);
        let site = self.site_m;
        cx.said.send(cx.me.say(
            Tag::Help,
            Some(site),
            format!("need a route to ({:.1}, {:.1}): {why}", site.x, site.y),
        ));
        // One more, shorter try along the guide's route.
        self.started_s = cx.me.t_s - HELP_RETRY_FRACTION * LEAD_TIMEOUT_S;
        self.arrived_s = None;
        self.stalls = 0;
        Step::stay(super::Mode::Investigate(self))
    }

    /// Gives the site up: [UNREACHED] when the robot never got near it, else [NOT FOUND]
    /// (and the site is ruled out); first a [HELP] where one may still be asked.
    fn give_up(self, cx: &mut ReflexCtx<'_>, law: &ScaleLaw, help: &mut HelpLog, why: Why) -> Step {
        let site = self.site_m;
        let never_near = self.closest_m > paper::UNREACHED_RADIUS_M;
        if never_near && help.may_ask(&cx.me, law, site) {
            return self.ask_help(cx, help, why);
        }
        cx.said.event(AgentEvent::Gate {
            site_m: site,
            passed: false,
            reason: why.words().into(),
        });
        cx.leads.mark_inspected(site);
        let message = if never_near {
            cx.me.say(
                Tag::Unreached,
                Some(site),
                format!(
                    "could not get within {:.0} m of ({:.1}, {:.1}): {why}",
                    paper::UNREACHED_RADIUS_M,
                    site.x,
                    site.y
                ),
            )
        } else {
            cx.belief.reject_site(site);
            cx.leads.discredit(self.label);
            cx.me.say(
                Tag::NotFound,
                Some(site),
                format!("nothing at ({:.1}, {:.1}): {why}", site.x, site.y),
            )
        };
        cx.said.send(message);
        Step::abandoned()
    }
}

/// The site re-estimated from the best-supported track within `radius_m` of `site_m` (a
/// committable one, or one with two close rays; with `fresh_since_s`, one seen since
/// then), if there is one: the investigation and the hold call it every tick.
pub(crate) fn re_estimated_site(
    rays: &RayTracker,
    site_m: Vec2,
    radius_m: f32,
    fresh_since_s: Option<f32>,
) -> Option<Vec2> {
    let fresh = |tr: &&crate::belief::Track| {
        fresh_since_s.is_none_or(|s| tr.rays.last().is_some_and(|r| r.t_s >= s))
    };
    let best = rays
        .tracks_near(site_m, radius_m)
        .filter(fresh)
        .max_by_key(|tr| tr.rays.len());
    best.filter(|tr| tr.committable() || tr.close_rays(GATE_CLOSE_RANGE_UGV_M).count() >= 2)
        .and_then(|tr| tr.position_m())
        .map(|p| p.truncate())
}

/// Where a goal-directed route ends: for the UGV the point at the hold's standoff short of
/// the site on the way in, or on a bearing turned `turn_rad` from it when the way in is
/// blocked; for the UAV the site itself.
fn approach(me: &Me<'_>, site: Vec2, turn_rad: f32) -> Vec2 {
    if me.is_uav() {
        return site;
    }
    let back = Vec2::from_angle(turn_rad).rotate((me.at_m - site).normalize_or(Vec2::X));
    site + back * paper::HOLD_STANDOFF_M
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::tuning::GATE_MAX_REJECTIONS;

    /// The words count what the constants count: a changed constant needs new words.
    #[test]
    fn the_reasons_say_what_the_rules_count() {
        assert_eq!(HELP_AFTER_STALLS, 2);
        assert!(Why::RouteStalledTwice.words().contains("twice"));
        assert_eq!(GATE_MAX_REJECTIONS, 3);
        assert!(Why::VerifierRejected.words().contains("three times"));
        assert_eq!(Why::NeverReached.to_string(), "could not reach the site");
    }
}
