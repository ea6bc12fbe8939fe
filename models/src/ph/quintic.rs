//! The planar PH quintic: Hermite interpolation between two poses (Farouki & Neff 1995), in the
//! complex form of docs/model-reference.md §4.1–4.2.
//!
//! `r'(t) = w(t)²` with `w(t) = w₀(1−t)² + 2w₁(1−t)t + w₂t²`, so the parametric speed
//! `σ(t) = |w(t)|²` is a polynomial and the arc length is exact. Of the four formal solutions
//! (signs s₀, s₂ of √d₀, √d₁), the one with the smallest absolute rotation index is kept, with
//! the smaller max |κ| as the tie-break; never the shortest (two of the four share a length).

use super::complex::C64;

/// Samples used for locating max |κ|.
pub const SAMPLES: usize = 2000;

/// A start or end pose: position (m) and heading (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Position, m.
    pub pos: C64,
    /// Heading, rad.
    pub heading_rad: f64,
}

/// One PH quintic segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhQuintic {
    /// r(0).
    pub p0: C64,
    /// Coefficients of w(t) in Bernstein form.
    pub w: [C64; 3],
}

fn bernstein5(p: &[C64; 6], t: f64) -> C64 {
    // de Casteljau: numerically stable, exact at t = 0 and t = 1.
    let mut q = *p;
    for level in 1..6 {
        for i in 0..6 - level {
            q[i] = q[i].scale(1.0 - t) + q[i + 1].scale(t);
        }
    }
    q[0]
}

impl PhQuintic {
    /// w(t).
    pub fn w_at(&self, t: f64) -> C64 {
        let [w0, w1, w2] = self.w;
        let s = 1.0 - t;
        w0.scale(s * s) + w1.scale(2.0 * s * t) + w2.scale(t * t)
    }

    /// w'(t).
    pub fn dw_at(&self, t: f64) -> C64 {
        let [w0, w1, w2] = self.w;
        (w1 - w0).scale(2.0 * (1.0 - t)) + (w2 - w1).scale(2.0 * t)
    }

    /// The Bézier control points P₀..P₅.
    pub fn control_points(&self) -> [C64; 6] {
        let [w0, w1, w2] = self.w;
        let mut p = [self.p0; 6];
        p[1] = p[0] + (w0 * w0).scale(0.2);
        p[2] = p[1] + (w0 * w1).scale(0.2);
        p[3] = p[2] + ((w1 * w1).scale(2.0) + w0 * w2).scale(1.0 / 15.0);
        p[4] = p[3] + (w1 * w2).scale(0.2);
        p[5] = p[4] + (w2 * w2).scale(0.2);
        p
    }

    /// r(t).
    pub fn position(&self, t: f64) -> C64 {
        bernstein5(&self.control_points(), t)
    }

    /// r'(t) = w(t)².
    pub fn hodograph(&self, t: f64) -> C64 {
        let w = self.w_at(t);
        w * w
    }

    /// σ(t) = |r'(t)| = |w(t)|².
    pub fn speed(&self, t: f64) -> f64 {
        self.w_at(t).norm_sqr()
    }

    /// Bernstein coefficients σ₀..σ₄ of the parametric speed.
    pub fn speed_coefficients(&self) -> [f64; 5] {
        let [w0, w1, w2] = self.w;
        [
            w0.norm_sqr(),
            (w0 * w1.conj()).re,
            (2.0 * w1.norm_sqr() + (w0 * w2.conj()).re) / 3.0,
            (w1 * w2.conj()).re,
            w2.norm_sqr(),
        ]
    }

    /// Bernstein coefficients s₀..s₅ of the arc length s(t).
    pub fn arclength_coefficients(&self) -> [f64; 6] {
        let sigma = self.speed_coefficients();
        let mut s = [0.0; 6];
        for k in 1..6 {
            s[k] = s[k - 1] + sigma[k - 1] / 5.0;
        }
        s
    }

    /// Total arc length, m (exact).
    pub fn length(&self) -> f64 {
        self.speed_coefficients().iter().sum::<f64>() / 5.0
    }

    /// Arc length from 0 to t, m (exact).
    pub fn arclength(&self, t: f64) -> f64 {
        let s = self.arclength_coefficients();
        let mut q = s;
        for level in 1..6 {
            for i in 0..6 - level {
                q[i] = q[i] * (1.0 - t) + q[i + 1] * t;
            }
        }
        q[0]
    }

