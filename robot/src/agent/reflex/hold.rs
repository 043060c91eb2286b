//! The committed hold (paper, Sec. "Committed Hold"): after the gate passes (or on a
//! partner's [CONVERGE]) the robot parks at the standoff facing the site, re-estimates the
//! site from fresh evidence every tick, turns to face it now and then, sends
//! [MISSION COMPLETE] once the partner is within its radius of the site (gate condition
//! iv) and its own verifier has confirmed the site often enough
//! ([`Verdicts::declarable`]: asked again while holding), and is released by a
//! [`veto`](super::veto) or by the partner's [NOT FOUND].

use glam::Vec2;

use super::gate::{partner_on_station, verify_point, Verdicts};
use super::investigate::re_estimated_site;
use super::veto::{veto, Veto, VetoInputs};
use super::{Mode, ReflexCtx, Step};
use crate::agent::io::Said;
use crate::agent::me::Me;
use crate::agent::tuning::{
    HOLD_FACE_PERIOD_S, HOLD_FACE_TURN_RAD, HOLD_FRESH_S, HOLD_NUDGE_M, HOLD_PARKED_M,
    HOLD_REESTIMATE_M,
};
use crate::agent::{Ablation, AgentEvent};
use crate::paper;
use crate::protocol::Tag;
use crate::scale_law::ScaleLaw;

/// Whether `me` looks at the site: its frame shows it, and a standing goal of visible
/// height `visible_height_m` there would be at least px_min tall in it (its height seen at
/// the camera's elevation angle).
fn looks_at(me: &Me<'_>, site_m: Vec2, visible_height_m: f32) -> bool {
    let point = verify_point(site_m);
    let Some((pose, k)) = me.camera.filter(|_| me.in_view(point)) else {
        return false;
    };
    let to_site = point - pose.position_m();
    let range_m = to_site.length().max(0.1);
    let upright = (to_site.truncate().length() / range_m).clamp(0.0, 1.0);
    k.fy_px * visible_height_m * upright / range_m >= paper::PX_MIN
}

/// A committed hold.
#[derive(Clone, Debug)]
pub(crate) struct Hold {
    /// The committed site, re-estimated every tick.
    pub site_m: Vec2,
    /// The site as committed: re-estimates stay near it.
    anchor_m: Vec2,
    /// When the hold began, seconds.
    pub since_s: f32,
    faces: u32,
    next_face_s: f32,
    /// Since when the partner has been within its arrival radius of the site, seconds.
    pub partner_close_since_s: Option<f32>,
    complete_sent: bool,
    /// Whether this robot's own gate passed at the site (not a partner's [CONVERGE]).
    own_gate: bool,
    /// Whether gate (iv) has been logged for this hold (once: the declaration).
    on_station_logged: bool,
    /// This robot's own verifier's answers about the site.
    verdicts: Verdicts,
}

/// Starts a hold at `site`; `own` carries this robot's verifier answers when its own gate
/// passed (it then sends [CONVERGE]); `None` for a partner's [CONVERGE].
pub(crate) fn start_hold(site: Vec2, me: &Me<'_>, said: &mut Said, own: Option<Verdicts>) -> Step {
    said.event(AgentEvent::HoldStarted { site_m: site });
    if own.is_some() {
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
        anchor_m: site,
        since_s: me.t_s,
        faces: 0,
        next_face_s: me.t_s + HOLD_FACE_PERIOD_S,
        partner_close_since_s: None,
        complete_sent: false,
        own_gate: own.is_some(),
        on_station_logged: false,
        verdicts: own.unwrap_or_default(),
    }))
}

