//! The share of episodes whose victim is not yet found, against time: Kaplan-Meier with
//! every censoring at the budget, which before the budget is 1 minus the empirical CDF of
//! the found times (the survival plot's curves).

/// The share of `times_s` not found by `t_s` (a failure, `None`, is never found; a find
/// at exactly `t_s` counts as found). `None` for no episodes.
pub fn survival_at(times_s: &[Option<f64>], t_s: f64) -> Option<f64> {
    if times_s.is_empty() {
        return None;
    }
    let open = times_s.iter().filter(|t| t.is_none_or(|t| t > t_s)).count();
    Some(open as f64 / times_s.len() as f64)
}

/// The survival curve as its corners `(t_s, share)`: `(0, share at 0)`, then one point
/// per distinct find time up to `censor_s` with the share just after it, and
/// `(censor_s, share at the budget)`. Draw it as a step: flat to each next time, then
/// down. Times that are not finite or past the budget count as failures; `None` for no
/// episodes.
pub fn survival_steps(times_s: &[Option<f64>], censor_s: f64) -> Option<Vec<(f64, f64)>> {
    let found_by_budget = |t: &&f64| t.is_finite() && **t <= censor_s;
    let mut found: Vec<f64> = times_s
        .iter()
        .flatten()
        .filter(found_by_budget)
        .copied()
        .collect();
    found.sort_by(f64::total_cmp);
    found.dedup();
    let censored: Vec<Option<f64>> = times_s
        .iter()
        .map(|t| t.filter(|t| found_by_budget(&t)))
        .collect();
    let mut steps = vec![(0.0, survival_at(&censored, 0.0)?)];
    for t_s in found.into_iter().filter(|&t| t > 0.0) {
        steps.push((t_s, survival_at(&censored, t_s)?));
    }
    steps.push((censor_s, survival_at(&censored, censor_s)?));
    Some(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Five episodes, two failures: 1 - ECDF of the three finds, counted by hand.
    #[test]
    fn survival_counts_by_hand() {
        let times = [Some(129.0), None, Some(333.5), Some(210.0), None];
        assert_eq!(survival_at(&times, 0.0), Some(1.0));
        assert_eq!(survival_at(&times, 128.9), Some(1.0));
        assert_eq!(survival_at(&times, 129.0), Some(0.8));
        assert_eq!(survival_at(&times, 300.0), Some(0.6));
        assert_eq!(survival_at(&times, 900.0), Some(0.4));
        assert_eq!(survival_at(&[], 10.0), None);
        let steps = survival_steps(&times, 900.0);
        let want = vec![
            (0.0, 1.0),
            (129.0, 0.8),
            (210.0, 0.6),
            (333.5, 0.4),
            (900.0, 0.4),
        ];
        assert_eq!(steps, Some(want));
    }

    /// Ties share one corner; a time past the budget is a failure; a find at 0 starts low.
    #[test]
    fn survival_steps_edges() {
        let times = [Some(0.0), Some(50.0), Some(50.0), Some(1000.0)];
        let want = vec![(0.0, 0.75), (50.0, 0.25), (900.0, 0.25)];
        assert_eq!(survival_steps(&times, 900.0), Some(want));
        assert_eq!(survival_steps(&[], 900.0), None);
    }
}
