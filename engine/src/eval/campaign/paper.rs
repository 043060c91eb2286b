//! The paper's own numbers (assets/paper_results.json, a copy of the spec's
//! paper-results.json), for the side-by-side table.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::agent::{Ablation, Method};
use crate::scene::Tier;

/// The paper's results, as its tables state them.
#[derive(Clone, Debug, Deserialize)]
pub struct PaperResults {
    /// Lite, n = 300: tier -> method label -> (success %, median s).
    pub lite_n300: BTreeMap<String, BTreeMap<String, (f64, f64)>>,
    /// Lite ablations: name -> tier -> (delta pp, lost, gained).
    pub lite_ablations_delta_pp_and_lost_gained:
        BTreeMap<String, BTreeMap<String, (f64, u64, u64)>>,
    /// Full stack: method label -> tier (or "mean") -> success rate, and seeds per tier.
    pub full_stack_success: BTreeMap<String, BTreeMap<String, f64>>,
}

/// The paper's label of a method: its key in assets/paper_results.json (the paper's
/// Lite table calls the random walk "Random", so this is not [`Method::paper_name`]).
pub fn paper_label(method: Method) -> &'static str {
    match method {
        Method::Random => "Random",
        other => other.paper_name(),
    }
}

impl PaperResults {
    /// The copy built into the binary.
    pub fn builtin() -> Option<Self> {
        serde_json::from_str(include_str!("../../../../assets/paper_results.json")).ok()
    }

    /// Lite (success %, median s) of `method` on `tier`.
    pub fn lite(&self, tier: Tier, method: Method) -> Option<(f64, f64)> {
        self.lite_n300
            .get(tier.name())?
            .get(paper_label(method))
            .copied()
    }

    /// Lite ablation (delta pp, lost, gained) on `tier`.
    pub fn ablation(&self, tier: Tier, ablation: Ablation) -> Option<(f64, u64, u64)> {
        self.lite_ablations_delta_pp_and_lost_gained
            .get(ablation.name())?
            .get(tier.name())
            .copied()
    }

    /// Full-stack success rate of `method` on `tier`.
    pub fn full(&self, tier: Tier, method: Method) -> Option<f64> {
        self.full_stack_success
            .get(paper_label(method))?
            .get(tier.name())
            .copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_copy_reads_and_has_the_tables() {
        let Some(p) = PaperResults::builtin() else {
            panic!("assets/paper_results.json does not parse");
        };
        assert_eq!(p.lite(Tier::Standard, Method::Heroic), Some((86.0, 129.0)));
        assert_eq!(
            p.ablation(Tier::Disaster, Ablation::NoAirRoleSwitch),
            Some((-14.0, 42, 0))
        );
        assert_eq!(p.full(Tier::Farm, Method::Heroic), Some(0.89));
    }
}
