//! The Wilson score interval for a binomial proportion (the success rates' 95% intervals
//! in the evaluation's tables and plots): unlike the normal approximation it stays inside
//! [0, 1] and is not empty at 0 or n successes.

/// The two-sided 95% normal quantile, Phi^-1(0.975).
pub const Z_95: f64 = 1.959_963_984_540_054;

/// The 95% Wilson score interval `(low, high)` of `successes` out of `n`:
/// (p + z^2/2n -+ z sqrt(p(1 - p)/n + z^2/4n^2)) / (1 + z^2/n), p = successes / n, with
/// `low` exactly 0 at no successes and `high` exactly 1 at all. `None` for `n = 0` or
/// `successes > n`.
pub fn wilson_95(successes: u64, n: u64) -> Option<(f64, f64)> {
    if n == 0 || successes > n {
        return None;
    }
    let (k, n_f) = (successes as f64, n as f64);
    let p = k / n_f;
    let z2 = Z_95 * Z_95;
    let denominator = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denominator;
    let half = Z_95 * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt() / denominator;
    let low = if successes == 0 { 0.0 } else { centre - half };
    let high = if successes == n { 1.0 } else { centre + half };
    Some((low.max(0.0), high.min(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::stats::reference::{cases, close, num};

    /// Every reference case to 1e-12 relative (0 and 1 exactly).
    #[test]
    fn wilson_matches_reference() {
        for case in &cases("wilson_95") {
            let (k, n) = (num(case, "successes") as u64, num(case, "n") as u64);
            let (want_low, want_high) = (num(case, "low"), num(case, "high"));
            let Some((low, high)) = wilson_95(k, n) else {
                panic!("{k}/{n}: no interval");
            };
            assert!(
                close(low, want_low, 1e-12),
                "{k}/{n} low {low} vs {want_low}"
            );
            assert!(
                close(high, want_high, 1e-12),
                "{k}/{n} high {high} vs {want_high}"
            );
        }
    }

    /// No trials or more successes than trials have no interval; intervals mirror.
    #[test]
    fn wilson_edges() {
        assert_eq!(wilson_95(0, 0), None);
        assert_eq!(wilson_95(11, 10), None);
        let (low, high) = wilson_95(3, 17).unwrap_or_default();
        let (mirror_low, mirror_high) = wilson_95(14, 17).unwrap_or_default();
        assert!(close(low, 1.0 - mirror_high, 1e-12) && close(high, 1.0 - mirror_low, 1e-12));
    }
}