    /// The parameter t at arc length `s` (clamped to the segment), by Newton's method on the
    /// exact s(t), safeguarded by bisection.
    pub fn parameter_at(&self, s: f64) -> f64 {
        let total = self.length();
        if s <= 0.0 {
            return 0.0;
        }
        if s >= total {
            return 1.0;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut t = s / total;
        for _ in 0..50 {
            let f = self.arclength(t) - s;
            if f.abs() <= 1e-12 * total.max(1.0) {
                break;
            }
            if f > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let sigma = self.speed(t);
            let next = if sigma > 0.0 { t - f / sigma } else { f64::NAN };
            t = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        }
        t
    }

    /// Signed curvature κ(t) = 2 Im(w̄ w') / |w|⁴ (left turn positive), 1/m.
    pub fn curvature(&self, t: f64) -> f64 {
        let w = self.w_at(t);
        let dw = self.dw_at(t);
        let n = w.norm_sqr();
        2.0 * (w.conj() * dw).im / (n * n)
    }

    /// max |κ| over the segment: dense sampling, then golden-section refinement at the peak.
    pub fn curvature_max(&self) -> f64 {
        let n = SAMPLES;
        let (mut best_i, mut best) = (0, 0.0);
        for i in 0..=n {
            let k = self.curvature(i as f64 / n as f64).abs();
            if k > best || !k.is_finite() {
                best = k;
                best_i = i;
            }
        }
        if !best.is_finite() {
            return f64::INFINITY;
        }
        let (mut a, mut b) =
            ((best_i.saturating_sub(1)) as f64 / n as f64, ((best_i + 1).min(n)) as f64 / n as f64);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let c = b - g * (b - a);
            let d = a + g * (b - a);
            if self.curvature(c).abs() > self.curvature(d).abs() {
                b = d;
            } else {
                a = c;
            }
        }
        best.max(self.curvature(0.5 * (a + b)).abs())
    }

    /// q(t) = Im(w̄(t) w'(t)) in the power basis, (q₀, q₁, q₂): κ = 2q/|w|⁴, so the tangent
    /// angle 2 arg w(t) turns monotonically between the real roots of this quadratic. With
    /// w = a + bt + ct² (a = w₀, b = 2(w₁ − w₀), c = w₀ − 2w₁ + w₂): q = Im(āb) + 2 Im(āc) t +
    /// Im(b̄c) t² (the cubic term |c|² t³ is real).
    pub fn turning_quadratic(&self) -> [f64; 3] {
        let [w0, w1, w2] = self.w;
        let b = (w1 - w0).scale(2.0);
        let c = w0 - w1.scale(2.0) + w2;
        [(w0.conj() * b).im, 2.0 * (w0.conj() * c).im, (b.conj() * c).im]
    }

    /// The parameters in (0, 1) where the curvature changes sign (the roots of
    /// [`Self::turning_quadratic`]), in increasing order; at most two.
    pub fn inflections(&self) -> ([f64; 2], usize) {
        let [q0, q1, q2] = self.turning_quadratic();
        let mut roots = [0.0; 2];
        let mut n = 0;
        let mut push = |t: f64| {
            if t > 0.0 && t < 1.0 && t.is_finite() {
                roots[n] = t;
                n += 1;
            }
        };
        let scale = q0.abs().max(q1.abs()).max(q2.abs());
        if scale == 0.0 {
            return (roots, 0);
        }
        if q2.abs() <= 1e-14 * scale {
            if q1 != 0.0 {
                push(-q0 / q1);
            }
        } else {
            let disc = q1 * q1 - 4.0 * q2 * q0;
            if disc > 0.0 {
                // The stable pair: one root from the quadratic formula without cancellation, the
                // other from the product of the roots q₀/q₂.
                let h = -0.5 * (q1 + q1.signum() * disc.sqrt());
                let (r1, r2) = (h / q2, if h != 0.0 { q0 / h } else { f64::NAN });
                push(r1.min(r2));
                push(r1.max(r2));
            }
        }
        (roots, n)
    }

    /// Absolute rotation index (1/2π) ∫ |κ| ds, exact: the tangent angle θ(t) = 2 arg w(t) is
    /// monotone between the [`Self::inflections`], and on each such piece [ta, tb] it turns by
    /// 2Δ with Δ the change of arg w. w(t) traces a parabola (or a line) that does not pass
    /// through 0 on a regular quintic, so |Δ| < 2π on a piece, and the principal angle of
    /// w(tb)·w̄(ta), moved by 2π to the sign of q on the piece, is Δ itself: a tiny loop near a
    /// cusp, where arg w sweeps ≈ π within a sliver of t, counts its full turn.
    pub fn abs_rotation_index(&self) -> f64 {
        let two_pi = 2.0 * core::f64::consts::PI;
        let [q0, q1, q2] = self.turning_quadratic();
        let (roots, n) = self.inflections();
        let mut cuts = [0.0, 1.0, 1.0, 1.0];
        cuts[1..=n].copy_from_slice(&roots[..n]);
        cuts[n + 1] = 1.0;
        let mut total = 0.0;
        for piece in cuts[..=n + 1].windows(2) {
            let (ta, tb) = (piece[0], piece[1]);
            let mid = 0.5 * (ta + tb);
            let sign = q0 + mid * (q1 + mid * q2);
            let mut d = (self.w_at(tb) * self.w_at(ta).conj()).arg();
            if sign > 0.0 && d < 0.0 {
                d += two_pi;
            } else if sign < 0.0 && d > 0.0 {
                d -= two_pi;
            }
            total += d.abs();
        }
        total / core::f64::consts::PI
    }

