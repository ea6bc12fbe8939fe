//! The airship's equations of motion: corrected eq. (1) (docs/model-reference.md §1.1), and fixed-step RK4.
//!
//! State `[x, y, z, θ, γ, φ, ẋ, ẏ, ż, θ̇, γ̇, φ̇]` in the inertial frame, z down, SI units:
//!
//! ```text
//! M ẍ   = T sin γ − C_x ẋ
//! M ÿ   = T sin φ − C_y ẏ
//! M z̈   = −T cos γ cos φ − F_B + M g − C_z ż
//! J_θ θ̈ = (F₁l₁ − F₂l₂ + F₃l₃ − F₄l₄) sin ρ − C_θ θ̇
//! J_γ γ̈ = F₁l₁ − F₃l₃ − F_B l_B sin γ − C_γ γ̇
//! J_φ φ̈ = −F₂l₂ + F₄l₄ − F_B l_B sin φ − C_φ φ̇        with T = F₁ + F₂ + F₃ + F₄.
//! ```
//!
//! The paper prints `Mẋ`, `C_z z̈`, `C_θ θ̈` (and likewise) where an acceleration and damping on
//! velocity are meant; eq. (9), the exact discretisation of `M ẍ = T γ − C_x ẋ`, proves the
//! corrected reading. Translation follows the tilt of the whole thrust (yaw θ is held near 0 by
//! its own loop and does not rotate it): the truth model is exactly the paper's (decision A2).

use super::params::PlantParams;

/// Number of state components.
pub const STATE_LEN: usize = 12;

/// The truth state of one airship.
pub type State = [f64; STATE_LEN];

/// Index of x, m.
pub const X: usize = 0;
/// Index of y, m.
pub const Y: usize = 1;
/// Index of z (down), m.
pub const Z: usize = 2;
/// Index of the yaw θ, rad.
pub const YAW: usize = 3;
/// Index of the pitch γ, rad.
pub const PITCH: usize = 4;
/// Index of the roll φ, rad.
pub const ROLL: usize = 5;
/// Index of ẋ, m/s (the following five are ẏ, ż, θ̇, γ̇, φ̇).
pub const VX: usize = 6;
/// Index of ẏ, m/s.
pub const VY: usize = 7;
/// Index of ż, m/s.
pub const VZ: usize = 8;
/// Index of θ̇, rad/s.
pub const YAW_RATE: usize = 9;
/// Index of γ̇, rad/s.
pub const PITCH_RATE: usize = 10;
/// Index of φ̇, rad/s.
pub const ROLL_RATE: usize = 11;

/// Names of the state components, for error messages.
pub const STATE_NAMES: [&str; STATE_LEN] =
    ["x", "y", "z", "yaw", "pitch", "roll", "vx", "vy", "vz", "yaw_rate", "pitch_rate", "roll_rate"];

/// Constants of eq. (1) derived once from the parameters (1/M, 1/J, sin ρ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    inv_mass: f64,
    weight_n: f64,
    inv_inertia: [f64; 3],
    drag: [f64; 3],
    drag_ang: [f64; 3],
    arm: [f64; 4],
    sin_tilt: f64,
    buoyancy_arm_m: f64,
}

impl Coefficients {
    /// The coefficients of `p`.
    pub fn new(p: &PlantParams) -> Coefficients {
        Coefficients {
            inv_mass: 1.0 / p.mass_kg,
            weight_n: p.mass_kg * p.gravity_mps2,
            inv_inertia: [1.0 / p.inertia_yaw_kgm2, 1.0 / p.inertia_pitch_kgm2, 1.0 / p.inertia_roll_kgm2],
            drag: p.drag_ns_per_m,
            drag_ang: p.drag_nms_per_rad,
            arm: p.arm_m,
            sin_tilt: libm::sin(p.thrust_tilt_rad),
            buoyancy_arm_m: p.buoyancy_arm_m,
        }
    }
}

/// ẋ = f(x, F, F_B): the right-hand side of corrected eq. (1). `forces_n` are the motor outputs
/// actually produced (after saturation and faults), `buoyancy_n` the current F_B.
#[inline]
pub fn derivative(s: &State, forces_n: &[f64; 4], buoyancy_n: f64, c: &Coefficients) -> State {
    let [f1, f2, f3, f4] = *forces_n;
    let [l1, l2, l3, l4] = c.arm;
    let thrust = f1 + f2 + f3 + f4;
    let (sin_g, cos_g) = libm::sincos(s[PITCH]);
    let (sin_p, cos_p) = libm::sincos(s[ROLL]);
    let pendulum = buoyancy_n * c.buoyancy_arm_m;
    [
        s[VX],
        s[VY],
        s[VZ],
        s[YAW_RATE],
        s[PITCH_RATE],
        s[ROLL_RATE],
        (thrust * sin_g - c.drag[0] * s[VX]) * c.inv_mass,
        (thrust * sin_p - c.drag[1] * s[VY]) * c.inv_mass,
        (-thrust * cos_g * cos_p - buoyancy_n + c.weight_n - c.drag[2] * s[VZ]) * c.inv_mass,
        ((f1 * l1 - f2 * l2 + f3 * l3 - f4 * l4) * c.sin_tilt - c.drag_ang[0] * s[YAW_RATE])
            * c.inv_inertia[0],
        (f1 * l1 - f3 * l3 - pendulum * sin_g - c.drag_ang[1] * s[PITCH_RATE]) * c.inv_inertia[1],
        (-f2 * l2 + f4 * l4 - pendulum * sin_p - c.drag_ang[2] * s[ROLL_RATE]) * c.inv_inertia[2],
    ]
}

