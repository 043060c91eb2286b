//! What the planner sees at a turn (paper, Sec. "Control Loop Architecture": "it sees
//! mission state, task allocation and peer messages each turn"): [`TurnContext`], built
//! from the robot's own state only (its brief and law, its reflex, its belief, what its
//! partner said), never from the scene.

use glam::Vec2;
use serde::{Deserialize, Serialize};

use crate::agent::Role;
use crate::belief::{Belief, ContextObject};
use crate::protocol::{Message, Sender};

/// How many of the belief's strongest tracks, and of the partner's last messages, a turn
/// sees.
const SHOWN: usize = 4;

/// One committable track of the robot's ray belief, as the planner sees it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackView {
    /// Its triangulated position, world x and y.
    pub position_m: Vec2,
    /// Its rays' mean detector confidence.
    pub confidence: f32,
    /// How many rays it holds.
    pub rays: usize,
}

/// The partner's doing, as its own messages tell it (task allocation).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PartnerView {
    /// Its last [POSITION], world x and y.
    pub position_m: Option<Vec2>,
    /// Its last messages, oldest first: (send time, text as written).
    pub said: Vec<(f32, String)>,
}

/// Everything one planner turn is given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TurnContext {
    /// Sim time, seconds.
    pub t_s: f32,
    /// Which robot.
    pub robot: Sender,
    /// Its role.
    pub role: Role,
    /// The mission text.
    pub mission: String,
    /// The goal noun.
    pub goal: String,
    /// The scale law: cruise altitude a, metres.
    pub altitude_m: f32,
    /// The scale law: sweep spacing s, metres.
    pub spacing_m: f32,
    /// The scale law's blind bit.
    pub blind: bool,
    /// The search disk: centre and radius, metres.
    pub disk: (Vec2, f32),
    /// Own planar position.
    pub position_m: Vec2,
    /// The reflex's state (`sweep`, `investigate`, `hold`).
    pub reflex: String,
    /// Whether the reflex holds a motion target (motion tools are refused).
    pub locked: bool,
    /// The point the turn loop is making for, if any.
    pub heading_to_m: Option<Vec2>,
    /// The committed hold's site, if holding.
    pub hold_m: Option<Vec2>,
    /// Partner leads waiting in the queue.
    pub leads_queued: usize,
    /// Rejected sites.
    pub blacklist_m: Vec<Vec2>,
    /// The share of the disk this robot has observed, 0 to 1.
    pub observed_share: f32,
    /// The belief's strongest committable tracks.
    pub tracks: Vec<TrackView>,
    /// Context objects seen so far.
    pub objects: Vec<ContextObject>,
    /// What the partner is doing.
    pub partner: PartnerView,
    /// The peer and operator messages of this turn, in order.
    pub messages: Vec<Message>,
    /// Model turns left before the agent degrades to reflex-only.
    pub turns_left: u32,
}

/// The parts of a [`TurnContext`] the agent's own state supplies (the turn loop adds the
/// messages and the budget).
pub(crate) struct TurnState<'a> {
    /// Own role.
    pub role: Role,
    /// The reflex's state.
    pub reflex: &'static str,
    /// Whether the reflex holds a motion target.
    pub locked: bool,
    /// The committed hold's site.
    pub hold_m: Option<Vec2>,
    /// Partner leads waiting.
    pub leads_queued: usize,
    /// The belief.
    pub belief: &'a Belief,
    /// The partner's last [POSITION].
    pub partner_m: Option<Vec2>,
    /// The turn loop's current target.
    pub heading_to_m: Option<Vec2>,
}

impl TurnState<'_> {
    /// The belief's strongest committable tracks.
    pub fn tracks(&self) -> Vec<TrackView> {
        (self.belief.leads().iter())
            .filter_map(|t| {
                t.position_m().map(|p| TrackView {
                    position_m: p.truncate(),
                    confidence: t.mean_confidence(),
                    rays: t.rays.len(),
                })
            })
            .take(SHOWN)
            .collect()
    }
}

/// Keeps the partner's last [`SHOWN`] messages.
pub(crate) fn remember(partner: &mut PartnerView, m: &Message) {
    partner.said.push((m.sent_at_s, crate::protocol::format(m)));
    if partner.said.len() > SHOWN {
        partner.said.remove(0);
    }
}