    /// The unit tangent at t (direction of r'(t)).
    pub fn tangent(&self, t: f64) -> C64 {
        let h = self.hodograph(t);
        h.scale(1.0 / h.abs())
    }
}

/// The four formal Hermite interpolants from `a` to `b` with end-derivative magnitudes
/// `k0·|b − a|` and `k1·|b − a|`.
pub fn hermite_solutions(a: Pose, b: Pose, k0: f64, k1: f64) -> [PhQuintic; 4] {
    let chord = (b.pos - a.pos).abs();
    let d0 = C64::expi(a.heading_rad).scale(k0 * chord);
    let d1 = C64::expi(b.heading_rad).scale(k1 * chord);
    let mut out = [PhQuintic { p0: a.pos, w: [C64::default(); 3] }; 4];
    let mut i = 0;
    for s0 in [1.0, -1.0] {
        for s2 in [1.0, -1.0] {
            let w0 = d0.sqrt().scale(s0);
            let w2 = d1.sqrt().scale(s2);
            let inner = (b.pos - a.pos).scale(120.0) - (d0 + d1).scale(15.0) + (w0 * w2).scale(10.0);
            let w1 = (w0 + w2).scale(-0.75) + inner.sqrt().scale(0.25);
            out[i] = PhQuintic { p0: a.pos, w: [w0, w1, w2] };
            i += 1;
        }
    }
    out
}

/// The interpolant of choice: minimum absolute rotation index, then minimum max |κ|.
pub fn hermite(a: Pose, b: Pose, k0: f64, k1: f64) -> PhQuintic {
    select(hermite_solutions(a, b, k0, k1))
}

/// Of the candidates, the one with the smallest absolute rotation index (indices within 1e-6
/// count as tied), then the smallest max |κ|.
pub fn select(candidates: [PhQuintic; 4]) -> PhQuintic {
    let mut best: Option<(f64, f64, PhQuintic)> = None;
    for q in candidates {
        let (r, k) = (q.abs_rotation_index(), q.curvature_max());
        let better = match best {
            None => true,
            Some((br, bk, _)) => r < br - 1e-6 || ((r - br).abs() <= 1e-6 && k < bk),
        };
        if better {
            best = Some((r, k, q));
        }
    }
    best.map(|b| b.2).expect("four candidates")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_worked_example_of_model_reference_4_2() {
        let a = Pose { pos: C64::new(0.0, 0.0), heading_rad: 0.0 };
        let b = Pose { pos: C64::new(10.0, 5.0), heading_rad: core::f64::consts::FRAC_PI_2 };
        let q = hermite(a, b, 1.2, 1.2);
        assert!((q.abs_rotation_index() - 0.251).abs() < 0.0025, "{}", q.abs_rotation_index());
        assert!((q.curvature_max() - 0.2416).abs() < 0.2416 * 0.005, "{}", q.curvature_max());
        assert!((q.length() - 12.5624).abs() < 12.5624 * 0.005, "{}", q.length());
        let mut r: Vec<f64> =
            hermite_solutions(a, b, 1.2, 1.2).iter().map(PhQuintic::abs_rotation_index).collect();
        r.sort_by(f64::total_cmp);
        assert!(r[0] < 0.3 && r[1] > 0.8, "rotation indices {r:?}");
    }

    #[test]
    fn a_straight_pose_pair_gives_a_straight_line_at_unit_tangent_scale() {
        let a = Pose { pos: C64::new(1.0, 2.0), heading_rad: 0.3 };
        let b = Pose { pos: C64::new(1.0, 2.0) + C64::expi(0.3).scale(50.0), heading_rad: 0.3 };
        let q = hermite(a, b, 1.0, 1.0);
        assert!((q.length() - 50.0).abs() < 1e-9);
        assert!(q.curvature_max() < 1e-9);
    }

    /// Issue 19's reproducer: the sampled index (2 000 points) missed the full turn of the tiny
    /// loop of one candidate (index 0.13356 instead of 1.13356, max |κ| 1.4e30), so selection
    /// kept it over the candidate of index 0.13519 and max |κ| 0.845.
    #[test]
    fn selection_never_keeps_the_tiny_loop_near_a_cusp() {
        // As `idcfd path` reads them (degrees through `to_radians`).
        let a = Pose {
            pos: C64::new(-49.44905926087508, 53.193535930001474),
            heading_rad: 145.7394635720026f64.to_radians(),
        };
        let b = Pose {
            pos: C64::new(-53.499193816857264, 54.00543460591431),
            heading_rad: (-166.1805273134901f64).to_radians(),
        };
        let k = 2.4348625350107898;
        let mut r: Vec<f64> =
            hermite_solutions(a, b, k, k).iter().map(PhQuintic::abs_rotation_index).collect();
        r.sort_by(f64::total_cmp);
        let q = hermite(a, b, k, k);
        assert!(
            (q.abs_rotation_index() - 0.13519).abs() < 1e-5,
            "kept index {} of {r:?}",
            q.abs_rotation_index()
        );
        assert!((q.curvature_max() - 0.845).abs() < 1e-3, "kept max |κ| {}", q.curvature_max());
        assert!(
            r.iter().any(|x| (x - 1.13356).abs() < 1e-5),
            "the looping candidate's full turn counts: {r:?}"
        );
    }
}

