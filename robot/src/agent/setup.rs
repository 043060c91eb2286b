//! What an agent is given at the start: the method it runs, the UAV's role, and the
//! [`AgentSetup`] (robot, brief, law, search disk, seed).

use std::str::FromStr;

use glam::Vec2;
use serde::{Deserialize, Serialize};

use crate::protocol::Sender;
use crate::scale_law::{MissionBrief, ScaleLaw};

/// Which method runs the idle agent's waypoint choice (paper, Sec. "Comparison Methods").
///
/// Every baseline runs inside the same stack with only the idle chooser swapped: it keeps
/// the detector, verifier, ray belief, lead investigation, arrival gate, committed hold and
/// the [CONVERGE]/[NOT FOUND] protocol, and gets no turn loop, role switch, aerial triage,
/// cue prior or salience ordering. Its bolt-on convergence rule is
/// [`Method::bolt_on_convergence`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    // The discriminants are fixed numbers (a new method takes the next); no random stream
    // depends on them (every stream is keyed by tier, seed and name: common random
    // numbers). Table order is `Method::ALL`'s.
    /// The full framework.
    Heroic = 0,
    /// A fixed boustrophedon at spacing s (the UAV's in reverse order).
    Lawnmower = 1,
    /// Area-uniform random goals.
    Random = 2,
    /// VLFM (Yokoyama et al. 2024): the frontiers of [`Method::Frontier`] ranked by a value
    /// map, goal-class detection mass near each frontier plus a class-affinity table over
    /// the detected context objects (`assets/vlfm_affinity.toml`, a disclosed and
    /// deliberately generous proxy for the image-text similarity).
    Vlfm = 3,
    /// Frontier exploration (Yamauchi 1997): each robot's own explored grid, frontiers
    /// thinned, utility = information gain - travel cost - teammate-claim penalty; the
    /// robots tell each other the frontier they chose ([CLAIM]).
    Frontier = 4,
    /// SemGraph-LLM (Cladera et al. 2025): fixed roles. The UAV flies one coverage survey
    /// at spacing s, broadcasting the objects it detects as a shared object graph
    /// ([GRAPH]), then shadows the UGV; the UGV has the planner rank the graph's nodes
    /// against the mission text, visits them in order, then explores frontiers.
    #[serde(rename = "semgraph")]
    SemGraph = 5,
}

/// The bolt-on convergence rule every baseline shares (paper, Sec. "Comparison Methods":
/// "The co-arrival criterion required a bolt-on convergence rule for every baseline").
const BOLT_ON_CONVERGENCE: &str = "after its own arrival-gate pass a robot holds the site and \
sends [CONVERGE]; the partner drops its waypoint chooser and drives to the site, and the \
holder declares once the partner is on station. Co-arrival needs both robots within their \
arrival radii at once, and the published method has no rendezvous of its own.";

impl Method {
    /// Every method, in the paper's table order (the CLI's `--method`, the console's
    /// method picker).
    pub const ALL: [Method; 6] = [
        Method::Heroic,
        Method::Vlfm,
        Method::Frontier,
        Method::Lawnmower,
        Method::Random,
        Method::SemGraph,
    ];

    /// The methods of the paper's Lite table (SemGraph-LLM is only in the full-stack
    /// table).
    pub const PAPER_LITE: [Method; 5] = [
        Method::Heroic,
        Method::Vlfm,
        Method::Frontier,
        Method::Lawnmower,
        Method::Random,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Heroic => "heroic",
            Method::Vlfm => "vlfm",
            Method::Frontier => "frontier",
            Method::Lawnmower => "lawnmower",
            Method::Random => "random",
            Method::SemGraph => "semgraph",
        }
    }

    /// The name in the paper's tables.
    pub fn paper_name(self) -> &'static str {
        match self {
            Method::Heroic => "HEROIC",
            Method::Vlfm => "VLFM",
            Method::Frontier => "Frontier",
            Method::Lawnmower => "Lawnmower",
            Method::Random => "Random walk",
            Method::SemGraph => "SemGraph-LLM",
        }
    }

    /// Whether the method's idle robots explore frontiers (and so send and heed
    /// [CLAIM]s): frontier and VLFM, and SemGraph-LLM's UGV once its graph is visited.
    pub fn explores_frontiers(self) -> bool {
        matches!(self, Method::Frontier | Method::Vlfm | Method::SemGraph)
    }

    /// The baseline's bolt-on convergence rule, disclosed (none for HEROIC, whose
    /// co-arrival is its own: roles, escort and the committed hold).
    pub fn bolt_on_convergence(self) -> Option<&'static str> {
        (self != Method::Heroic).then_some(BOLT_ON_CONVERGENCE)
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
    /// no triangulation across poses and no ridge along the bearing.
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
    /// The cue prior a language model wrote for the brief (labels and weights;
    /// [`None`]: the documented table, [`crate::agent::cue_prior`]). HEROIC's alone.
    pub cue_prior: Option<Vec<(String, f32)>>,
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
