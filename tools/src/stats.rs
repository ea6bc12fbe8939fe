//! Statistics of samples and rates: the one place `tools` computes a median, a quantile or an
//! interval, each named for what it computes.
//!
//! Samples are `f64` slices in any order (sorted here with `total_cmp`, so NaN sorts last and
//! never panics); an empty sample has no median or quantile (`None`). Nothing here reads a
//! clock or a random number: the same sample gives the same figure on every machine.

/// The median: the middle value of the sorted sample, or the mean of the two middle values
/// when the sample has an even size. `None` when empty.
pub fn median(xs: &[f64]) -> Option<f64> {
    let v = sorted(xs);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

/// The upper median: the value of rank ⌊n/2⌋ + 1 of the sorted sample (the median when n is
/// odd, the larger of the two middle values when it is even). `None` when empty. Kept for
/// `idcfd calibrate`, whose printed "median of run maxima" has always been this figure.
pub fn upper_median(xs: &[f64]) -> Option<f64> {
    let v = sorted(xs);
    v.get(v.len() / 2).copied()
}

/// The arithmetic mean; `None` when empty.
pub fn mean(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() { None } else { Some(xs.iter().sum::<f64>() / xs.len() as f64) }
}

/// The mean and its normal-approximation 95 % interval (mean ± 1.96 s/√n, s the sample
/// standard deviation). NaN for an empty sample; the point interval for a single value.
pub fn mean_ci95_normal(xs: &[f64]) -> (f64, [f64; 2]) {
    let n = xs.len() as f64;
    if xs.is_empty() {
        return (f64::NAN, [f64::NAN, f64::NAN]);
    }
    let mean = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (mean, [mean, mean]);
    }
    let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    let half = 1.959_963_984_540_054 * libm::sqrt(var / n);
    (mean, [mean - half, mean + half])
}

/// The exact (Clopper–Pearson) one-sided 95 % upper bound of a rate with `x` events in `n`
/// trials: the p with P(X ≤ x; n, p) = 0.05, by bisection to the last bit. `None` for no
/// trials (or more than `u32::MAX` of them), 1 when every trial was an event.
pub fn clopper_pearson_upper_95(x: u64, n: u64) -> Option<f64> {
    binomial_upper(x, n, 0.05)
}

/// The exact (Clopper–Pearson) two-sided 95 % interval of a rate with `x` events in `n` trials:
/// [p_lo, p_hi] with P(X ≥ x; n, p_lo) = 0.025 and P(X ≤ x; n, p_hi) = 0.025 (the quantiles
/// 0.025 of Beta(x, n − x + 1) and 0.975 of Beta(x + 1, n − x)), each by bisection to the last
/// bit; p_lo = 0 when x = 0 and p_hi = 1 when x = n. `None` for no trials (or more than
/// `u32::MAX` of them, or x > n).
pub fn clopper_pearson_95(x: u64, n: u64) -> Option<[f64; 2]> {
    if x > n {
        return None;
    }
    let hi = binomial_upper(x, n, 0.025)?;
    // P(X ≥ x; n, p) = P(n − X ≤ n − x; n, 1 − p): the lower end mirrors an upper one.
    let lo = if x == 0 { 0.0 } else { 1.0 - binomial_upper(n - x, n, 0.025)? };
    Some([lo, hi])
}

/// The p with P(X ≤ x; n, p) = `alpha` (X binomial), by bisection on [x/n, 1]: the exact
/// one-sided upper confidence bound at level 1 − alpha. `None` for no trials or more than
/// `u32::MAX`; 1 when x ≥ n.
fn binomial_upper(x: u64, n: u64, alpha: f64) -> Option<f64> {
    if n == 0 {
        return None;
    }
    if x >= n {
        return Some(1.0);
    }
    let (n32, x) = (u32::try_from(n).ok()?, x as i64);
    let (mut lo, mut hi) = (x as f64 / n as f64, 1.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if models::detect::threshold::binomial_cdf(n32, mid, x) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi)
}

/// The quantile q ∈ [0, 1] by linear interpolation between order statistics (Hyndman and Fan's
/// type 7, the default of R's `quantile` and numpy's `percentile`): with the sorted sample
/// x₀ ≤ … ≤ x_{n−1} and h = q (n − 1), x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋+1 − x_⌊h⌋). q = 0.5 is the
/// median, q = 0 the minimum, q = 1 the maximum. `None` when empty.
pub fn quantile_linear(xs: &[f64], q: f64) -> Option<f64> {
    let v = sorted(xs);
    let last = v.len().checked_sub(1)?;
    let h = q.clamp(0.0, 1.0) * last as f64;
    let i = (libm::floor(h) as usize).min(last);
    let next = v[(i + 1).min(last)];
    Some(v[i] + (h - i as f64) * (next - v[i]))
}

