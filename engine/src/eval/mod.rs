//! Evaluation: many lite episodes over worker threads, with results that do not depend on
//! the thread count (an episode is a pure function of its scene and config, and results
//! are put back in input order before anything is summed or hashed).
//!
//! [`table::LiteTable`] is the paper's Lite table workload (tiers x seeds x methods, each
//! (tier, seed) site built once and shared by its methods) and its [`table::Table`] of
//! runs and event-log digest; [`episodes::lite_episodes`] runs one method's seeds on one
//! tier; [`calibrate::calibrate`] taps missions' sensing for the calibration report;
//! [`agreement::agreement`] runs one method's seeds in both modes. All take their work from one queue over the workers (`pool`).

pub mod agreement;
pub mod calibrate;
pub mod calibrate_stats;
pub mod campaign;
pub mod episodes;
pub mod plots;
mod pool;
pub mod soak;
pub mod stats;
pub mod table;

pub use agreement::{agreement, Agreement};
pub use calibrate::{calibrate, CalibrationRun, CalibrationStats};
pub use episodes::{lite_episodes, Episodes};
pub use table::{table_digest, Cell, LiteTable, Run, Table, PAPER_TIERS};
