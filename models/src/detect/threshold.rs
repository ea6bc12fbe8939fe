//! Thresholds of the change test of eqs. (10)–(14) (docs/model-reference.md §5.3, A10).
//!
//! The test counts the K of n test samples that fall inside the band [ψ̄ − ν, ψ̄ + ν] and
//! declares "changed" (H'_0) iff K < n_s. Two ways to choose n_s:
//!
//! - [`paper_ns`]: the paper's binomial bound, corrected (§5.3): K ~ Binomial(n, α), and n_s is
//!   the largest integer with `P(K ≤ n_s − 1) ≤ p_F`. It treats the band as known: its coverage
//!   is exactly α.
//! - [`beta_binomial_ns`]: the band is estimated. ν is the r-th smallest of the m reference
//!   deviations, r = ⌈α m⌉, so the band's coverage U is the r-th order statistic of m uniforms,
//!   U ~ Beta(r, m − r + 1), and K | U ~ Binomial(n, U): K is beta-binomial. n_s is the largest
//!   integer with `P(K ≤ n_s − 1) ≤ p_F` under that law. It is exact for independent samples and a
//!   known centre; a floor on ν only raises the coverage, so it keeps the bound.
//!
//! Sums run in log space (libm's `lgamma`), so they neither overflow nor lose the small tails.

/// ln C(n, k).
fn ln_choose(n: u32, k: u32) -> f64 {
    let (n, k) = (f64::from(n), f64::from(k));
    libm::lgamma(n + 1.0) - libm::lgamma(k + 1.0) - libm::lgamma(n - k + 1.0)
}

/// ln B(a, b).
fn ln_beta(a: f64, b: f64) -> f64 {
    libm::lgamma(a) + libm::lgamma(b) - libm::lgamma(a + b)
}

/// P(K ≤ k) for K ~ Binomial(n, p), 0 < p < 1; 0 for k < 0.
pub fn binomial_cdf(n: u32, p: f64, k: i64) -> f64 {
    if k < 0 {
        return 0.0;
    }
    let (lp, lq) = (libm::log(p), libm::log1p(-p));
    let top = k.min(i64::from(n)) as u32;
    (0..=top)
        .map(|i| libm::exp(ln_choose(n, i) + f64::from(i) * lp + f64::from(n - i) * lq))
        .sum::<f64>()
        .min(1.0)
}

/// P(K ≤ k) for K ~ BetaBinomial(n, a, b); 0 for k < 0.
pub fn beta_binomial_cdf(n: u32, a: f64, b: f64, k: i64) -> f64 {
    if k < 0 {
        return 0.0;
    }
    let lb = ln_beta(a, b);
    let top = k.min(i64::from(n)) as u32;
    (0..=top)
        .map(|i| libm::exp(ln_choose(n, i) + ln_beta(f64::from(i) + a, f64::from(n - i) + b) - lb))
        .sum::<f64>()
        .min(1.0)
}

/// The largest n_s in 0..=n with `cdf(n_s − 1) ≤ p_F` (n_s = 0 always qualifies: never alarm).
fn largest_ns(n: u32, p_f: f64, cdf: impl Fn(i64) -> f64) -> u32 {
    (0..=n).rev().find(|&ns| cdf(i64::from(ns) - 1) <= p_f).unwrap_or(0)
}

/// The paper's threshold (eq. (14), corrected reading, A10): the largest n_s with
/// `Σ_{m=0}^{n_s−1} C(N_1,m) α^m (1−α)^{N_1−m} ≤ p_F`.
pub fn paper_ns(n1: u32, alpha: f64, p_f: f64) -> u32 {
    largest_ns(n1, p_f, |k| binomial_cdf(n1, alpha, k))
}

/// The rank of the band's half-width among the m reference deviations: r = ⌈α m⌉, at least 1.
pub fn band_rank(m: u32, alpha: f64) -> u32 {
    (libm::ceil(alpha * f64::from(m) - 1e-9) as u32).clamp(1, m.max(1))
}

/// The corrected threshold for n test samples against a band estimated from m reference
/// samples (the beta-binomial law of the count, module docs).
pub fn beta_binomial_ns(n: u32, m: u32, alpha: f64, p_f: f64) -> u32 {
    let r = band_rank(m, alpha);
    let (a, b) = (f64::from(r), f64::from(m - r + 1));
    largest_ns(n, p_f, |k| beta_binomial_cdf(n, a, b, k))
}

