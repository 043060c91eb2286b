//! The published baselines' idle choosers beyond the lanes and random goals (paper, Sec.
//! "Comparison Methods"): [`frontier`] detection and utility (Frontier; reusable by a
//! planner tool), [`vlfm`]'s value map, and SemGraph-LLM's object graph
//! ([`semgraph`]). [`FrontierChooser`] is the frontier methods' state: the frontier being
//! made for, the ones given up, and the partner's [CLAIM].

pub mod frontier;
pub(crate) mod semgraph;
pub mod vlfm;

use glam::Vec2;

use self::frontier::{choose, ExploredMap, Frontier, FrontierParams, UtilityWeights};
use super::io::Said;
use super::me::Me;
use super::tuning::{
    FRONTIER_BLOCK_M, FRONTIER_CLAIM_PENALTY, FRONTIER_CLAIM_RADIUS_M, FRONTIER_CLAIM_TTL_S,
    FRONTIER_GAIN_RADIUS_MAX_M, FRONTIER_GAIN_WEIGHT, FRONTIER_GIVEN_UP_M, FRONTIER_REPLAN_S,
    FRONTIER_TRAVEL_COST_PER_M, WAYPOINT_REACHED_M,
};
use super::{AgentSetup, Method};
use crate::belief::Belief;
use crate::protocol::Tag;
use crate::scale_law::ScaleLaw;

/// The frontier baselines' utility weights (`agent::tuning`).
pub const WEIGHTS: UtilityWeights = UtilityWeights {
    gain: FRONTIER_GAIN_WEIGHT,
    travel_per_m: FRONTIER_TRAVEL_COST_PER_M,
    claim_penalty: FRONTIER_CLAIM_PENALTY,
    claim_radius_m: FRONTIER_CLAIM_RADIUS_M,
};

/// How a robot reads frontiers at its own scale: blocks of [`FRONTIER_BLOCK_M`]; the gain
/// within its ground sensing radius (the UAV's d(a), the UGV's sensing radius, at most
/// [`FRONTIER_GAIN_RADIUS_MAX_M`]); pieces of its sweep spacing s, within two blocks and
/// the gain disk's diameter.
pub fn params_for(is_uav: bool, law: &ScaleLaw) -> FrontierParams {
    let block_m = FRONTIER_BLOCK_M;
    let sensing_m = if is_uav {
        law.detectable_radius_m
    } else {
        law.ugv_sensing_radius_m
    };
    let gain_radius_m = sensing_m.clamp(block_m, FRONTIER_GAIN_RADIUS_MAX_M);
    FrontierParams {
        block_m,
        piece_m: law
            .sweep_spacing_m
            .clamp(2.0 * block_m, 2.0 * gain_radius_m),
        gain_radius_m,
    }
}

/// The planner's `next_frontier` tool: the frontier of highest utility on this robot's own
/// explored grid (as the frontier baselines read it, no claim penalty, no value map), at
/// least a waypoint away; `None` when nothing is left to explore.
pub(crate) fn frontier_for_planner(me: &Me<'_>, law: &ScaleLaw, belief: &Belief) -> Option<Vec2> {
    let params = params_for(me.is_uav(), law);
    let map = ExploredMap::from_grid(&belief.grid, params.block_m);
    let open: Vec<Frontier> = (map.frontiers(params.piece_m, params.gain_radius_m))
        .into_iter()
        .filter(|f| f.point_m.distance(me.at_m) >= WAYPOINT_REACHED_M)
        .collect();
    choose(&open, me.at_m, None, &WEIGHTS, &|_| 0.0).map(|i| open[i].point_m)
}

/// The frontier methods' chooser state.
#[derive(Clone, Debug)]
pub(crate) struct FrontierChooser {
    /// The frontier being made for, and when it was chosen.
    goal: Option<(Vec2, f32)>,
    /// Frontier goals given up or reached (not chosen again).
    given_up: Vec<Vec2>,
    /// The partner's last [CLAIM] and when it was heard.
    partner_claim: Option<(Vec2, f32)>,
    /// The frontier this robot last claimed.
    claimed: Option<Vec2>,
    /// VLFM: rank by the value map, with these affinities for the goal class.
    value_map: Option<Vec<(String, f32)>>,
}

impl FrontierChooser {
    /// The chooser for `setup`'s method (VLFM's with its value map).
    pub fn new(setup: &AgentSetup) -> Self {
        let value_map =
            (setup.method == Method::Vlfm).then(|| vlfm::affinities(&setup.brief.goal.noun));
        Self {
            goal: None,
            given_up: Vec::new(),
            partner_claim: None,
            claimed: None,
            value_map,
        }
    }

    /// The partner claimed the frontier at `p_m` (heard at `t_s`).
    pub fn hear_claim(&mut self, p_m: Vec2, t_s: f32) {
        self.partner_claim = Some((p_m, t_s));
    }

    /// The frontier to make for, or `None` when there is none (nothing observed yet, or
    /// everything): the current goal while it is still a frontier, not reached and younger
    /// than [`FRONTIER_REPLAN_S`]; else the best by utility (plus VLFM's value), sending a
    /// [CLAIM] for a new one. `skip` gives the current goal up.
    pub fn next(
        &mut self,
        me: &Me<'_>,
        law: &ScaleLaw,
        belief: &Belief,
        skip: bool,
        said: &mut Said,
    ) -> Option<Vec2> {
        let (t, at) = (me.t_s, me.at_m);
        let params = params_for(me.is_uav(), law);
        let map = ExploredMap::from_grid(&belief.grid, params.block_m);
        if let Some((g, since_s)) = self.goal.take() {
            let reached = g.distance(at) < WAYPOINT_REACHED_M;
            if skip || reached {
                self.given_up.push(g);
            } else if map.frontier_near(g, map.block_m()) && t - since_s < FRONTIER_REPLAN_S {
                self.goal = Some((g, since_s));
                return Some(g);
            }
        }
        let given_up = &self.given_up;
        let open: Vec<Frontier> = (map.frontiers(params.piece_m, params.gain_radius_m))
            .into_iter()
            .filter(|f| f.point_m.distance(at) >= WAYPOINT_REACHED_M)
            .filter(|f| {
                given_up
                    .iter()
                    .all(|g| g.distance(f.point_m) >= FRONTIER_GIVEN_UP_M)
            })
            .collect();
        let claim = (self.partner_claim)
            .filter(|(_, heard_s)| t - heard_s < FRONTIER_CLAIM_TTL_S)
            .map(|(p, _)| p);
        let objects = belief.context.objects();
        let bonus = |f: &Frontier| {
            (self.value_map.as_deref())
                .map_or(0.0, |aff| vlfm::value(f, &belief.grid, objects, aff))
        };
        let pick = choose(&open, at, claim, &WEIGHTS, &bonus)
            .and_then(|i| open.get(i))
            .map(|f| f.point_m)?;
        self.goal = Some((pick, t));
        if self
            .claimed
            .is_none_or(|c| c.distance(pick) > params.block_m)
        {
            self.claimed = Some(pick);
            said.send(me.say(
                Tag::Claim,
                Some(pick),
                format!("exploring frontier at ({:.1}, {:.1})", pick.x, pick.y),
            ));
        }
        Some(pick)
    }
}
