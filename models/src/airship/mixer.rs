//! The motor mixer: the exact inverse of eq. (1)'s thrust and torque map, then saturation.
//!
//! Eq. (1) maps the four motor forces to `(T, τ_θ, τ_γ, τ_φ)`:
//! `T = ΣF`, `τ_θ = (F₁l₁ − F₂l₂ + F₃l₃ − F₄l₄) sin ρ`, `τ_γ = F₁l₁ − F₃l₃`, `τ_φ = −F₂l₂ + F₄l₄`.
//! [`mix`] inverts it for any positive arms (docs/model-reference.md §1.3 gives the equal-arm case:
//! `q = τ_θ/(l sin ρ)`, `S₁₃ = (T + q)/2`, `S₂₄ = (T − q)/2`, `F₁,₃ = (S₁₃ ± τ_γ/l)/2`,
//! `F₄,₂ = (S₂₄ ± τ_φ/l)/2`, which this reduces to). Saturation to `[0, F_max]` is applied
//! after, as the actuator would ("actuator nonlinearities").

use super::params::PlantParams;

/// Thrust and the three torques, `(T, τ_θ, τ_γ, τ_φ)` in N and N·m.
pub type Wrench = [f64; 4];

/// The wrench that motor forces produce (eq. (1)).
pub fn wrench_of(forces_n: &[f64; 4], p: &PlantParams) -> Wrench {
    let [f1, f2, f3, f4] = *forces_n;
    let [l1, l2, l3, l4] = p.arm_m;
    [
        f1 + f2 + f3 + f4,
        (f1 * l1 - f2 * l2 + f3 * l3 - f4 * l4) * libm::sin(p.thrust_tilt_rad),
        f1 * l1 - f3 * l3,
        -f2 * l2 + f4 * l4,
    ]
}

/// The motor forces that produce wrench `w` exactly (no saturation).
pub fn mix(w: &Wrench, p: &PlantParams) -> [f64; 4] {
    let [thrust, tau_yaw, tau_pitch, tau_roll] = *w;
    let [l1, l2, l3, l4] = p.arm_m;
    // With a = F₁l₁, b = F₂l₂, c = F₃l₃, d = F₄l₄: a − c = τ_γ, d − b = τ_φ,
    // (a + c) − (b + d) = τ_θ / sin ρ, and T = a/l₁ + b/l₂ + c/l₃ + d/l₄.
    let q = tau_yaw / libm::sin(p.thrust_tilt_rad);
    let ka = 0.5 * (1.0 / l1 + 1.0 / l3);
    let kb = 0.5 * (1.0 / l2 + 1.0 / l4);
    let rest = thrust - 0.5 * tau_pitch * (1.0 / l1 - 1.0 / l3) - 0.5 * tau_roll * (1.0 / l4 - 1.0 / l2);
    let s13 = (rest + kb * q) / (ka + kb);
    let s24 = s13 - q;
    [
        0.5 * (s13 + tau_pitch) / l1,
        0.5 * (s24 - tau_roll) / l2,
        0.5 * (s13 - tau_pitch) / l3,
        0.5 * (s24 + tau_roll) / l4,
    ]
}

/// Each force clamped to `[0, F_max]`.
pub fn saturate(forces_n: &[f64; 4], thrust_n_max: f64) -> [f64; 4] {
    forces_n.map(|f| f.clamp(0.0, thrust_n_max))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64; 4], b: &[f64; 4]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + y.abs()))
    }

    #[test]
    fn the_inverse_reproduces_thrust_and_torques_when_unsaturated() {
        let mut p = PlantParams::default();
        for w in [[2.94, 0.0, 0.0, 0.0], [3.1, 0.05, -0.2, 0.15], [5.0, -0.08, 0.3, -0.25]] {
            let f = mix(&w, &p);
            assert!(f.iter().all(|x| (0.0..=p.thrust_n_max).contains(x)), "{f:?} saturated");
            assert!(close(&wrench_of(&f, &p), &w), "{:?} vs {w:?}", wrench_of(&f, &p));
        }
        // Unequal arms too.
        p.arm_m = [0.55, 0.62, 0.7, 0.5];
        let w = [3.3, 0.04, -0.1, 0.2];
        assert!(close(&wrench_of(&mix(&w, &p), &p), &w));
    }

    #[test]
    fn equal_arms_reduce_to_the_model_reference_formulas() {
        let p = PlantParams::default();
        let (t, ty, tg, tp) = (3.0, 0.05, 0.2, -0.1);
        let l = 0.6;
        let q = ty / (l * libm::sin(p.thrust_tilt_rad));
        let (s13, s24) = ((t + q) / 2.0, (t - q) / 2.0);
        let notes = [(s13 + tg / l) / 2.0, (s24 - tp / l) / 2.0, (s13 - tg / l) / 2.0, (s24 + tp / l) / 2.0];
        assert!(close(&mix(&[t, ty, tg, tp], &p), &notes));
    }

    #[test]
    fn saturation_clamps_to_the_motor_range() {
        assert_eq!(saturate(&[-1.0, 0.5, 4.0, 3.5], 3.5), [0.0, 0.5, 3.5, 3.5]);
    }
}
