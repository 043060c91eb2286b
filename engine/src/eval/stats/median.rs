//! Median time-to-find with failures censored at the budget (Sec. "Evaluation Protocol":
//! 900 s): a failed episode counts as the budget, so a median at the budget means at least
//! half the episodes never found the victim.

/// The median of `times_s` where `None` (a failure) counts as `censor_s` and a time past
/// the budget is clipped to it; an even count averages the middle two. `None` for no
/// episodes or a non-finite time or budget.
pub fn censored_median(times_s: &[Option<f64>], censor_s: f64) -> Option<f64> {
    if !censor_s.is_finite() {
        return None;
    }
    let mut sorted: Vec<f64> = times_s.iter().map(|t| t.unwrap_or(censor_s)).collect();
    if sorted.iter().any(|t| !t.is_finite()) {
        return None;
    }
    sorted.iter_mut().for_each(|t| *t = t.min(censor_s));
    sorted.sort_by(f64::total_cmp);
    let middle = sorted.len() / 2;
    let upper = *sorted.get(middle)?;
    if sorted.len() % 2 == 1 {
        return Some(upper);
    }
    Some((sorted.get(middle - 1)? + upper) / 2.0)
}

/// Delta t: HEROIC's censored median minus the other method's, seconds (negative when
/// HEROIC is faster). `None` where either median is.
pub fn delta_t_s(heroic_s: &[Option<f64>], other_s: &[Option<f64>], censor_s: f64) -> Option<f64> {
    Some(censored_median(heroic_s, censor_s)? - censored_median(other_s, censor_s)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::stats::reference::{cases, num, nums};

    /// The reference budget.
    const CENSOR_S: f64 = 900.0;

    /// Every reference case, its 900 s entries given once as times and once as failures.
    #[test]
    fn censored_median_matches_reference() {
        for case in &cases("censored_median") {
            let times = nums(case, "times_s");
            let want = num(case, "median_s");
            let as_times: Vec<_> = times.iter().copied().map(Some).collect();
            let as_failures: Vec<_> = times.iter().map(|&t| (t < CENSOR_S).then_some(t)).collect();
            assert_eq!(
                censored_median(&as_times, CENSOR_S),
                Some(want),
                "{times:?}"
            );
            assert_eq!(
                censored_median(&as_failures, CENSOR_S),
                Some(want),
                "{times:?}"
            );
        }
    }

    /// Edges: nothing, not finite, past the budget; delta t's sign.
    #[test]
    fn censored_median_edges() {
        assert_eq!(censored_median(&[], CENSOR_S), None);
        assert_eq!(censored_median(&[Some(f64::NAN)], CENSOR_S), None);
        assert_eq!(censored_median(&[Some(1.0)], f64::INFINITY), None);
        assert_eq!(
            censored_median(&[Some(1200.0), None], CENSOR_S),
            Some(900.0)
        );
        let heroic = [Some(129.0), Some(140.0), None];
        let other = [Some(200.0), None, None];
        assert_eq!(delta_t_s(&heroic, &other, CENSOR_S), Some(140.0 - 900.0));
        assert_eq!(delta_t_s(&heroic, &[], CENSOR_S), None);
    }
}