#[cfg(test)]
mod properties {
    use super::*;
    use proptest::prelude::*;

    /// Adaptive Simpson quadrature of f on [a, b] to `tol`.
    #[allow(clippy::too_many_arguments)] // the textbook recursion's state, passed down
    fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
        #[allow(clippy::too_many_arguments)]
        fn step(
            f: &dyn Fn(f64) -> f64,
            a: f64,
            b: f64,
            fa: f64,
            fm: f64,
            fb: f64,
            whole: f64,
            tol: f64,
            depth: u32,
        ) -> f64 {
            let m = 0.5 * (a + b);
            let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
            let (flm, frm) = (f(lm), f(rm));
            let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
            let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
            if depth == 0 || (left + right - whole).abs() <= 15.0 * tol {
                return left + right + (left + right - whole) / 15.0;
            }
            step(f, a, m, fa, flm, fm, left, tol / 2.0, depth - 1)
                + step(f, m, b, fm, frm, fb, right, tol / 2.0, depth - 1)
        }
        let (fa, fm, fb) = (f(a), f(0.5 * (a + b)), f(b));
        step(f, a, b, fa, fm, fb, (b - a) / 6.0 * (fa + 4.0 * fm + fb), tol, 40)
    }

    fn pose() -> impl Strategy<Value = Pose> {
        (-100.0..100.0f64, -100.0..100.0f64, -3.2..3.2f64)
            .prop_map(|(x, y, h)| Pose { pos: C64::new(x, y), heading_rad: h })
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 1000,
            rng_seed: proptest::test_runner::RngSeed::Fixed(4),
            ..ProptestConfig::default()
        })]

        /// For every one of the four interpolants: |r'(t)|² = σ(t)² to 1e-12 relative; the end
        /// positions and tangent directions are interpolated to 1e-12; the closed-form length
        /// equals adaptive quadrature of |r'| to 1e-9 relative.
        #[test]
        fn ph_quintics_interpolate_exactly_and_have_exact_speed_and_length(
            a in pose(), b in pose(), k in 0.5..2.5f64,
        ) {
            let chord = (b.pos - a.pos).abs();
            prop_assume!(chord > 1e-3);
            for q in hermite_solutions(a, b, k, k) {
                // Rounding in the end point is relative to the coordinates summed to reach it:
                // the control points, which for the looping solutions lie far beyond the chord.
                let scale = q.control_points().iter().map(|p| p.abs()).fold(chord, f64::max);
                for i in 0..=20 {
                    let t = i as f64 / 20.0;
                    let h = q.hodograph(t);
                    let sigma = q.speed(t);
                    prop_assert!((h.norm_sqr() - sigma * sigma).abs() <= 1e-12 * sigma * sigma + 1e-300);
                }
                prop_assert!((q.position(0.0) - a.pos).abs() <= 1e-12 * scale);
                prop_assert!((q.position(1.0) - b.pos).abs() <= 1e-12 * scale, "end {:?} vs {:?}", q.position(1.0), b.pos);
                prop_assert!((q.tangent(0.0) - C64::expi(a.heading_rad)).abs() <= 1e-12);
                prop_assert!((q.tangent(1.0) - C64::expi(b.heading_rad)).abs() <= 1e-12);
                let len = q.length();
                let quad = simpson(&|t| q.hodograph(t).abs(), 0.0, 1.0, 1e-13 * len);
                prop_assert!((len - quad).abs() <= 1e-9 * len, "length {len} vs quadrature {quad}");
            }
        }
    }
}
