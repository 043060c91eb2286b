//! Leads: the sites a robot may investigate, most trusted first (a partner's verified
//! arrival, then its own committable tracks or close sightings, then the partner's leads:
//! those the UAV's own verifier confirmed, tagged `VLM-confirmed`, first; the others by the
//! credibility of their label, which a label loses with each rejection (paper, Sec. "Role
//! Assignment", searcher), in the order heard), the sites already inspected, and the UAV
//! searcher's [LEAD] broadcasts.

use glam::Vec2;

use super::io::Said;
use super::me::Me;
use super::tuning::{
    CLOSE_SIGHTING_M, CREDIBILITY_DISCOUNT, INSPECTED_RADIUS_M, LEAD_DISTANCE_PENALTY_PER_M,
    REDIRECT_LEAD_RADIUS_M,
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

/// A label's key in its lead queue (labels are interned there).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LabelKey(usize);

/// A site to investigate and whose it is.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Candidate {
    /// The site, world x and y.
    pub site_m: Vec2,
    /// Whose lead.
    pub source: Source,
    /// What the lead is of (the goal, or a triaged container's class), if known.
    pub label: Option<LabelKey>,
    /// The partner's own verifier confirmed it (`VLM-confirmed`).
    pub vlm_confirmed: bool,
}

impl Candidate {
    /// A lead of unknown label, not verified.
    pub fn plain(site_m: Vec2, source: Source) -> Self {
        Self {
            site_m,
            source,
            label: None,
            vlm_confirmed: false,
        }
    }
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
    /// Lead labels heard so far and how often a lead of each was rejected.
    labels: Vec<(String, u32)>,
}

impl LeadQueue {
    /// Partner leads and converges waiting to be taken.
    pub fn queued(&self) -> usize {
        self.candidates.len()
    }

    /// Queues a partner lead, unless its site is blacklisted.
    pub fn push(&mut self, lead: Candidate, belief: &Belief) {
        if !belief.blacklist.contains(lead.site_m) {
            self.candidates.push(lead);
        }
    }

    /// The key of `label`, interned on first use.
    pub fn label(&mut self, label: &str) -> LabelKey {
        let k = match self.labels.iter().position(|(l, _)| l == label) {
            Some(k) => k,
            None => {
                self.labels.push((label.to_string(), 0));
                self.labels.len() - 1
            }
        };
        LabelKey(k)
    }

    /// A lead of `label` was rejected: the label's leads lose credibility.
    pub fn discredit(&mut self, label: Option<LabelKey>) {
        if let Some(e) = label.and_then(|LabelKey(k)| self.labels.get_mut(k)) {
            e.1 += 1;
        }
    }

    /// The credibility of a candidate: 1 for a VLM-confirmed one, else
    /// [`CREDIBILITY_DISCOUNT`] to the power of its label's rejections.
    fn credibility(&self, c: &Candidate) -> f32 {
        if c.vlm_confirmed {
            return 1.0;
        }
        let rejections = c
            .label
            .and_then(|LabelKey(k)| self.labels.get(k))
            .map_or(0, |e| e.1);
        CREDIBILITY_DISCOUNT.powi(rejections as i32)
    }

    /// A partner's [CONVERGE] at `p` replaces the leads near it and goes first.
    pub fn converge(&mut self, p: Vec2) {
        self.forget_near(p);
        self.candidates
            .insert(0, Candidate::plain(p, Source::Converge));
    }