/// The false-alarm probability a threshold achieves under the binomial law.
pub fn paper_pf(n1: u32, alpha: f64, ns: u32) -> f64 {
    binomial_cdf(n1, alpha, i64::from(ns) - 1)
}

/// The false-alarm probability a threshold achieves under the beta-binomial law.
pub fn beta_binomial_pf(n: u32, m: u32, alpha: f64, ns: u32) -> f64 {
    let r = band_rank(m, alpha);
    beta_binomial_cdf(n, f64::from(r), f64::from(m - r + 1), i64::from(ns) - 1)
}

/// Thresholds for every (n, m) up to a window's nominal sizes, for windows that lost samples
/// (missing packets): `ns(n, m)`.
#[derive(Clone, Debug, PartialEq)]
pub struct ThresholdTable {
    n_max: u32,
    m_max: u32,
    ns: Vec<u32>,
}

impl ThresholdTable {
    /// The corrected (beta-binomial) thresholds for n ≤ `n_max`, m ≤ `m_max`.
    pub fn beta_binomial(n_max: u32, m_max: u32, alpha: f64, p_f: f64) -> ThresholdTable {
        let mut ns = Vec::with_capacity(((n_max + 1) * (m_max + 1)) as usize);
        for n in 0..=n_max {
            for m in 0..=m_max {
                ns.push(if m == 0 { 0 } else { beta_binomial_ns(n, m, alpha, p_f) });
            }
        }
        ThresholdTable { n_max, m_max, ns }
    }

    /// The paper's binomial thresholds (m does not matter).
    pub fn binomial(n_max: u32, m_max: u32, alpha: f64, p_f: f64) -> ThresholdTable {
        let mut ns = Vec::with_capacity(((n_max + 1) * (m_max + 1)) as usize);
        for n in 0..=n_max {
            let t = paper_ns(n, alpha, p_f);
            ns.extend(std::iter::repeat_n(t, (m_max + 1) as usize));
        }
        ThresholdTable { n_max, m_max, ns }
    }

    /// n_s for n test and m reference samples (clamped to the table).
    pub fn ns(&self, n: u32, m: u32) -> u32 {
        let (n, m) = (n.min(self.n_max), m.min(self.m_max));
        self.ns[(n * (self.m_max + 1) + m) as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_reference_examples_hold() {
        // docs/model-reference.md §5.3, table of item 6 (p_F = 1e-3).
        for (n1, ns, pf) in [(50, 42, 7.6e-4), (25, 19, 1.7e-4), (10, 6, 6.4e-5), (100, 87, 4.6e-4)] {
            assert_eq!(paper_ns(n1, 0.95, 1e-3), ns, "N_1 = {n1}");
            let got = paper_pf(n1, 0.95, ns);
            assert!((got - pf).abs() / pf < 0.05, "N_1 = {n1}: P_F {got:e} vs {pf:e}");
        }
    }

    #[test]
    fn cdfs_are_distributions() {
        assert!((binomial_cdf(30, 0.3, 30) - 1.0).abs() < 1e-12);
        assert!((beta_binomial_cdf(30, 3.0, 2.0, 30) - 1.0).abs() < 1e-12);
        // BetaBinomial(n, 1, 1) is uniform on 0..=n.
        assert!((beta_binomial_cdf(9, 1.0, 1.0, 4) - 0.5).abs() < 1e-12);
        assert_eq!(binomial_cdf(5, 0.5, -1), 0.0);
    }

    #[test]
    fn an_estimated_band_needs_a_lower_threshold() {
        // The beta-binomial law has the fatter lower tail: for the same design the corrected
        // n_s is never above the paper's, and it achieves its design P_F under its own law.
        for &(n, m) in &[(10u32, 20u32), (10, 30), (50, 100)] {
            for &alpha in &[0.9, 0.95, 0.99] {
                let (p, c) = (paper_ns(n, alpha, 1e-3), beta_binomial_ns(n, m, alpha, 1e-3));
                assert!(c <= p, "n={n} m={m} α={alpha}: corrected {c} > paper {p}");
                assert!(beta_binomial_pf(n, m, alpha, c) <= 1e-3);
                assert!(c == n || beta_binomial_pf(n, m, alpha, c + 1) > 1e-3);
            }
        }
    }
}
