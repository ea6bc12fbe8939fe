//! The change test of eqs. (10)–(13) on one heading sequence (docs/model-reference.md §5.3).
//!
//! At evaluation time t, with samples time-stamped in integer ns:
//! - reference window R: samples in (t − T_2, t − T_1], with T_2 = N_2 T_s and T_1 = N_1 T_s;
//! - ψ̄ = circular mean of R (`atan2(Σ sin, Σ cos)`); deviations are wrapped to (−π, π];
//! - ν = the r-th smallest |ψ − ψ̄| over R, r = ⌈α m⌉ (the empirical α-quantile, eq. (10)),
//!   times √((m + 1)/(m − 1)) for the estimated centre, floored at `nu_floor_rad`;
//! - test window W: samples in (t − T_1, t]; K = #{W inside the band};
//! - "changed" (H'_0) iff K < n_s(n, m), n = |W|, m = |R| (eq. (12) corrected).
//!
//! Windows are defined by duration, not by count, so that packets lost on the network only
//! shrink n and m; the threshold table then supplies n_s for the counts actually present.
//! Too few samples (less than half of either window) give no decision.

use std::collections::VecDeque;

use super::threshold::{ThresholdTable, band_rank};

/// Wraps an angle to (−π, π].
pub fn wrap(a: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let w = a - two_pi * libm::floor((a + core::f64::consts::PI) / two_pi);
    if w <= -core::f64::consts::PI { w + two_pi } else { w }
}

/// Settings of one change test.
#[derive(Clone, Debug, PartialEq)]
pub struct ChangeTestParams {
    /// T_1 = N_1 T_s, ns.
    pub test_ns: u64,
    /// T_2 = N_2 T_s, ns.
    pub window_ns: u64,
    /// Nominal spacing of the samples, ns (T_s, or the stride, or T_n).
    pub spacing_ns: u64,
    /// α, the band's coverage.
    pub alpha: f64,
    /// Floor on ν, rad.
    pub nu_floor_rad: f64,
    /// n_s by (n, m).
    pub table: ThresholdTable,
}

impl ChangeTestParams {
    /// Nominal test-window count N_1 of this spec.
    pub fn n_nominal(&self) -> u32 {
        (self.test_ns / self.spacing_ns) as u32
    }

    /// Nominal reference-window count N_2 − N_1 of this spec.
    pub fn m_nominal(&self) -> u32 {
        ((self.window_ns - self.test_ns) / self.spacing_ns) as u32
    }
}

/// One evaluation of the test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChangeEval {
    /// Test samples present.
    pub n: u32,
    /// Reference samples present.
    pub m: u32,
    /// Test samples inside the band.
    pub k: u32,
    /// The threshold used.
    pub ns: u32,
    /// ν, rad.
    pub nu_rad: f64,
    /// How far the test window's mean heading is from the reference window's, rad (≥ 0): the
    /// size of the change the test sees.
    pub shift_rad: f64,
    /// H'_0: the heading changed.
    pub changed: bool,
}

/// A time-stamped heading sequence covering the last T_2.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeadingSequence {
    samples: VecDeque<(u64, f64)>,
    scratch: Vec<f64>,
}

impl HeadingSequence {
    /// An empty sequence.
    pub fn new() -> HeadingSequence {
        HeadingSequence::default()
    }

    /// Appends a sample (times must not decrease; an older one is ignored) and forgets what
    /// is older than `keep_ns` before it.
    pub fn push(&mut self, t_ns: u64, psi_rad: f64, keep_ns: u64) {
        if self.samples.back().is_some_and(|(t, _)| *t >= t_ns) {
            return;
        }
        self.samples.push_back((t_ns, psi_rad));
        while self.samples.front().is_some_and(|(t, _)| t_ns - *t >= keep_ns) {
            self.samples.pop_front();
        }
    }

    /// Forgets every sample.
    pub fn clear(&mut self) {
        self.samples.clear();
    }

    /// Time of the newest sample, ns.
    pub fn newest_ns(&self) -> Option<u64> {
        self.samples.back().map(|(t, _)| *t)
    }

    /// The circular mean of the samples in (`from_ns`, `to_ns`], rad, and their count.
    fn circular_mean(&self, from_ns: u64, to_ns: u64) -> (f64, u32) {
        let (mut s, mut c, mut n) = (0.0, 0.0, 0u32);
        for &(t, psi) in &self.samples {
            if t > from_ns && t <= to_ns {
                s += libm::sin(psi);
                c += libm::cos(psi);
                n += 1;
            }
        }
        (libm::atan2(s, c), n)
    }