    /// A site the partner found nothing at: its leads go (their labels discredited), and it
    /// counts as inspected.
    pub fn not_found(&mut self, p: Vec2) {
        let near: Vec<Option<LabelKey>> = self
            .candidates
            .iter()
            .filter(|c| c.site_m.distance(p) <= INSPECTED_RADIUS_M && !c.vlm_confirmed)
            .map(|c| c.label)
            .collect();
        for label in near {
            self.discredit(label);
        }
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
        let uav_blind = me.is_uav() && law.blind && me.air_role_switch();
        if !uav_blind {
            if let Some(site) = self.best_own_track(me, belief) {
                return Some(Candidate::plain(site, Source::Own));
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
        let triage_first =
            me.is_ugv() && self.candidates.iter().any(|c| c.source == Source::Triage);
        self.best_track(me, belief, triage_first, |_| true)
    }

    /// A close own sighting of the goal (a UGV's box tall enough to count, from within
    /// [`CLOSE_SIGHTING_M`]) farther than `radius_m` from `site_m`: goal evidence of the
    /// robot's own, which pre-empts the approach to a triaged container (paper, Sec.
    /// "Ground Search Policy": the lead investigated is the best unresolved goal-class
    /// cluster, and a container site has none).
    pub fn close_sighting_away_from(
        &self,
        me: &Me<'_>,
        belief: &Belief,
        site_m: Vec2,
        radius_m: f32,
    ) -> Option<Vec2> {
        if !me.is_ugv() {
            return None;
        }
        self.best_track(me, belief, true, |p| p.distance(site_m) > radius_m)
    }

    /// Puts a lead back at the head of the queue (one pre-empted, to be taken again).
    pub fn requeue(&mut self, lead: Candidate) {
        self.candidates.insert(0, lead);
    }

    /// The best own track at a position `keep` accepts: committable ones (unless
    /// `close_only`), or (on the ground) close sightings with boxes tall enough to count.
    fn best_track(
        &self,
        me: &Me<'_>,
        belief: &Belief,
        close_only: bool,
        keep: impl Fn(Vec2) -> bool,
    ) -> Option<Vec2> {
        let ground = me.is_ugv();
        let mut best: Option<(Vec2, f32)> = None;
        for track in belief.rays.tracks() {
            let Some(p) = track.position_m().map(|p| p.truncate()) else {
                continue;
            };
            if belief.blacklist.contains(p) || self.was_inspected(p) || !keep(p) {
                continue;
            }
            let close = ground
                && p.distance(me.at_m) < CLOSE_SIGHTING_M
                && track.close_rays(CLOSE_SIGHTING_M).next().is_some();
            if !(track.committable() && !close_only || close) {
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
        let inspected = &self.inspected;
        self.candidates.retain(|c| {
            !belief.blacklist.contains(c.site_m)
                && !inspected
                    .iter()
                    .any(|q| q.distance(c.site_m) < INSPECTED_RADIUS_M)
        });
        // VLM-confirmed first, then the most credible label, then the order heard.
        let mut best: Option<(usize, (bool, f32))> = None;
        for (k, c) in self.candidates.iter().enumerate() {
            if deferred(c) {
                continue;
            }
            let rank = (c.vlm_confirmed, self.credibility(c));
            if best.is_none_or(|(_, b)| (rank.0 && !b.0) || (rank.0 == b.0 && rank.1 > b.1)) {
                best = Some((k, rank));
            }
        }
        best.map(|(k, _)| self.candidates.remove(k))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A partner lead at `x` of `label`.
    fn lead(queue: &mut LeadQueue, x: f32, label: &str, vlm_confirmed: bool) -> Candidate {
        Candidate {
            label: Some(queue.label(label)),
            vlm_confirmed,
            ..Candidate::plain(Vec2::new(x, 0.0), Source::Partner)
        }
    }

    /// Leads the partner's own verifier confirmed go first; among the others a label that
    /// was rejected waits behind one that was not (regression: partner leads were FIFO).
    #[test]
    fn vlm_confirmed_leads_first_then_the_most_credible_label() {
        let belief = Belief::new(Vec2::ZERO, 60.0);
        let mut queue = LeadQueue::default();
        let rubble = lead(&mut queue, 10.0, "rubble", false);
        let car = lead(&mut queue, 20.0, "car", false);
        let confirmed = lead(&mut queue, 30.0, "person", true);
        for c in [rubble, car, confirmed] {
            queue.push(c, &belief);
        }
        let next = |q: &mut LeadQueue| q.next_partner_lead(Vec2::ZERO, &belief, None);
        assert_eq!(next(&mut queue).map(|c| c.site_m.x), Some(30.0));
        queue.discredit(rubble.label);
        assert_eq!(
            next(&mut queue).map(|c| c.site_m.x),
            Some(20.0),
            "rubble discredited"
        );
        assert_eq!(next(&mut queue).map(|c| c.site_m.x), Some(10.0));
        assert!(next(&mut queue).is_none());
    }

    /// A [NOT FOUND] at a lead's site discredits its label; a VLM-confirmed lead is exempt.
    #[test]
    fn a_not_found_discredits_the_label_of_the_lead_there() {
        let belief = Belief::new(Vec2::ZERO, 60.0);
        let mut queue = LeadQueue::default();
        let first = lead(&mut queue, 10.0, "rubble", false);
        queue.push(first, &belief);
        queue.not_found(Vec2::new(10.5, 0.0));
        let later = lead(&mut queue, 40.0, "rubble", false);
        assert!((queue.credibility(&later) - CREDIBILITY_DISCOUNT).abs() < 1e-6);
        let confirmed = lead(&mut queue, 40.0, "rubble", true);
        assert_eq!(queue.credibility(&confirmed), 1.0);
    }
}
