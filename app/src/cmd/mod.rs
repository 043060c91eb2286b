//! One module per subcommand.

pub mod bench;
pub mod law;
pub mod preview;
pub mod render;
pub mod run;
pub mod scene;

use heroic_engine::scene::Tier;

/// Parses a tier name for clap, with the engine's message on error.
pub fn parse_tier(s: &str) -> Result<Tier, String> {
    s.parse::<Tier>().map_err(|e| e.to_string())
}

/// Parses a seed: a non-negative integer.
pub fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("the seed must be a non-negative integer, got '{s}'"))
}
