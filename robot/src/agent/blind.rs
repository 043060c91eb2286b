//! The blind UAV (paper, Sec. "Scale Law", blind bit): a UAV whose law says it cannot
//! resolve the goal from any safe altitude is re-tasked from searcher to aerial triage
//! (one container site per [`paper::TRIAGE_LEAD_PERIOD_S`] on a
//! [`paper::TRIAGE_GRID_M`] grid, ranked by the cue prior), escort (shadowing the UGV at
//! [`paper::ESCORT_STANDOFF_M`]) and route guide (answering [HELP] with [GUIDE] waypoints
//! planned on its own height map). Only a UAV that starts blind has a [`BlindUav`].

use glam::Vec2;

use super::io::Said;
use super::me::Me;
use super::motion::route::RouteSearch;
use super::tuning::{
    ESCORT_AFTER_TRIAGE_S, GUIDE_HOVER_S, GUIDE_MAX_WAYPOINTS, GUIDE_OVER_SITE_M, GUIDE_TIMEOUT_S,
    GUIDE_WAYPOINT_STRIDE, TRIAGE_CONTAINER_WEIGHT, TRIAGE_COUNT_BONUS, TRIAGE_COUNT_CAP,
    TRIAGE_NESTED_BONUS, TRIAGE_NESTED_RADIUS_M,
};
use super::{AgentEvent, Role};
use crate::belief::{Belief, ContextObject};
use crate::paper;
use crate::protocol::Tag;

/// The point [`paper::ESCORT_STANDOFF_M`] from the UGV at `partner_m`, on the side of it
/// where the UAV at `at_m` is: where an escorting (or SemGraph-LLM's shadowing) UAV goes.
pub(crate) fn standoff_point(at_m: Vec2, partner_m: Vec2) -> Vec2 {
    let away = (at_m - partner_m).normalize_or(Vec2::X);
    partner_m + away * paper::ESCORT_STANDOFF_M
}

/// What the blind UAV reads at a tick besides itself.
pub(crate) struct BlindInputs<'a> {
    /// Its belief (context objects, blacklist, height map).
    pub belief: &'a Belief,
    /// The cue prior's weights per context label.
    pub cue_prior: &'a [(String, f32)],
    /// Its lanes have been flown to their end at least once.
    pub survey_done: bool,
    /// The UGV's last [POSITION].
    pub partner_m: Option<Vec2>,
}

/// A [HELP] being answered: the site and when the UGV asked.
#[derive(Clone, Copy, Debug)]
struct GuideTask {
    site_m: Vec2,
    since_s: f32,
}

/// The blind UAV's roles and their state.
#[derive(Clone, Debug)]
pub(crate) struct BlindUav {
    /// Triage or escort.
    role: Role,
    /// Container sites flagged as leads.
    flagged: Vec<Vec2>,
    /// When the last one was flagged, seconds.
    last_triage_s: f32,
    /// The route-guide task, while one is under way.
    guiding: Option<GuideTask>,
    /// The route search's memory, kept between searches.
    route_search: RouteSearch,
}

impl Default for BlindUav {
    fn default() -> Self {
        Self {
            role: Role::Triage,
            flagged: Vec::new(),
            last_triage_s: f32::NEG_INFINITY,
            guiding: None,
            route_search: RouteSearch::default(),
        }
    }
}

impl BlindUav {
    /// Triage or escort.
    pub fn role(&self) -> Role {
        self.role
    }

    /// A [HELP] from the UGV: guide it to `site` (from `t_s`).
    pub fn help(&mut self, site: Vec2, t_s: f32) {
        self.guiding = Some(GuideTask {
            site_m: site,
            since_s: t_s,
        });
    }

    /// While escorting: the point at the standoff from the UGV on this side of it.
    pub fn escort_point(&self, at_m: Vec2, partner_m: Option<Vec2>) -> Option<Vec2> {
        if self.role != Role::Escort {
            return None;
        }
        Some(partner_m.map_or(at_m, |p| standoff_point(at_m, p)))
    }

    /// One tick while the reflex is idle: the route guide if asked, else triage and the
    /// role switch. Returns the route guide's motion target, which overrides the sweep's.
    pub fn step(&mut self, me: &Me<'_>, inputs: &BlindInputs<'_>, said: &mut Said) -> Option<Vec2> {
        if let Some(task) = self.guiding {
            self.guide(task, me, inputs, said);
            return Some(task.site_m);
        }
        let t = me.t_s;
        if t - self.last_triage_s >= paper::TRIAGE_LEAD_PERIOD_S {
            if let Some((site, label)) = self.best_container(inputs) {
                self.last_triage_s = t;
                self.flagged.push(site);
                said.send(me.say(
                    Tag::Lead,
                    Some(site),
                    format!(
                        "triage: {label} at ({:.0}, {:.0}) may hide the {}",
                        site.x,
                        site.y,
                        me.goal_noun()
                    ),
                ));
            }
        }
        let want = if !self.flagged.is_empty()
            && (inputs.survey_done || t - self.last_triage_s < ESCORT_AFTER_TRIAGE_S)
            && inputs.partner_m.is_some()
        {
            Role::Escort
        } else {
            Role::Triage
        };
        if want != self.role {
            self.role = want;
            said.event(AgentEvent::RoleChanged { role: want });
        }
        None
    }