impl Hold {
    /// One tick of the hold.
    pub fn step(mut self, cx: &mut ReflexCtx<'_>, law: &ScaleLaw) -> Step {
        let me = cx.me;
        let t = me.t_s;
        let fresh_since_s = t - HOLD_FRESH_S;
        let rays = &cx.belief.rays;
        // With no fresh track near it, the hold stands on the site as committed.
        let re = re_estimated_site(rays, self.anchor_m, HOLD_REESTIMATE_M, Some(fresh_since_s));
        self.site_m = re.unwrap_or(self.anchor_m);
        let partner_close = partner_on_station(cx.partner_m, self.site_m, me.partner_radius_m());
        self.partner_close_since_s = if partner_close {
            self.partner_close_since_s.or(Some(t))
        } else {
            None
        };
        let facing = self.face(t, looks_at(&me, self.site_m, law.visible_height_m));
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
        if let Some(why) = vetoed {
            return self.release(cx, why);
        }
        // Gate (iv) held at the robot's own gated site: the declaration, logged once a hold.
        if partner_close && self.own_gate && !self.on_station_logged {
            self.on_station_logged = true;
            cx.said.event(AgentEvent::OnStation {
                site_m: self.site_m,
            });
        }
        // The verifier answers about the frame the request was made on (one that showed
        // the site); ask again while the site is in view.
        let point = verify_point(self.site_m);
        self.verdicts
            .count(cx.verdict_about(self.site_m), Some(me.at_m));
        if me.in_view(point) && !self.verdicts.declarable() {
            cx.said.verify_at = Some(point);
        }
        // Without the commit gate (an ablation) the declaration is unverified too.
        let declarable = self.verdicts.declarable() || me.setup.ablated(Ablation::NoCommitGate);
        if partner_close && declarable && !self.complete_sent {
            self.complete_sent = true;
            cx.said.send(me.say(
                Tag::MissionComplete,
                Some(self.site_m),
                "both robots on station".into(),
            ));
        }
        let target = self.park(&me, facing);
        Step::to(Mode::Hold(self), target)
    }

    /// Counts a turn to face the site when one is due: its sign (alternately either way),
    /// else 0. Both robots face the site, and veto 2 counts a facing only when the robot
    /// `looks` at it: its frame shows the site and a goal there would be resolvable (a UAV
    /// straight above a person sees too few pixels of it to count as having looked).
    fn face(&mut self, t_s: f32, looks: bool) -> f32 {
        if t_s < self.next_face_s {
            return 0.0;
        }
        self.next_face_s = t_s + HOLD_FACE_PERIOD_S;
        if !looks {
            return 0.0;
        }
        self.faces += 1;
        if self.faces.is_multiple_of(2) {
            1.0
        } else {
            -1.0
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

    /// Where to stand: the UAV over the site; the UGV at the standoff on the ray from the
    /// site, its bearing turned by `facing` ([`HOLD_FACE_TURN_RAD`]) when it faces the site.
    fn park(&self, me: &Me<'_>, facing: f32) -> Vec2 {
        let site = self.site_m;
        if me.is_uav() {
            return site;
        }
        let at = me.at_m;
        let dir = (at - site).normalize_or(Vec2::X);
        let dir = Vec2::from_angle(dir.to_angle() + facing * HOLD_FACE_TURN_RAD);
        let park = site + dir * paper::HOLD_STANDOFF_M;
        if park.distance(at) < HOLD_PARKED_M {
            at + (site - at).normalize_or(Vec2::X) * HOLD_NUDGE_M
        } else {
            park
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both robots count their facings (veto 2 needs two; regression: the UAV's were never
    /// counted, so its nothing-detected veto could not fire).
    #[test]
    fn a_facing_is_counted_every_period_whichever_robot_holds() {
        let mut hold = Hold {
            site_m: Vec2::ZERO,
            anchor_m: Vec2::ZERO,
            since_s: 0.0,
            faces: 0,
            next_face_s: HOLD_FACE_PERIOD_S,
            partner_close_since_s: None,
            complete_sent: false,
            own_gate: true,
            on_station_logged: false,
            verdicts: Verdicts::default(),
        };
        let turns: Vec<f32> = (0..=20).map(|t| hold.face(t as f32, true)).collect();
        assert_eq!(hold.faces, 2);
        assert_eq!(turns.iter().filter(|x| **x != 0.0).count(), 2);
        // A look that could not have resolved the goal is no facing.
        let turns: Vec<f32> = (21..=40).map(|t| hold.face(t as f32, false)).collect();
        assert_eq!(hold.faces, 2);
        assert!(turns.iter().all(|x| *x == 0.0));
    }
}
