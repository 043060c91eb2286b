//! The exact McNemar test on discordant pairs (Sec. "Evaluation Protocol"): of the paired
//! episodes where exactly one method succeeds, `lost` are those HEROIC solves and the other
//! does not, `gained` the reverse. Under the null each discordant pair goes either way
//! with probability 1/2, so p = min(1, 2 P(X <= min(lost, gained))), X ~ Bin(lost + gained,
//! 1/2), computed in log space so that p keeps full relative precision down to the smallest normal
//! f64 (about 1e-308; below that it is 0).

/// ln 2 split in two (fdlibm's `ln2_hi`, its low 21 bits zero): `n * LN2_HI` is exact for
/// n < 2^21, so `n ln 2` loses nothing for the discordant counts this test sees.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
/// The rest of ln 2 after [`LN2_HI`] (fdlibm's `ln2_lo`).
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);

/// A discordant pairing and its exact two-sided McNemar p.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Discordant {
    /// Pairs HEROIC solves and the other method does not.
    pub lost: u64,
    /// Pairs the other method solves and HEROIC does not.
    pub gained: u64,
    /// [`mcnemar_exact`] of the two.
    pub p: f64,
}

/// Exact two-sided McNemar p: `min(1, 2 P(X <= min(lost, gained)))`, X ~ Bin(lost +
/// gained, 1/2). No discordant pairs give 1.
pub fn mcnemar_exact(lost: u64, gained: u64) -> f64 {
    let n = lost.saturating_add(gained);
    let k = lost.min(gained);
    if 2 * u128::from(k) >= u128::from(n) {
        return 1.0; // P(X <= n/2) >= 1/2 already
    }
    // ln P(X <= k) = ln C(n, k) - n ln 2 + ln sum_{i <= k} C(n, i) / C(n, k).
    let ln_p = ln_binomial(n, k) + ln_tail_ratio(n, k) + ln_2_times(1) - ln_2_times(n);
    ln_p.exp().min(1.0)
}

/// The paper's least-favourable McNemar: with `a` HEROIC and `b` other successes out of
/// `n` paired episodes, `lost - gained = a - b` is fixed by the marginals and `lost +
/// gained` is taken as large as they allow, `min(a + b, 2n - a - b)`, which gives the
/// largest p the marginals admit. `a < b` gives `gained > lost`. `None` when `a` or `b`
/// exceeds `n`.
pub fn mcnemar_least_favourable(a: u64, b: u64, n: u64) -> Option<Discordant> {
    if a > n || b > n {
        return None;
    }
    // a + b and 2n - a - b have the parity of a - b, so the halves below are whole.
    let total = (a + b).min(2 * n - a - b);
    let (more, fewer) = (a.max(b), a.min(b));
    let spread = more - fewer;
    let (high, low) = ((total + spread) / 2, (total - spread) / 2);
    let (lost, gained) = if a >= b { (high, low) } else { (low, high) };
    Some(Discordant {
        lost,
        gained,
        p: mcnemar_exact(lost, gained),
    })
}

/// `m ln 2`, exact to the last bit of the product.
fn ln_2_times(m: u64) -> f64 {
    let m = m as f64;
    m * LN2_HI + m * LN2_LO
}

/// ln C(n, k) as a compensated (Neumaier) sum of ln((n - i) / (i + 1)), i < k.
fn ln_binomial(n: u64, k: u64) -> f64 {
    let (mut sum, mut carry) = (0.0_f64, 0.0_f64);
    for i in 0..k {
        let term = ((n - i) as f64 / (i + 1) as f64).ln();
        let next = sum + term;
        carry += if sum.abs() >= term.abs() {
            (sum - next) + term
        } else {
            (term - next) + sum
        };
        sum = next;
    }
    sum + carry
}

