//! Deterministic replay: a mission's own event log (`.events`, [`file`]) holds everything
//! that made the mission what it was (the scene, the mode, the settings and every operator
//! input with the step it arrived after), then every event and the outcome with the log's
//! hash. Because an episode is a pure function of those, [`Replay`] re-runs it and gets the
//! same events, and [`fork`] re-runs it with one more operator message at a chosen time (a
//! what-if branch), comparing the two logs ([`first_divergence`]).

pub mod file;
mod fork;
mod run;

pub use file::{EventsLog, EventsWriter, Header, EVENTS_FORMAT, EVENTS_FORMAT_VERSION};
pub use fork::{first_divergence, fork_inputs, Branch, Divergence, ForkPlan};
pub use run::Replay;
