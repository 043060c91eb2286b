//! The evaluation sweep (`heroic eval`): a [`Plan`] of tiers x seeds x conditions run by
//! [`run_plan`] into an [`EpisodeStore`] (`DIR/episodes.jsonl`, resumable), one
//! [`EpisodeRecord`] a line.

pub mod figures;
pub mod output;
pub mod paper;
pub mod plan;
pub mod provenance;
pub mod record;
pub mod report;
pub mod runner;
pub mod store;
pub mod summary;

pub use output::{record_provenance, write_outputs};
pub use plan::{parse_seeds, Plan, Shard};
pub use provenance::Provenance;
pub use record::{Condition, EpisodeKey, EpisodeRecord, EPISODE_FORMAT_VERSION};
pub use runner::{run_plan, RERUNS};
pub use store::{read_records, EpisodeStore, EPISODES_FILE};
pub use summary::{CellSummary, Summary};
