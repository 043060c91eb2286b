//! The six scene tiers of the paper's tier table, by name.

use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{EngineError, Result};

/// The six scene tiers of the paper's tier table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tier {
    /// Church, truck, person or bench on open ground with groves and depots.
    Standard,
    /// A hut under a sparse or dense 24-30 m conifer canopy.
    Forest,
    /// A person inside a small 20x20 m collapsed house, 30-55% visible.
    Disaster,
    /// 3-5 victims in and around a 40x24 m collapsed warehouse.
    Warehouse,
    /// A person 4 m off a trail end under a dense canopy, with breadcrumbs.
    Hiker,
    /// A person in the farmhouse, the open barn or behind the shed; one cue names it.
    Farm,
}

impl Tier {
    /// All tiers in the paper's order.
    pub const ALL: [Tier; 6] = [
        Tier::Standard,
        Tier::Forest,
        Tier::Disaster,
        Tier::Warehouse,
        Tier::Hiker,
        Tier::Farm,
    ];

    /// The tier's name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Tier::Standard => "standard",
            Tier::Forest => "forest",
            Tier::Disaster => "disaster",
            Tier::Warehouse => "warehouse",
            Tier::Hiker => "hiker",
            Tier::Farm => "farm",
        }
    }
}

impl std::fmt::Display for Tier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Tier {
    type Err = EngineError;

    fn from_str(s: &str) -> Result<Self> {
        let lower = s.trim().to_lowercase();
        let alias = if lower == "usar" {
            "disaster"
        } else {
            lower.as_str()
        };
        Tier::ALL
            .into_iter()
            .find(|t| t.name() == alias)
            .ok_or_else(|| EngineError::UnknownTier {
                name: s.to_string(),
                expected: Tier::ALL.map(Tier::name).join(", "),
            })
    }
}
