//! The two-sided sign-flip permutation test on paired differences (Sec. "Evaluation
//! Protocol": time-to-find, 20k resamples, failures censored at 900 s). Under the null
//! each paired difference is as likely negated, so the p value is the share of the 2^n
//! sign assignments whose |sum| is at least the observed |sum|; the observed assignment
//! (and its mirror) count among them.

use crate::rng::Rng;

/// The largest n [`sign_flip_exact`] enumerates (2^24 assignments, as two halves of 2^12).
pub const SIGN_FLIP_EXACT_MAX_N: usize = 24;

/// Float ties: an assignment's |sum| counts as reaching the observed one within this share
/// of sum |d_i| (the sums differ only in rounding when they tie).
const TIE_SHARE: f64 = 1e-9;

/// The named random stream of [`sign_flip_monte_carlo`].
const STREAM: &str = "eval/stats/sign_flip";

/// Exact two-sided sign-flip p over all 2^n assignments, statistic |sum|. `None` above
/// [`SIGN_FLIP_EXACT_MAX_N`] differences or for a non-finite one; no differences give 1.
pub fn sign_flip_exact(diffs: &[f64]) -> Option<f64> {
    let threshold = threshold(diffs)?;
    if diffs.len() > SIGN_FLIP_EXACT_MAX_N {
        return None;
    }
    if threshold <= 0.0 {
        return Some(1.0);
    }
    // Meet in the middle: every sum is a + b, a from the first half, b from the second.
    let (front, back) = diffs.split_at(diffs.len() / 2);
    let mut back_sums = half_sums(back);
    back_sums.sort_by(f64::total_cmp);
    let hits: u64 = half_sums(front)
        .iter()
        .map(|a| {
            let low = back_sums.partition_point(|b| a + b <= -threshold);
            let high = back_sums.len() - back_sums.partition_point(|b| a + b < threshold);
            (low + high) as u64
        })
        .sum();
    Some(hits as f64 / (1_u64 << diffs.len()) as f64)
}

/// Monte Carlo sign-flip p from `resamples` random assignments, seeded and deterministic
/// (the [`Rng`] stream `eval/stats/sign_flip` of `seed`). Counts the observed assignment
/// as one more: p = (1 + hits) / (1 + resamples), never 0 (Phipson and Smyth 2010).
/// `None` for a non-finite difference; no resamples give 1.
pub fn sign_flip_monte_carlo(diffs: &[f64], resamples: u32, seed: u64) -> Option<f64> {
    let threshold = threshold(diffs)?;
    let mut rng = Rng::new(seed, STREAM);
    let mut hits = 0_u64;
    for _ in 0..resamples {
        let mut sum = 0.0;
        let mut bits = 0_u64;
        for (i, d) in diffs.iter().enumerate() {
            if i % 64 == 0 {
                bits = rng.next_u64();
            }
            sum += if bits & 1 == 1 { *d } else { -*d };
            bits >>= 1;
        }
        hits += u64::from(sum.abs() >= threshold);
    }
    Some((1 + hits) as f64 / (1 + u64::from(resamples)) as f64)
}

/// The |sum| an assignment must reach: the observed |sum| less the tie tolerance. `None`
/// for a non-finite difference.
fn threshold(diffs: &[f64]) -> Option<f64> {
    if diffs.iter().any(|d| !d.is_finite()) {
        return None;
    }
    let observed: f64 = diffs.iter().sum();
    let scale: f64 = diffs.iter().map(|d| d.abs()).sum();
    Some(observed.abs() - TIE_SHARE * scale)
}

/// The signed sums of all 2^m assignments of `diffs` (m <= 12 here), each built from a
/// smaller one by one flip, so no sum carries more than m roundings.
fn half_sums(diffs: &[f64]) -> Vec<f64> {
    let all_negative: f64 = -diffs.iter().sum::<f64>();
    let mut sums = vec![all_negative; 1 << diffs.len()];
    for mask in 1..sums.len() {
        let low = mask.trailing_zeros() as usize;
        let rest = sums.get(mask & (mask - 1)).copied().unwrap_or(0.0);
        let flip = diffs.get(low).copied().unwrap_or(0.0);
        if let Some(sum) = sums.get_mut(mask) {
            *sum = rest + 2.0 * flip;
        }
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::stats::reference::{cases, close, num, nums};

    /// Every exact reference case, to 1e-12 (the p values are multiples of 2^-n).
    #[test]
    fn sign_flip_exact_matches_reference() {
        for case in &cases("sign_flip_exact") {
            let diffs = nums(case, "differences_s");
            let want = num(case, "p_two_sided_exact");
            let p = sign_flip_exact(&diffs);
            assert!(
                p.is_some_and(|p| close(p, want, 1e-12)),
                "{diffs:?}: {p:?} vs {want}"
            );
        }
    }

    /// 20k resamples land within 0.01 of the exact p on every reference case, and the same
    /// seed gives the same p.
    #[test]
    fn monte_carlo_is_near_exact_and_seeded() {
        for case in &cases("sign_flip_exact") {
            let diffs = nums(case, "differences_s");
            let exact = sign_flip_exact(&diffs).unwrap_or(f64::NAN);
            let mc = sign_flip_monte_carlo(&diffs, 20_000, 7).unwrap_or(f64::NAN);
            assert!(
                (mc - exact).abs() < 0.01,
                "{diffs:?}: {mc} vs exact {exact}"
            );
            assert_eq!(sign_flip_monte_carlo(&diffs, 20_000, 7), Some(mc));
        }
    }

    /// Against brute force over all 2^n sign vectors, with ties among non-integer values.
    #[test]
    fn exact_matches_brute_force() {
        let diffs = [0.1, 0.2, 0.3, -0.6, 1.5, -0.7, 0.25, 0.05, -1.1];
        let observed = diffs.iter().sum::<f64>().abs();
        let n = diffs.len();
        let hits = (0..1_u32 << n)
            .filter(|mask| {
                let s: f64 = (0..n)
                    .map(|i| {
                        if mask >> i & 1 == 1 {
                            diffs[i]
                        } else {
                            -diffs[i]
                        }
                    })
                    .sum();
                s.abs() >= observed - 1e-9
            })
            .count();
        let want = hits as f64 / f64::from(1_u32 << n);
        assert_eq!(sign_flip_exact(&diffs), Some(want));
    }

    /// Edges: nothing to flip, all zero, too many, not finite, no resamples, odd split.
    #[test]
    fn sign_flip_edges() {
        assert_eq!(sign_flip_exact(&[]), Some(1.0));
        assert_eq!(sign_flip_exact(&[0.0, 0.0]), Some(1.0));
        assert_eq!(sign_flip_exact(&[5.0]), Some(1.0));
        assert_eq!(
            sign_flip_exact(&[1.0; 24]),
            Some(2.0 / f64::from(1_u32 << 24))
        );
        assert_eq!(sign_flip_exact(&[1.0; 25]), None);
        assert_eq!(sign_flip_exact(&[1.0, f64::NAN]), None);
        assert_eq!(sign_flip_monte_carlo(&[1.0, f64::INFINITY], 10, 0), None);
        assert_eq!(sign_flip_monte_carlo(&[1.0, 2.0], 0, 0), Some(1.0));
        // 70 differences cross a 64-bit word of signs.
        let p = sign_flip_monte_carlo(&[1.0; 70], 1000, 3).unwrap_or(0.0);
        assert!((p - 1.0 / 1001.0).abs() < 1e-12, "{p}");
    }
}
