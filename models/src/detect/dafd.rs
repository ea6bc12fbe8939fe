//! DAFD, the abrupt-fault detector of eqs. (4)–(7), run by a follower on the vehicle it
//! follows (docs/model-reference.md §1.4, A9).
//!
//! Reading used here, per horizontal axis (x and y alike; z stays out of the residual, as the
//! paper's C_i selects x and y):
//! - the monitored vehicle i's nominal closed-loop model (eq. (4), the nominal vertex):
//!   `ẋ_i = v_i`, `v̇_i = −c v_i + b u_i`, with c = C/M and b = T̄/M = (M g − F_B)/M, u_i its tilt;
//! - the monitor k measures i through its proximity sensor, ρ = x_i − x_k (σ = 0.1 m), and knows
//!   its own velocity v_k from its eq. (9) estimator, so the observed state is [ρ, v_i] with
//!   `ρ̇ = v_i − v_k`. Absolute positions would need GPS (σ = 0.3 m) in the residual;
//! - eq. (7): v̄_i = s/(τ_d s + 1) ρ + v_k, the filtered derivative of the measured range plus the
//!   monitor's own velocity;
//! - eq. (6): û_i = (1/b) [s/(τ_f s + 1) v̄_i + c/(τ_f s + 1) v̄_i], the nominal model inverted on
//!   i's measured motion, low-passed by τ_f: slow deviations enter û and are not residuals;
//! - eq. (5): a Luenberger observer on the exact ZOH discretisation at T_s, its gain placed so
//!   that the error poles are e^{pT_s} for p = −σ ± jω (default −1.0 ± 0.7j, 2.6 times the
//!   0.47 rad/s outer loop);
//! - residual r = ρ − ρ̂ (both axes), low-passed by τ_r (a departure: docs/detection.md), then
//!   evaluated as the moving RMS over T_w: `J_r = sqrt((1/T_w) Σ ‖r_f‖² T_s)`; an abrupt fault is
//!   declared when `J_r > J_th` for `confirm_s` (the onboard computer does that).
//!
//! The polytope of eq. (4) (T̄/M and C/M at ±20 %, docs/model-reference.md §1.4) enters the design check:
//! the observer error dynamics must be stable at every vertex (`vertices_stable`), and the
//! threshold J_th is 1.3 × the largest J_r over fault-free runs (`idcfd calibrate`), which holds
//! the model errors the runs exhibit.

use crate::geom::Vec2;
use std::collections::VecDeque;

/// Settings of the abrupt detector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DafdParams {
    /// T_s, s.
    pub period_s: f64,
    /// c = C/M of the nominal model, 1/s.
    pub drag_per_s: f64,
    /// b = (M g − F_B)/M of the nominal model, m/s² per rad.
    pub gain_mps2: f64,
    /// τ_f of eq. (6), s.
    pub tau_f_s: f64,
    /// τ_d of eq. (7), s.
    pub tau_d_s: f64,
    /// Continuous observer poles −σ ± jω: (σ, ω), 1/s.
    pub poles: (f64, f64),
    /// Evaluation window T_w, s.
    pub window_s: f64,
    /// Time constant of the residual's low-pass before its evaluation, s (0: the paper's raw
    /// RMS).
    pub residual_tau_s: f64,
}

impl DafdParams {
    /// The discrete observer: (a12, a22, b2, l1, l2) of
    /// `ρ⁺ = ρ + a12 v − T v_k + b1 u`, `v⁺ = a22 v + b2 u`, gain L = [l1, l2].
    fn discrete(&self) -> Discrete {
        let (t, c) = (self.period_s, self.drag_per_s);
        let a22 = libm::exp(-c * t);
        let a12 = (1.0 - a22) / c;
        let b2 = (1.0 - a22) * self.gain_mps2 / c;
        let b1 = self.gain_mps2 * (t - a12) / c;
        // Characteristic polynomial of A − L C, C = [1 0]: z² − (1 − l1 + a22) z + (1 − l1) a22 + a12 l2.
        let (s, w) = self.poles;
        let r = libm::exp(-s * t);
        let sum = 2.0 * r * libm::cos(w * t);
        let prod = r * r;
        let l1 = 1.0 + a22 - sum;
        let l2 = (prod - (1.0 - l1) * a22) / a12;
        Discrete { a12, a22, b1, b2, l1, l2 }
    }

