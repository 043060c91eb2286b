//! The published baselines' idle choosers beyond the lanes and random goals (paper, Sec.
//! "Comparison Methods"): [`frontier`] detection and utility (Frontier; reusable by a
//! planner tool).

pub mod frontier;