    /// Evaluates the test at `t_ns`.
    pub fn evaluate(&mut self, t_ns: u64, spec: &ChangeTestParams) -> Option<ChangeEval> {
        let test_from = t_ns.saturating_sub(spec.test_ns);
        let window_from = t_ns.saturating_sub(spec.window_ns);
        if t_ns < spec.window_ns {
            return None;
        }
        let (mean, m) = self.circular_mean(window_from, test_from);
        let (test_mean, n) = self.circular_mean(test_from, t_ns);
        if 2 * m < spec.m_nominal() || 2 * n < spec.n_nominal() || m == 0 || n == 0 {
            return None;
        }
        self.scratch.clear();
        self.scratch.extend(
            self.samples
                .iter()
                .filter(|(t, _)| *t > window_from && *t <= test_from)
                .map(|(_, psi)| wrap(psi - mean).abs()),
        );
        self.scratch.sort_by(f64::total_cmp);
        let r = band_rank(m, spec.alpha);
        // The reference deviations are taken from their own mean, which makes them smaller than a
        // new sample's by a factor √((m − 1)/(m + 1)) in variance for Gaussian samples: undo it.
        let centre = if m > 1 { (f64::from(m + 1) / f64::from(m - 1)).sqrt() } else { 1.0 };
        let nu = (self.scratch[(r - 1) as usize] * centre).max(spec.nu_floor_rad);
        let k = self
            .samples
            .iter()
            .filter(|(t, psi)| *t > test_from && *t <= t_ns && wrap(psi - mean).abs() <= nu)
            .count() as u32;
        let ns = spec.table.ns(n, m);
        let shift_rad = wrap(test_mean - mean).abs();
        Some(ChangeEval { n, m, k, ns, nu_rad: nu, shift_rad, changed: k < ns })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detect::threshold::{ThresholdTable, beta_binomial_ns, paper_ns};
    use engine::Stream;

    fn spec(table: ThresholdTable, floor: f64) -> ChangeTestParams {
        ChangeTestParams {
            test_ns: 5_000_000_000,
            window_ns: 15_000_000_000,
            spacing_ns: 500_000_000,
            alpha: 0.95,
            nu_floor_rad: floor,
            table,
        }
    }

    #[test]
    fn wrap_lands_in_the_half_open_interval() {
        use core::f64::consts::PI;
        for (a, w) in [(0.0, 0.0), (PI, PI), (-PI, PI), (3.0 * PI, PI), (2.0 * PI + 0.5, 0.5), (-0.5, -0.5)] {
            assert!((wrap(a) - w).abs() < 1e-12, "wrap({a}) = {} not {w}", wrap(a));
        }
    }

    #[test]
    fn a_heading_step_is_a_change_and_a_constant_heading_is_not() {
        let s = spec(ThresholdTable::beta_binomial(10, 20, 0.95, 1e-3), 0.0);
        let mut rng = Stream::new(3, "change-test");
        let mut q = HeadingSequence::new();
        let (mut steady, mut first) = (0, None);
        for k in 0..200u64 {
            let t = k * 500_000_000;
            let base = if k >= 100 { 1.0 } else { 3.1 }; // near ±π on purpose: wrap matters
            q.push(t, wrap(rng.normal(base, 0.02)), s.window_ns);
            if let Some(e) = q.evaluate(t, &s) {
                if (40..100).contains(&k) {
                    steady += usize::from(e.changed);
                }
                if k >= 100 && e.changed && first.is_none() {
                    first = Some(k);
                }
            }
        }
        assert_eq!(steady, 0, "false alarms on a constant heading");
        // The size of the change: the step, 2.1 rad (3.1 → 1.0), once the test window holds only
        // the new heading and the reference window only the old.
        let mut q2 = HeadingSequence::new();
        for k in 0..31u64 {
            q2.push(k * 500_000_000, if k > 20 { 1.0 } else { 3.1 }, s.window_ns);
        }
        let e = q2.evaluate(30 * 500_000_000, &s).expect("a full window");
        assert!((e.shift_rad - 2.1).abs() < 1e-9, "shift {}", e.shift_rad);
        // "Changed" once more than n − n_s of the 10 test samples are new.
        let ns = s.table.ns(10, 20);
        assert_eq!(first, Some(100 + 10 - ns as u64), "n_s = {ns}");
    }

    /// The point of the correction (docs/model-reference.md §10): on independent Gaussian samples with an
    /// estimated band, the paper's binomial threshold exceeds its design P_F many times over,
    /// and the beta-binomial one does not. 40 000 disjoint windows per threshold; the bounds
    /// are 99.9 % binomial limits.
    #[test]
    fn the_corrected_threshold_meets_its_design_on_independent_samples() {
        let p_f = 1e-2; // large enough to be measured precisely in a unit test
        let (paper, fixed) =
            (ThresholdTable::binomial(10, 20, 0.95, p_f), ThresholdTable::beta_binomial(10, 20, 0.95, p_f));
        assert_eq!(paper.ns(10, 20), paper_ns(10, 0.95, p_f));
        assert_eq!(fixed.ns(10, 20), beta_binomial_ns(10, 20, 0.95, p_f));
        let mut rng = Stream::new(11, "change-test/iid");
        let windows = 40_000u32;
        let (mut fa_paper, mut fa_fixed) = (0u32, 0u32);
        let (sp, sf) = (spec(paper, 0.0), spec(fixed, 0.0));
        let mut q = HeadingSequence::new();
        for w in 0..u64::from(windows) {
            q.clear();
            let t0 = w * 100_000_000_000;
            for k in 1..=30u64 {
                q.push(t0 + k * 500_000_000, rng.normal(0.3, 0.05), sp.window_ns);
            }
            let t = t0 + 30 * 500_000_000;
            fa_paper += u32::from(q.evaluate(t, &sp).is_some_and(|e| e.changed));
            fa_fixed += u32::from(q.evaluate(t, &sf).is_some_and(|e| e.changed));
        }
        let rate = |x: u32| f64::from(x) / f64::from(windows);
        let upper = p_f + 3.29 * (p_f * (1.0 - p_f) / f64::from(windows)).sqrt();
        assert!(rate(fa_fixed) <= upper, "corrected: {} > {upper}", rate(fa_fixed));
        assert!(rate(fa_paper) > 3.0 * p_f, "paper: {} (expected far above {p_f})", rate(fa_paper));
    }
}
