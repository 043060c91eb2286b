//! The paper's evaluation statistics (Sec. "Evaluation Protocol"): every comparison is
//! paired on seeds; success is tested with an exact McNemar test on the discordant pairs
//! ([`mcnemar_exact`], and [`mcnemar_least_favourable`] for the pairing most unfavourable
//! to HEROIC that the marginals allow), time-to-find with a two-sided sign-flip
//! permutation test on the paired differences ([`sign_flip_exact`],
//! [`sign_flip_monte_carlo`] with 20k resamples), failures censored at the 900 s budget
//! ([`censored_median`], [`survival_at`]). Success rates carry a 95% Wilson interval
//! ([`wilson_95`]).
//!
//! Pure functions of plain numbers, in f64, with no I/O. Invalid input (a count above its
//! total, a non-finite time) gives `None`, never a panic. The unit tests compare against
//! `reference.json`, a copy of `shared/spec/stats-reference.json` (values computed
//! independently of the project) kept in the repository so that a clean clone tests the
//! same numbers.

pub mod mcnemar;
pub mod median;
pub mod sign_flip;
pub mod survival;
pub mod wilson;

pub use mcnemar::{mcnemar_exact, mcnemar_least_favourable, Discordant};
pub use median::{censored_median, delta_t_s};
pub use sign_flip::{sign_flip_exact, sign_flip_monte_carlo, SIGN_FLIP_EXACT_MAX_N};
pub use survival::{survival_at, survival_steps};
pub use wilson::{wilson_95, Z_95};

#[cfg(test)]
mod reference;
