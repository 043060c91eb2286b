//! What an agent is given at the start: the method it runs, the UAV's role, and the
//! [`AgentSetup`] (robot, brief, law, search disk, seed).

use std::str::FromStr;

use glam::Vec2;
use serde::{Deserialize, Serialize};

use crate::protocol::Sender;
use crate::scale_law::{MissionBrief, ScaleLaw};

/// Which method runs the idle agent's waypoint choice (paper, Sec. "Comparison Methods").
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The full framework.
    Heroic,
    /// A fixed boustrophedon at spacing s (the UAV's in reverse order).
    Lawnmower,
    /// Area-uniform random goals.
    Random,
}

impl Method {
    /// Every method.
    pub const ALL: [Method; 3] = [Method::Heroic, Method::Lawnmower, Method::Random];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Heroic => "heroic",
            Method::Lawnmower => "lawnmower",
            Method::Random => "random",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s.trim().to_lowercase())
            .ok_or_else(|| {
                format!(
                    "unknown method '{s}' (expected one of: {})",
                    Method::ALL.map(Method::name).join(", ")
                )
            })
    }
}

/// The UAV's role (the UGV is always a ground searcher).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Searcher: sweep at altitude a and spacing s, broadcast leads.
    Searcher,
    /// Blind: flag container sites as leads.
    Triage,
    /// Blind: shadow the UGV at an 8 m standoff.
    Escort,
    /// The ground searcher.
    Ground,
}

/// What an agent is given at the start.
#[derive(Clone, Debug)]
pub struct AgentSetup {
    /// Which robot.
    pub robot: Sender,
    /// The parsed mission brief.
    pub brief: MissionBrief,
    /// The scale law derived from it.
    pub law: ScaleLaw,
    /// The operator-supplied search disk.
    pub disk_centre_m: Vec2,
    /// Its radius R_s.
    pub disk_radius_m: f32,
    /// The method.
    pub method: Method,
    /// Seed for the agent's own randomness (the random baseline).
    pub seed: u64,
}

impl AgentSetup {
    /// Whether this is the UAV.
    pub fn is_uav(&self) -> bool {
        self.robot == Sender::Uav
    }

    /// The role this robot starts in: the UGV searches the ground; the UAV searches from
    /// the air unless the law's blind bit re-tasks it (HEROIC only) to aerial triage.
    pub fn initial_role(&self) -> Role {
        match (self.robot, self.law.blind && self.method == Method::Heroic) {
            (Sender::Ugv | Sender::Operator, _) => Role::Ground,
            (Sender::Uav, true) => Role::Triage,
            (Sender::Uav, false) => Role::Searcher,
        }
    }
}