fn sorted(xs: &[f64]) -> Vec<f64> {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_of_an_even_sample_is_the_mean_of_its_two_middle_values() {
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[]), None);
    }

    #[test]
    fn the_upper_median_of_an_even_sample_is_its_larger_middle_value() {
        assert_eq!(upper_median(&[4.0, 1.0, 3.0, 2.0]), Some(3.0));
        assert_eq!(upper_median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(upper_median(&[]), None);
    }

    #[test]
    fn the_normal_interval_is_symmetric_about_the_mean() {
        let (m, [lo, hi]) = mean_ci95_normal(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!((m - lo - (hi - m)).abs() < 1e-12 && hi > m);
        assert_eq!(mean_ci95_normal(&[7.0]), (7.0, [7.0, 7.0]));
        assert!(mean_ci95_normal(&[]).0.is_nan());
    }

    #[test]
    fn zero_events_in_n_trials_bound_the_rate_near_three_over_n() {
        // The "rule of three": -ln(0.05) / n ≈ 3 / n for large n.
        let b = clopper_pearson_upper_95(0, 1000).unwrap();
        assert!((b - (1.0 - libm::pow(0.05, 1.0 / 1000.0))).abs() < 1e-9, "{b}");
        assert_eq!(clopper_pearson_upper_95(5, 5), Some(1.0));
        assert_eq!(clopper_pearson_upper_95(0, 0), None);
    }

    #[test]
    fn the_two_sided_exact_interval_matches_the_beta_quantiles() {
        // Reference values: the 0.025 and 0.975 quantiles of the beta laws (equal to R's
        // binom.test for 1/10 and 5/10), computed with mpmath at 40 digits from the binomial
        // sums; the closed forms for x = 0 and x = n are 1 − 0.025^(1/n) and 0.025^(1/n).
        let cases: [(u64, u64, f64, f64); 7] = [
            (0, 10, 0.0, 0.308_497_107_818_761),
            (1, 10, 0.002_528_578_544_461_78, 0.445_016_117_028_195),
            (5, 10, 0.187_086_028_447_399, 0.812_913_971_552_601),
            (10, 10, 0.691_502_892_181_239, 1.0),
            (3, 20, 0.032_070_937_185_463_7, 0.378_926_826_545_314),
            (99, 100, 0.945_540_614_607_919, 0.999_746_853_967_023),
            (8, 34_195, 0.000_101_009_249_376_154, 0.000_460_927_033_921_046),
        ];
        for (x, n, lo, hi) in cases {
            let [l, h] = clopper_pearson_95(x, n).unwrap();
            assert!((l - lo).abs() < 1e-12 && (h - hi).abs() < 1e-12, "{x}/{n}: [{l}, {h}]");
        }
        let [_, h] = clopper_pearson_95(0, 1000).unwrap();
        assert!((h - (1.0 - libm::pow(0.025, 1.0 / 1000.0))).abs() < 1e-12, "{h}");
        assert_eq!(clopper_pearson_95(0, 0), None);
        assert_eq!(clopper_pearson_95(3, 2), None);
    }

    #[test]
    fn linear_quantiles_interpolate_between_order_statistics() {
        let xs = [5.0, 1.0, 4.0, 2.0, 3.0, 6.0, 7.0, 8.0, 9.0, 10.0];
        assert_eq!(quantile_linear(&xs, 0.5), median(&xs));
        assert_eq!(quantile_linear(&xs, 0.0), Some(1.0));
        assert_eq!(quantile_linear(&xs, 1.0), Some(10.0));
        // h = 0.9 × 9 = 8.1: 9 + 0.1 × (10 − 9); numpy.percentile(xs, [10, 90]) = [1.9, 9.1].
        assert!((quantile_linear(&xs, 0.9).unwrap() - 9.1).abs() < 1e-12);
        assert!((quantile_linear(&xs, 0.1).unwrap() - 1.9).abs() < 1e-12);
        assert_eq!(quantile_linear(&[7.0], 0.9), Some(7.0));
        assert_eq!(quantile_linear(&[], 0.5), None);
    }
}
