//! Leads: the sites a robot may investigate, most trusted first (a partner's verified
//! arrival, then its own committable tracks or close sightings, then the partner's leads in
//! the order heard), the sites already inspected, and the UAV searcher's [LEAD] broadcasts.

use glam::Vec2;

use super::io::Said;
use super::me::Me;
use super::tuning::{
    CLOSE_SIGHTING_M, INSPECTED_RADIUS_M, LEAD_DISTANCE_PENALTY_PER_M, REDIRECT_LEAD_RADIUS_M,
};
use crate::belief::Belief;
use crate::paper;
use crate::protocol::Tag;
use crate::scale_law::ScaleLaw;

/// Where a lead came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Source {
    /// This robot's own track.
    Own,
    /// The partner's [LEAD].
    Partner,
    /// The partner's [CONVERGE]: a verified arrival.
    Converge,
    /// The blind UAV's aerial triage.
    Triage,
}

impl Source {
    /// The name in the event log.
    pub fn name(self) -> &'static str {
        match self {
            Source::Own => "own track",
            Source::Partner => "partner lead",
            Source::Converge => "partner converge",
            Source::Triage => "aerial triage",
        }
    }
}

/// A site to investigate and whose it is.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Candidate {
    /// The site, world x and y.
    pub site_m: Vec2,
    /// Whose lead.
    pub source: Source,
}

/// The lead queue and what has been inspected.
#[derive(Clone, Debug, Default)]
pub(crate) struct LeadQueue {
    /// Partner leads and converges, in the order they are to be taken.
    candidates: Vec<Candidate>,
    /// Sites given up or released.
    inspected: Vec<Vec2>,
    /// Track ids this UAV has broadcast as [LEAD]s.
    broadcast_tracks: Vec<u32>,
}

impl LeadQueue {
    /// Queues a partner lead, unless its site is blacklisted.
    pub fn push(&mut self, lead: Candidate, belief: &Belief) {
        if !belief.blacklist.contains(lead.site_m) {
            self.candidates.push(lead);
        }
    }

    /// A partner's [CONVERGE] at `p` replaces the leads near it and goes first.
    pub fn converge(&mut self, p: Vec2) {
        self.forget_near(p);
        self.candidates.insert(
            0,
            Candidate {
                site_m: p,
                source: Source::Converge,
            },
        );
    }

    /// A site the partner found nothing at: its leads go, and it counts as inspected.
    pub fn not_found(&mut self, p: Vec2) {
        self.forget_near(p);
        self.inspected.push(p);
    }

    /// Marks a site inspected (given up or released here).
    pub fn mark_inspected(&mut self, p: Vec2) {
        self.inspected.push(p);
    }

    fn forget_near(&mut self, p: Vec2) {
        self.candidates
            .retain(|c| c.site_m.distance(p) > paper::BLACKLIST_RADIUS_M);
    }

    fn was_inspected(&self, p: Vec2) -> bool {
        self.inspected
            .iter()
            .any(|q| q.distance(p) < INSPECTED_RADIUS_M)
    }

    /// Picks the next lead, most trusted first; `redirect` is the operator's redirect
    /// target while one is in force.
    pub fn next(
        &mut self,
        me: &Me<'_>,
        law: &ScaleLaw,
        belief: &Belief,
        redirect: Option<Vec2>,
    ) -> Option<Candidate> {
        // A partner's verified arrival first.
        if let Some(k) = self
            .candidates
            .iter()
            .position(|c| c.source == Source::Converge)
        {
            return Some(self.candidates.remove(k));
        }
        let uav_blind = me.is_uav() && law.blind && me.heroic();
        if !uav_blind {
            if let Some(site) = self.best_own_track(me, belief) {
                return Some(Candidate {
                    site_m: site,
                    source: Source::Own,
                });
            }
        }
        if me.is_ugv() {
            return self.next_partner_lead(me.at_m, belief, redirect);
        }
        None
    }

    /// The best own track to investigate: committable ones, or (on the ground) close
    /// sightings with boxes tall enough to count. With a blind partner triaging, its
    /// container sites come before far sightings of our own: only close, resolvable
    /// sightings jump the queue.
    fn best_own_track(&self, me: &Me<'_>, belief: &Belief) -> Option<Vec2> {
        let ground = me.is_ugv();
        let triage_first = ground && self.candidates.iter().any(|c| c.source == Source::Triage);
        let mut best: Option<(Vec2, f32)> = None;
        for track in belief.rays.tracks() {
            let Some(p) = track.position_m().map(|p| p.truncate()) else {
                continue;
            };
            if belief.blacklist.contains(p) || self.was_inspected(p) {
                continue;
            }
            let close = ground
                && p.distance(me.at_m) < CLOSE_SIGHTING_M
                && track.close_rays(CLOSE_SIGHTING_M).next().is_some();
            if !(track.committable() && !triage_first || close) {
                continue;
            }
            let score = track.mean_confidence() * track.rays.len() as f32
                - LEAD_DISTANCE_PENALTY_PER_M * p.distance(me.at_m);
            if best.is_none_or(|(_, s)| score > s) {
                best = Some((p, score));
            }
        }
        best.map(|(p, _)| p)
    }

    /// The first partner lead still worth taking (stale ones are dropped). An operator
    /// redirect goes first: a partner's lead far from the redirect target (and from the
    /// UGV) waits in the queue until the redirect is done. (A console rule beyond the
    /// paper, which has no operator.)
    fn next_partner_lead(
        &mut self,
        at_m: Vec2,
        belief: &Belief,
        redirect: Option<Vec2>,
    ) -> Option<Candidate> {
        let deferred = |c: &Candidate| {
            redirect.is_some_and(|r| {
                c.site_m.distance(r) > REDIRECT_LEAD_RADIUS_M
                    && c.site_m.distance(at_m) > REDIRECT_LEAD_RADIUS_M
            })
        };
        let mut k = 0;
        while let Some(c) = self.candidates.get(k).copied() {
            if belief.blacklist.contains(c.site_m) || self.was_inspected(c.site_m) {
                self.candidates.remove(k);
            } else if deferred(&c) {
                k += 1;
            } else {
                return Some(self.candidates.remove(k));
            }
        }
        None
    }

    /// The UAV searcher's [LEAD]s: each committable track outside the blacklist, once.
    pub fn broadcast(&mut self, me: &Me<'_>, belief: &Belief, said: &mut Said) {
        for track in belief.rays.tracks() {
            if !track.committable() || self.broadcast_tracks.contains(&track.id) {
                continue;
            }
            let Some(p) = track.position_m().map(|p| p.truncate()) else {
                continue;
            };
            if belief.blacklist.contains(p) {
                continue;
            }
            self.broadcast_tracks.push(track.id);
            let (n, sigma) = (track.rays.len(), track.sigma_m);
            said.send(me.say(
                Tag::Lead,
                Some(p),
                format!(
                    "{} triangulated from {n} rays, sigma {sigma:.1} m",
                    me.goal_noun()
                ),
            ));
        }
    }
}
