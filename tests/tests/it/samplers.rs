//! The samplers: a canary of their first draws (any change of RNG or algorithm is a reviewed
//! diff) and distribution checks with explicit confidence bounds.
//!
//! Each check compares the sample mean and variance of n = 100 000 draws with the exact moments:
//! the mean within z·σ/√n and the variance within z·σ²·√((κ − 1)/n), κ the exact kurtosis, with
//! z = 4.5 (a two-sided tail of 7e-6 per check under the normal approximation). The seeds are
//! fixed, so the checks are deterministic; the bounds say what a correct sampler must meet.

use std::fmt::Write as _;

use engine::Stream;

const N: usize = 100_000;
const Z: f64 = 4.5;

fn canary_line(out: &mut String, name: &str, xs: &[f64]) {
    let values: Vec<String> = xs.iter().map(|x| format!("{x:.12} ({:016x})", x.to_bits())).collect();
    writeln!(out, "{name}:").unwrap();
    for v in values {
        writeln!(out, "  {v}").unwrap();
    }
}

#[test]
fn sampler_canary() {
    let mut s = Stream::new(42, "canary");
    let mut out = String::new();
    let raw: Vec<String> = (0..4).map(|_| format!("{:016x}", s.next_u64())).collect();
    writeln!(out, "next_u64: {}", raw.join(" ")).unwrap();
    canary_line(&mut out, "uniform", &(0..4).map(|_| s.uniform()).collect::<Vec<_>>());
    canary_line(&mut out, "normal(0,1)", &(0..4).map(|_| s.std_normal()).collect::<Vec<_>>());
    canary_line(&mut out, "exponential(2)", &(0..4).map(|_| s.exponential(2.0)).collect::<Vec<_>>());
    let bern: Vec<String> = (0..16).map(|_| u8::from(s.bernoulli(0.3)).to_string()).collect();
    writeln!(out, "bernoulli(0.3): {}", bern.join("")).unwrap();
    let below: Vec<String> = (0..8).map(|_| s.below(10).to_string()).collect();
    writeln!(out, "below(10): {}", below.join(" ")).unwrap();
    let small: Vec<String> = (0..8).map(|_| s.binomial(9, 0.2).to_string()).collect();
    writeln!(out, "binomial(9, 0.2): {}", small.join(" ")).unwrap();
    let large: Vec<String> = (0..8).map(|_| s.binomial(10_000, 0.3).to_string()).collect();
    writeln!(out, "binomial(10000, 0.3): {}", large.join(" ")).unwrap();
    let flipped: Vec<String> = (0..8).map(|_| s.binomial(50, 0.9).to_string()).collect();
    writeln!(out, "binomial(50, 0.9): {}", flipped.join(" ")).unwrap();
    writeln!(out, "stream_id(\"airship/3/gps\"): {:016x}", engine::stream_id("airship/3/gps")).unwrap();
    crate::golden!("sampler_canary", out);
}

/// Asserts sample mean and variance of `xs` against exact `mean`, `var` and kurtosis `kurt`.
fn check_moments(name: &str, xs: &[f64], mean: f64, var: f64, kurt: f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    let mean_tol = Z * (var / n).sqrt();
    let var_tol = Z * var * ((kurt - 1.0) / n).sqrt();
    assert!((m - mean).abs() <= mean_tol, "{name}: mean {m} vs {mean} ± {mean_tol}");
    assert!((v - var).abs() <= var_tol, "{name}: variance {v} vs {var} ± {var_tol}");
}

#[test]
fn uniform_has_the_moments_of_u01() {
    let mut s = Stream::new(1, "dist/uniform");
    let xs: Vec<f64> = (0..N).map(|_| s.uniform()).collect();
    assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
    check_moments("uniform", &xs, 0.5, 1.0 / 12.0, 1.8);
}

#[test]
fn normal_has_the_moments_of_n_mean_sd() {
    let mut s = Stream::new(1, "dist/normal");
    let xs: Vec<f64> = (0..N).map(|_| s.normal(3.0, 2.0)).collect();
    check_moments("normal", &xs, 3.0, 4.0, 3.0);
}

#[test]
fn exponential_has_the_moments_of_exp_rate() {
    let mut s = Stream::new(1, "dist/exponential");
    let xs: Vec<f64> = (0..N).map(|_| s.exponential(0.5)).collect();
    assert!(xs.iter().all(|x| x.is_finite() && *x >= 0.0));
    check_moments("exponential", &xs, 2.0, 4.0, 9.0);
}

#[test]
fn bernoulli_has_the_moments_of_bernoulli_p() {
    let mut s = Stream::new(1, "dist/bernoulli");
    let p = 0.3;
    let xs: Vec<f64> = (0..N).map(|_| f64::from(u8::from(s.bernoulli(p)))).collect();
    let pq = p * (1.0 - p);
    check_moments("bernoulli", &xs, p, pq, 3.0 + (1.0 - 6.0 * pq) / pq);
}

#[test]
fn below_is_uniform_over_its_range() {
    let mut s = Stream::new(1, "dist/below");
    let k = 7.0;
    let xs: Vec<f64> = (0..N).map(|_| s.below(7) as f64).collect();
    // Discrete uniform on 0..k: variance (k² − 1)/12, kurtosis 9/5 − 6/(5(k² − 1)) + 3 − 3.
    let var = (k * k - 1.0) / 12.0;
    let kurt = 3.0 - 6.0 * (k * k + 1.0) / (5.0 * (k * k - 1.0));
    check_moments("below", &xs, (k - 1.0) / 2.0, var, kurt);
}

#[test]
fn binomial_has_the_moments_of_binomial_n_p_in_every_branch() {
    // Inversion (n p < 10), chop-down (n p ≥ 10), and the p > 1/2 reflection of each.
    for (n, p) in [(9u64, 0.2), (40, 0.1), (200, 0.3), (10_000, 0.45), (9, 0.8), (1_000, 0.97)] {
        let mut s = Stream::new(1, &format!("dist/binomial/{n}/{p}"));
        let xs: Vec<f64> = (0..N).map(|_| s.binomial(n, p) as f64).collect();
        assert!(xs.iter().all(|x| *x <= n as f64));
        let nf = n as f64;
        let pq = p * (1.0 - p);
        check_moments(
            &format!("binomial({n}, {p})"),
            &xs,
            nf * p,
            nf * pq,
            3.0 + (1.0 - 6.0 * pq) / (nf * pq),
        );
    }
}