    /// Whether the observer's error dynamics are stable at every vertex of the polytope of eq. (4):
    /// c = C/M and b = T̄/M each at (1 ± `spread`) times nominal (nine points with the nominal
    /// one), with the nominal gain L. The error matrix of a vertex is [[1 − l1, a12], [−l2, a22]]
    /// with the vertex's a12 and a22; b enters only the input column (b1, b2), which the error
    /// dynamics do not contain, so at a fixed c every b gives the same matrix. It is evaluated
    /// anyway: the check is the polytope's, and a design whose gain depended on b would show it.
    pub fn vertices_stable(&self, spread: f64) -> bool {
        let d = self.discrete();
        let scales = [1.0 - spread, 1.0, 1.0 + spread];
        scales.iter().all(|&fc| {
            scales.iter().all(|&fb| {
                let v =
                    DafdParams { drag_per_s: self.drag_per_s * fc, gain_mps2: self.gain_mps2 * fb, ..*self }
                        .discrete();
                let tr = 1.0 - d.l1 + v.a22;
                let det = (1.0 - d.l1) * v.a22 + v.a12 * d.l2;
                // Jury: |det| < 1 and |tr| < 1 + det.
                det.abs() < 1.0 && tr.abs() < 1.0 + det
            })
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Discrete {
    a12: f64,
    a22: f64,
    b1: f64,
    b2: f64,
    l1: f64,
    l2: f64,
}

/// One axis of the observer.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Axis {
    rho_hat: f64,
    v_hat: f64,
    /// Low-pass state of ρ for the τ_d derivative.
    rho_lp: f64,
    /// Low-pass state of v̄ for the τ_f reconstruction.
    vbar_lp: f64,
}

/// The detector of one monitor on one monitored vehicle.
#[derive(Clone, Debug, PartialEq)]
pub struct Dafd {
    spec: DafdParams,
    d: Discrete,
    decay_d: f64,
    decay_f: f64,
    axes: [Axis; 2],
    started: bool,
    squares: VecDeque<f64>,
    sum: f64,
    residual_lp: [f64; 2],
    decay_r: f64,
    window: usize,
    samples: u64,
}

impl Dafd {
    /// A detector that has seen nothing yet.
    pub fn new(spec: DafdParams) -> Dafd {
        let window = libm::round(spec.window_s / spec.period_s).max(1.0) as usize;
        Dafd {
            d: spec.discrete(),
            decay_d: libm::exp(-spec.period_s / spec.tau_d_s),
            decay_f: libm::exp(-spec.period_s / spec.tau_f_s),
            spec,
            axes: [Axis::default(); 2],
            started: false,
            squares: VecDeque::with_capacity(window + 1),
            sum: 0.0,
            residual_lp: [0.0; 2],
            decay_r: if spec.residual_tau_s > 0.0 {
                libm::exp(-spec.period_s / spec.residual_tau_s)
            } else {
                0.0
            },
            window,
            samples: 0,
        }
    }

    /// Forgets everything (a new monitored vehicle, or after a gap in its measurements).
    pub fn reset(&mut self) {
        *self = Dafd::new(self.spec);
    }

    /// Samples since the last reset.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// One sample: the measured relative position ρ of the monitored vehicle and the monitor's
    /// own velocity estimate. Returns J_r once the window is full (and the filters have run for
    /// 5 τ_f).
    pub fn update(&mut self, rho_m: Vec2, own_velocity_mps: Vec2) -> Option<f64> {
        let (t, d) = (self.spec.period_s, self.d);
        if !self.started {
            for (a, (&rho, &vk)) in self.axes.iter_mut().zip(rho_m.iter().zip(&own_velocity_mps)) {
                *a = Axis { rho_hat: rho, v_hat: vk, rho_lp: rho, vbar_lp: vk };
            }
            self.started = true;
        }
        let mut r2 = 0.0;
        for (ax, (a, (&rho, &vk))) in
            self.axes.iter_mut().zip(rho_m.iter().zip(&own_velocity_mps)).enumerate()
        {
            // Residual of the prediction made at the last sample.
            let r = rho - a.rho_hat;
            let lp = &mut self.residual_lp[ax];
            *lp = self.decay_r * *lp + (1.0 - self.decay_r) * r;
            r2 += *lp * *lp;
            // Eq. (7): v̄ = s/(τ_d s + 1) ρ + v_k.
            a.rho_lp = self.decay_d * a.rho_lp + (1.0 - self.decay_d) * rho;
            let vbar = (rho - a.rho_lp) / self.spec.tau_d_s + vk;
            // Eq. (6): û = (1/b)[s/(τ_f s + 1) v̄ + c/(τ_f s + 1) v̄].
            a.vbar_lp = self.decay_f * a.vbar_lp + (1.0 - self.decay_f) * vbar;
            let vdot = (vbar - a.vbar_lp) / self.spec.tau_f_s;
            let u = (vdot + self.spec.drag_per_s * a.vbar_lp) / self.spec.gain_mps2;
            // Eq. (5): predict the next sample, corrected by the residual.
            let rho_next = a.rho_hat + d.a12 * a.v_hat - t * vk + d.b1 * u + d.l1 * r;
            let v_next = d.a22 * a.v_hat + d.b2 * u + d.l2 * r;
            a.rho_hat = rho_next;
            a.v_hat = v_next;
        }
        self.samples += 1;
        self.squares.push_back(r2);
        self.sum += r2;
        if self.squares.len() > self.window {
            self.sum -= self.squares.pop_front().unwrap_or(0.0);
        }
        let settle = libm::ceil(5.0 * self.spec.tau_f_s / t) as u64;
        (self.squares.len() == self.window && self.samples > settle)
            .then(|| (self.sum.max(0.0) / self.window as f64).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use engine::Stream;

    fn spec() -> DafdParams {
        DafdParams {
            period_s: 0.1,
            drag_per_s: 0.25,
            gain_mps2: 1.4715,
            tau_f_s: 1.0,
            tau_d_s: 0.2,
            poles: (1.0, 0.7),
            window_s: 1.0,
            residual_tau_s: 0.3,
        }
    }

    #[test]
    fn the_observer_is_stable_on_every_vertex() {
        assert!(spec().vertices_stable(0.2));
    }

    /// Poles barely inside the unit circle (σ = 0.01 s⁻¹) are stable at the nominal model but
    /// not at every vertex: the check does look at the vertices.
    #[test]
    fn slow_poles_pass_at_the_nominal_model_and_fail_at_a_vertex() {
        let slow = DafdParams { poles: (0.01, 0.5), ..spec() };
        assert!(slow.vertices_stable(0.0));
        assert!(!slow.vertices_stable(0.2));
    }

    /// The thrust gain b cancels in J_r: the input reconstructed by eq. (6) is divided by b
    /// and the prediction of eq. (5) multiplies it by b again, so a vehicle whose motors are
    /// 20 % weaker or stronger than the nominal model gives the same residual (to rounding).
    /// This is why DAFD is robust to motor-gain mismatch, and why the b axis of the vertex
    /// check cannot fail on its own.
    #[test]
    fn the_thrust_gain_cancels_in_the_residual() {
        let run = |gain: f64| {
            let mut dafd = Dafd::new(DafdParams { gain_mps2: gain, ..spec() });
            let mut rng = Stream::new(9, "dafd-gain-test");
            (0..400)
                .filter_map(|k| {
                    let t = f64::from(k) * 0.1;
                    dafd.update(
                        Vec2::new(3.0 + libm::sin(0.3 * t) + rng.normal(0.0, 0.1), -2.0),
                        Vec2::zeros(),
                    )
                })
                .collect::<Vec<f64>>()
        };
        let (a, b) = (run(1.4715), run(1.4715 * 1.2));
        assert_eq!(a.len(), b.len());
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 1e-12 * x.abs().max(1.0)), "{a:?} {b:?}");
    }

    /// A neighbour on the nominal model with a smooth input gives a residual at the noise level;
    /// an abrupt extra acceleration of 1 m/s² raises it well above within 2 s.
    #[test]
    fn an_abrupt_acceleration_stands_out_of_the_noise() {
        let s = spec();
        let mut dafd = Dafd::new(s);
        let mut rng = Stream::new(5, "dafd-test");
        let (mut x, mut v) = (3.0, 0.0);
        let (mut quiet, mut loud) = (0.0f64, 0.0f64);
        let h = 0.01;
        for k in 0..1200 {
            let t = f64::from(k) * 0.1;
            let u = 0.1 * libm::sin(0.2 * t);
            let extra = if t >= 100.0 { 1.0 } else { 0.0 };
            for _ in 0..10 {
                v += h * (-s.drag_per_s * v + s.gain_mps2 * u + extra);
                x += h * v;
            }
            let rho = Vec2::new(rng.normal(x, 0.1), rng.normal(-2.0, 0.1));
            if let Some(j) = dafd.update(rho, Vec2::zeros()) {
                if t < 100.0 {
                    quiet = quiet.max(j);
                } else if t < 102.0 {
                    loud = loud.max(j);
                }
            }
        }
        assert!(quiet < 0.12, "fault-free J_r reached {quiet}");
        assert!(loud > 2.5 * quiet, "fault J_r {loud} vs fault-free {quiet}");
    }
}