#[inline]
fn axpy(s: &State, h: f64, k: &State) -> State {
    let mut out = *s;
    for (o, ki) in out.iter_mut().zip(k) {
        *o += h * ki;
    }
    out
}

/// One classical RK4 step of length `h_s` with the inputs held constant (zero-order hold).
#[inline]
pub fn rk4_step(s: &State, forces_n: &[f64; 4], buoyancy_n: f64, c: &Coefficients, h_s: f64) -> State {
    let k1 = derivative(s, forces_n, buoyancy_n, c);
    let k2 = derivative(&axpy(s, 0.5 * h_s, &k1), forces_n, buoyancy_n, c);
    let k3 = derivative(&axpy(s, 0.5 * h_s, &k2), forces_n, buoyancy_n, c);
    let k4 = derivative(&axpy(s, h_s, &k3), forces_n, buoyancy_n, c);
    let mut out = *s;
    for i in 0..STATE_LEN {
        out[i] += h_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// The first non-finite component of a state, if any.
pub fn first_non_finite(s: &State) -> Option<&'static str> {
    s.iter().position(|v| !v.is_finite()).map(|i| STATE_NAMES[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level() -> State {
        let mut s = [0.0; STATE_LEN];
        s[Z] = -5.0;
        s
    }

    #[test]
    fn hover_thrust_shared_over_the_motors_gives_zero_acceleration() {
        let p = PlantParams::default();
        let c = Coefficients::new(&p);
        let f = p.hover_thrust_n() / 4.0;
        let d = derivative(&level(), &[f; 4], p.buoyancy_n, &c);
        for (i, v) in d.iter().enumerate() {
            assert!(v.abs() < 1e-12, "{} derivative {v}", STATE_NAMES[i]);
        }
    }

    #[test]
    fn with_thrust_off_and_no_tilt_horizontal_velocity_decays_as_exp_minus_c_t_over_m() {
        let p = PlantParams::default();
        let c = Coefficients::new(&p);
        let mut s = level();
        s[VX] = 1.0;
        s[VY] = -0.5;
        let h = 0.01;
        for _ in 0..500 {
            s = rk4_step(&s, &[0.0; 4], p.buoyancy_n, &c, h);
        }
        let decay = libm::exp(-p.drag_ns_per_m[0] * 5.0 / p.mass_kg);
        assert!((s[VX] - decay).abs() < 1e-9, "vx {} vs {decay}", s[VX]);
        assert!((s[VY] + 0.5 * decay).abs() < 1e-9, "vy {}", s[VY]);
        // and position is the integral (M/C)(1 − e^{−Ct/M}) v0
        let x = p.mass_kg / p.drag_ns_per_m[0] * (1.0 - decay);
        assert!((s[X] - x).abs() < 1e-9, "x {} vs {x}", s[X]);
    }

    #[test]
    fn rk4_error_falls_about_sixteen_fold_when_the_step_halves() {
        // A smooth, nonlinear test problem: a pitch swing under the pendulum moment with a
        // thrust imbalance, with translation and drag. Reference: h = 1e-4 s.
        let p = PlantParams::default();
        let c = Coefficients::new(&p);
        let mut s0 = level();
        s0[PITCH] = 0.4;
        s0[ROLL] = -0.3;
        s0[VX] = 0.5;
        let forces = [1.4, 0.6, 0.4, 0.9];
        let run = |h: f64, n: usize| {
            let mut s = s0;
            for _ in 0..n {
                s = rk4_step(&s, &forces, p.buoyancy_n, &c, h);
            }
            s
        };
        let reference = run(1e-4, 20_000);
        let err = |s: State| s.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let e1 = err(run(0.2, 10));
        let e2 = err(run(0.1, 20));
        let ratio = e1 / e2;
        assert!((12.0..20.0).contains(&ratio), "error ratio {ratio} (e(h)={e1}, e(h/2)={e2})");
    }

    #[test]
    fn non_finite_components_are_named() {
        let mut s = level();
        assert_eq!(first_non_finite(&s), None);
        s[PITCH_RATE] = f64::NAN;
        assert_eq!(first_non_finite(&s), Some("pitch_rate"));
    }
}