/// ln of sum_{i <= k} C(n, i) / C(n, k) (at least 0), for k < n / 2: the terms fall
/// geometrically from i = k down, so the sum stops once they no longer count.
fn ln_tail_ratio(n: u64, k: u64) -> f64 {
    let (mut ratio, mut sum) = (1.0_f64, 1.0_f64);
    for i in (1..=k).rev() {
        // C(n, i - 1) / C(n, i) = i / (n - i + 1)
        ratio *= i as f64 / (n - i + 1) as f64;
        sum += ratio;
        if ratio < sum * 1e-18 {
            break;
        }
    }
    sum.ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::stats::reference::{cases, close, num};

    /// Every `mcnemar_exact` reference case to 1e-12 relative, down to p = 1.7e-65.
    #[test]
    fn mcnemar_exact_matches_reference() {
        for case in &cases("mcnemar_exact") {
            let (lost, gained) = (num(case, "lost") as u64, num(case, "gained") as u64);
            let p = mcnemar_exact(lost, gained);
            let want = num(case, "p_two_sided");
            assert!(close(p, want, 1e-12), "{lost}:{gained}: {p} vs {want}");
            assert_eq!(p, mcnemar_exact(gained, lost), "symmetric in its arguments");
        }
    }

    /// Against exact integer arithmetic (u128 binomial sums) for every (lost, gained) with
    /// lost + gained <= 120, an independent route to the same p.
    #[test]
    fn mcnemar_exact_matches_integer_sums() {
        for n in 0..=120_u64 {
            let mut row = vec![1_u128]; // C(n, i), i = 0..=n
            for i in 0..n {
                let last = row.last().copied().unwrap_or(1);
                row.push(last * u128::from(n - i) / u128::from(i + 1));
            }
            for lost in 0..=n {
                let k = lost.min(n - lost) as usize;
                let tail: u128 = row.iter().take(k + 1).sum();
                let want = (2.0 * tail as f64 / 2f64.powi(n as i32)).min(1.0);
                let p = mcnemar_exact(lost, n - lost);
                assert!(close(p, want, 1e-13), "{lost}:{}: {p} vs {want}", n - lost);
            }
        }
    }

    /// The least-favourable pairing: counts exactly, p to 1e-12, both orders of a and b.
    #[test]
    fn least_favourable_matches_reference() {
        for case in &cases("mcnemar_least_favourable") {
            let (a, b, n) = (num(case, "a"), num(case, "b"), num(case, "n"));
            let (a, b, n) = (a as u64, b as u64, n as u64);
            let got = mcnemar_least_favourable(a, b, n);
            let want_lost = num(case, "lost") as u64;
            let want_gained = num(case, "gained") as u64;
            let want_p = num(case, "p_two_sided");
            let Some(got) = got else {
                panic!("{a} vs {b} of {n}: no pairing");
            };
            assert_eq!(
                (got.lost, got.gained),
                (want_lost, want_gained),
                "{a} vs {b}"
            );
            assert!(
                close(got.p, want_p, 1e-12),
                "{a} vs {b}: {} vs {want_p}",
                got.p
            );
            let swapped = mcnemar_least_favourable(b, a, n);
            let swapped = swapped.map(|d| (d.lost, d.gained, d.p));
            assert_eq!(swapped, Some((want_gained, want_lost, got.p)), "{b} vs {a}");
        }
    }

    /// Edges: counts above n, all or none solved by both, one method perfect.
    #[test]
    fn least_favourable_edges() {
        assert_eq!(mcnemar_least_favourable(301, 10, 300), None);
        assert_eq!(mcnemar_least_favourable(10, 301, 300), None);
        let none = mcnemar_least_favourable(0, 0, 300).map(|d| (d.lost, d.gained, d.p));
        assert_eq!(none, Some((0, 0, 1.0)));
        let all = mcnemar_least_favourable(300, 300, 300).map(|d| (d.lost, d.gained, d.p));
        assert_eq!(all, Some((0, 0, 1.0)));
        // HEROIC perfect: every other failure is a loss, nothing gained.
        let perfect = mcnemar_least_favourable(300, 250, 300).map(|d| (d.lost, d.gained));
        assert_eq!(perfect, Some((50, 0)));
        assert_eq!(mcnemar_least_favourable(0, 0, 0).map(|d| d.p), Some(1.0));
    }

    /// The split ln 2 adds up to ln 2.
    #[test]
    fn ln2_split_is_ln2() {
        assert_eq!(LN2_HI + LN2_LO, std::f64::consts::LN_2);
        assert!(LN2_LO.abs() < 1e-9);
    }

    /// Thousands of discordant pairs stay finite and ordered (no overflow to 0 or NaN).
    #[test]
    fn mcnemar_exact_large_counts() {
        let p = mcnemar_exact(2600, 2400);
        assert!(p > 0.0 && p < 0.01, "{p}");
        let tiny = mcnemar_exact(1100, 100);
        assert!(tiny > 0.0 && tiny < 1e-150, "{tiny}");
        assert_eq!(mcnemar_exact(3000, 100), 0.0, "below f64's range");
        assert!(mcnemar_exact(2600, 2500) > p);
    }
}