    /// The next container site to flag, with its label: containers inside containers
    /// first (rubble within a collapsed house); until the survey has seen the whole disk,
    /// only nested ones.
    fn best_container(&self, inputs: &BlindInputs<'_>) -> Option<(Vec2, String)> {
        let grid = paper::TRIAGE_GRID_M;
        let objects = inputs.belief.context.objects();
        let mut best: Option<(Vec2, f32, &str)> = None;
        for o in objects {
            // (A NaN weight is not below the threshold: such a label is still a candidate.)
            let Some(w) = cue_weight(inputs.cue_prior, &o.label)
                .filter(|w| w.is_nan() || *w >= TRIAGE_CONTAINER_WEIGHT)
            else {
                continue;
            };
            let site = (o.position_m / grid).round() * grid;
            if self.flagged.iter().any(|f| f.distance(site) < grid)
                || inputs.belief.blacklist.contains(site)
            {
                continue;
            }
            let nested = nested_weight(inputs.cue_prior, objects, o);
            if !inputs.survey_done && nested <= 0.0 {
                continue;
            }
            let score = w * (1.0 + TRIAGE_COUNT_BONUS * (o.count as f32).min(TRIAGE_COUNT_CAP))
                + TRIAGE_NESTED_BONUS * nested;
            if best.as_ref().is_none_or(|(_, s, _)| score > *s) {
                best = Some((site, score, &o.label));
            }
        }
        best.map(|(site, _, label)| (site, label.to_string()))
    }

    /// The route guide: hover over the site while the depth camera fills the height map,
    /// then plan from the UGV to the reachable cell closest to the guide's standoff
    /// ([`paper::GUIDE_STANDOFF_M`]) from the site and answer [GUIDE] with the waypoints.
    fn guide(&mut self, task: GuideTask, me: &Me<'_>, inputs: &BlindInputs<'_>, said: &mut Said) {
        let (t, site, since) = (me.t_s, task.site_m, task.since_s);
        let over = me.at_m.distance(site) < GUIDE_OVER_SITE_M;
        if !(over && t - since >= GUIDE_HOVER_S) && t - since < GUIDE_TIMEOUT_S {
            return;
        }
        self.guiding = None;
        let Some(from) = inputs.partner_m else { return };
        let map = &inputs.belief.height_map;
        let planned =
            (self.route_search).plan_to_standoff(map, from, site, paper::GUIDE_STANDOFF_M);
        let Some(path) = planned else {
            said.event(AgentEvent::PlannerTool {
                tool: "route_guide".into(),
                detail: format!("no route to ({:.1}, {:.1})", site.x, site.y),
            });
            return;
        };
        let mut waypoints: Vec<Vec2> = path
            .iter()
            .step_by(GUIDE_WAYPOINT_STRIDE)
            .copied()
            .collect();
        if let Some(last) = path.last() {
            waypoints.push(*last);
        }
        waypoints.truncate(GUIDE_MAX_WAYPOINTS);
        said.event(AgentEvent::PlannerTool {
            tool: "route_guide".into(),
            detail: format!(
                "{} waypoints to ({:.1}, {:.1})",
                waypoints.len(),
                site.x,
                site.y
            ),
        });
        let mut m = me.say(
            Tag::Guide,
            waypoints.first().copied(),
            format!("route to ({:.1}, {:.1}) around what I see", site.x, site.y),
        );
        m.waypoints_m = waypoints;
        said.send(m);
    }
}

/// The cue weight of `label`, if the cue prior weighs it.
fn cue_weight(cue_prior: &[(String, f32)], label: &str) -> Option<f32> {
    cue_prior.iter().find(|(l, _)| l == label).map(|(_, w)| *w)
}

/// The summed container weight of other labels' objects near `o`.
fn nested_weight(cue_prior: &[(String, f32)], objects: &[ContextObject], o: &ContextObject) -> f32 {
    objects
        .iter()
        .filter(|q| {
            q.label != o.label && q.position_m.distance(o.position_m) < TRIAGE_NESTED_RADIUS_M
        })
        .filter_map(|q| cue_weight(cue_prior, &q.label))
        .filter(|w| *w >= TRIAGE_CONTAINER_WEIGHT)
        .sum()
}
