//! The published baselines' idle choosers beyond the lanes and random goals (paper, Sec.
//! "Comparison Methods"): [`frontier`] detection and utility (Frontier; reusable by a
//! planner tool) and [`vlfm`]'s value map.

pub mod frontier;
pub mod vlfm;
