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

/// One of the paper's four HEROIC ablations (Sec. "Comparison Methods"): a component
/// taken out of the full framework, run on the same episodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ablation {
    /// Without the commit gate: a robot commits on arrival (gate condition i alone) and
    /// declares [MISSION COMPLETE] once its partner is on station (iv), unverified.
    NoCommitGate,
    /// Without the ray belief: every goal detection's single-view depth point is a lead,
    /// no triangulation across poses.
    NoRayBelief,
    /// Without scale-aware altitude: the degenerate a = R_max (clamped to the flight band).
    NoScaleAltitude,
    /// Without the air role switch: the UAV sweeps as a searcher whatever the blind bit.
    NoAirRoleSwitch,
}

impl Ablation {
    /// Every ablation, in the paper's table order.
    pub const ALL: [Ablation; 4] = [
        Ablation::NoCommitGate,
        Ablation::NoRayBelief,
        Ablation::NoScaleAltitude,
        Ablation::NoAirRoleSwitch,
    ];

    /// The name on the command line and in the evaluation's records.
    pub fn name(self) -> &'static str {
        match self {
            Ablation::NoCommitGate => "no_commit_gate",
            Ablation::NoRayBelief => "no_ray_belief",
            Ablation::NoScaleAltitude => "no_scale_altitude",
            Ablation::NoAirRoleSwitch => "no_air_role_switch",
        }
    }

    /// The row label of the paper's ablation block.
    pub fn label(self) -> &'static str {
        match self {
            Ablation::NoCommitGate => "- commit gate",
            Ablation::NoRayBelief => "- ray belief",
            Ablation::NoScaleAltitude => "- scale altitude",
            Ablation::NoAirRoleSwitch => "- air role switch",
        }
    }
}

impl std::fmt::Display for Ablation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Ablation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let want = s.trim().to_lowercase().replace('-', "_");
        Ablation::ALL
            .into_iter()
            .find(|a| a.name() == want)
            .ok_or_else(|| {
                format!(
                    "unknown ablation '{s}' (expected one of: {})",
                    Ablation::ALL.map(Ablation::name).join(", ")
                )
            })
    }
}

/// The ablations in force on a mission (none: the full framework). They apply to HEROIC;
/// a baseline with one set is refused by the mission runner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Ablations {
    /// Each ablation's bit, by its index in [`Ablation::ALL`].
    bits: u8,
}

impl Ablations {
    /// No ablation.
    pub const NONE: Ablations = Ablations { bits: 0 };

    /// Just `ablation`.
    pub fn one(ablation: Ablation) -> Self {
        Self::NONE.with(ablation)
    }

    /// These and `ablation`.
    pub fn with(self, ablation: Ablation) -> Self {
        Self {
            bits: self.bits | 1 << ablation as u8,
        }
    }

    /// Whether `ablation` is in force.
    pub fn has(self, ablation: Ablation) -> bool {
        self.bits & (1 << ablation as u8) != 0
    }

    /// Whether none is.
    pub fn is_none(self) -> bool {
        self.bits == 0
    }

    /// Those in force, in table order.
    pub fn iter(self) -> impl Iterator<Item = Ablation> {
        Ablation::ALL.into_iter().filter(move |a| self.has(*a))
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
    /// The HEROIC ablations in force (none for the full framework and the baselines).
    pub ablations: Ablations,
}

impl AgentSetup {
    /// Whether this is the UAV.
    pub fn is_uav(&self) -> bool {
        self.robot == Sender::Uav
    }

    /// Whether `ablation` is in force.
    pub fn ablated(&self, ablation: Ablation) -> bool {
        self.ablations.has(ablation)
    }

    /// The role this robot starts in: the UGV searches the ground; the UAV searches from
    /// the air unless the law's blind bit re-tasks it (HEROIC only) to aerial triage.
    pub fn initial_role(&self) -> Role {
        let switch =
            self.method == Method::Heroic && !self.ablations.has(Ablation::NoAirRoleSwitch);
        match (self.robot, self.law.blind && switch) {
            (Sender::Ugv | Sender::Operator, _) => Role::Ground,
            (Sender::Uav, true) => Role::Triage,
            (Sender::Uav, false) => Role::Searcher,
        }
    }
}
