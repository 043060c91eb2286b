//! The committed hold (paper, Sec. "Committed Hold"): after the gate passes (or on a
//! partner's [CONVERGE]) the robot parks at the standoff facing the site, turns to face it
//! now and then, sends [MISSION COMPLETE] once the partner has been on station for the
//! dwell (gate condition iv), and is released by a [`veto`](super::veto).
//!
//! Beyond the paper: a hold shared 20 s without success first moves the UGV to the far side
//! and both flanks (the UAV over it) before it is released, for single-goal briefs.

use glam::Vec2;

use super::gate::co_arrived;
use super::veto::{veto, Veto, VetoInputs};
use super::{Mode, ReflexCtx, Step};
use crate::agent::io::Said;
use crate::agent::me::Me;
use crate::agent::tuning::{
    HOLD_FACE_PERIOD_S, HOLD_FACE_TURN_RAD, HOLD_NUDGE_M, HOLD_PARKED_M, HOLD_SIDES,
};
use crate::agent::AgentEvent;
use crate::paper;
use crate::protocol::Tag;

/// A committed hold.
#[derive(Clone, Debug)]
pub(crate) struct Hold {
    /// The committed site.
    pub site_m: Vec2,
    /// When the hold (or its latest side) began, seconds.
    pub since_s: f32,
    faces: u32,
    next_face_s: f32,
    /// Since when the partner has been within its arrival radius of the site, seconds.
    pub partner_close_since_s: Option<f32>,
    complete_sent: bool,
    /// The bearing the UGV first parked at, radians (set at the first move).
    first_bearing_rad: Option<f32>,
    /// Sides tried after the first.
    moves: u32,
}

/// Starts a hold at `site`; `announce` sends [CONVERGE] (this robot's own gate passed).
pub(crate) fn start_hold(site: Vec2, me: &Me<'_>, said: &mut Said, announce: bool) -> Step {
    said.event(AgentEvent::HoldStarted { site_m: site });
    if announce {
        said.send(me.say(
            Tag::Converge,
            Some(site),
            format!(
                "verified {} at ({:.1}, {:.1}); holding, come here",
                me.goal_noun(),
                site.x,
                site.y
            ),
        ));
    }
    Step::stay(Mode::Hold(Hold {
        site_m: site,
        since_s: me.t_s,
        faces: 0,
        next_face_s: me.t_s + HOLD_FACE_PERIOD_S,
        partner_close_since_s: None,
        complete_sent: false,
        first_bearing_rad: None,
        moves: 0,
    }))
}

impl Hold {
    /// The bearing the UGV parks at after moving to another side, radians.
    fn park_bearing_rad(&self) -> Option<f32> {
        let side = HOLD_SIDES.get((self.moves as usize).checked_sub(1)?)?;
        self.first_bearing_rad.map(|first| first + side)
    }

    /// One tick of the hold.
    pub fn step(mut self, cx: &mut ReflexCtx<'_>) -> Step {
        let me = cx.me;
        let t = me.t_s;
        // The partner on station?
        let partner_close = cx
            .partner_m
            .is_some_and(|p| p.distance(self.site_m) <= me.partner_radius_m());
        self.partner_close_since_s = if partner_close {
            self.partner_close_since_s.or(Some(t))
        } else {
            None
        };
        let fresh_rays = cx
            .belief
            .rays
            .tracks_near(self.site_m, paper::VETO_EVIDENCE_RADIUS_M)
            .flat_map(|tr| tr.rays.iter())
            .filter(|r| r.t_s > t - paper::VETO_NOTHING_S)
            .count();
        let vetoed = veto(&VetoInputs {
            t_s: t,
            hold_since_s: self.since_s,
            partner_close_since_s: self.partner_close_since_s,
            faces: self.faces,
            fresh_rays,
        });
        // Co-located without success: the hold may stand off the wrong side of the goal (a
        // church's centre lies across its nave from where the robots stand). With several
        // victims named, a failed co-location is more likely another victim than a badly
        // placed hold: move on.
        let single = me.setup.brief.victim_count.is_none_or(|n| n <= 1);
        let next_side_rad = HOLD_SIDES.get(self.moves as usize).filter(|_| single);
        match (vetoed, next_side_rad) {
            (Some(Veto::PartnerColocated), Some(side)) => self.move_side(*side, &me, cx.said),
            (Some(why), _) => return self.release(cx, why),
            (None, _) => {}
        }
        if co_arrived(self.partner_close_since_s, t) && !self.complete_sent {
            self.complete_sent = true;
            cx.said.send(me.say(
                Tag::MissionComplete,
                Some(self.site_m),
                "both robots on station".into(),
            ));
        }
        let target = self.park(&me, cx.partner_m);
        Step::to(Mode::Hold(self), target)
    }

    /// Parks on the next side, `side_rad` from the first: the UGV on another bearing from
    /// the site, the UAV over it.
    fn move_side(&mut self, side_rad: f32, me: &Me<'_>, said: &mut Said) {
        let site = self.site_m;
        let first = *self
            .first_bearing_rad
            .get_or_insert((me.at_m - site).normalize_or(Vec2::X).to_angle());
        let bearing = first + side_rad;
        self.moves += 1;
        self.partner_close_since_s = None;
        self.since_s = me.t_s;
        if me.is_ugv() {
            said.event(AgentEvent::HoldMoved {
                site_m: site,
                bearing_rad: bearing,
            });
        }
    }

    /// Releases the hold: the site is ruled out and the partner told [NOT FOUND].
    fn release(self, cx: &mut ReflexCtx<'_>, why: Veto) -> Step {
        let site = self.site_m;
        cx.said.event(AgentEvent::Vetoed {
            site_m: site,
            reason: why.reason().into(),
        });
        cx.belief.reject_site(site);
        cx.leads.mark_inspected(site);
        cx.said.send(cx.me.say(
            Tag::NotFound,
            Some(site),
            format!("released hold at ({:.1}, {:.1}): {why}", site.x, site.y),
        ));
        Step::stay(Mode::Sweep)
    }

    /// Where to stand: the UAV over the site (over the UGV after a side move); the UGV at
    /// the standoff on the ray from the site, turning to face it now and then.
    fn park(&mut self, me: &Me<'_>, partner_m: Option<Vec2>) -> Vec2 {
        let site = self.site_m;
        if me.is_uav() {
            return match partner_m {
                Some(p) if self.moves > 0 && p.distance(site) <= me.partner_radius_m() => p,
                _ => site,
            };
        }
        let at = me.at_m;
        let mut dir = self
            .park_bearing_rad()
            .map_or((at - site).normalize_or(Vec2::X), Vec2::from_angle);
        if me.t_s >= self.next_face_s {
            self.faces += 1;
            self.next_face_s = me.t_s + HOLD_FACE_PERIOD_S;
            let turn = if self.faces.is_multiple_of(2) {
                HOLD_FACE_TURN_RAD
            } else {
                -HOLD_FACE_TURN_RAD
            };
            dir = Vec2::from_angle(dir.to_angle() + turn);
        }
        let park = site + dir * paper::HOLD_STANDOFF_M;
        if park.distance(at) < HOLD_PARKED_M {
            at + (site - at).normalize_or(Vec2::X) * HOLD_NUDGE_M
        } else {
            park
        }
    }
}
