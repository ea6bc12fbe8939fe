//! The open-loop course estimator of eq. (9), run on every vehicle at T_s.
//!
//! ```text
//! γf_{k+1} = e^{−a T_s} γf_k + (1 − e^{−a T_s}) γ'_k          (likewise φf)
//! vx_{k+1} = e^{−C_x T_s/M} vx_k + (1 − e^{−C_x T_s/M}) (ΣF_k) sin(γf_{k+1}) / C_x
//! vy_{k+1} = e^{−C_y T_s/M} vy_k + (1 − e^{−C_y T_s/M}) (ΣF_k) sin(φf_{k+1}) / C_y
//! ψ̂_k = atan2(vy_k, vx_k)
//! ```
//!
//! It is the exact ZOH discretisation of `M ẍ = T sin γ − C_x ẋ` driven by the filtered measured
//! attitude and the vehicle's own commanded (saturated) forces; it uses no GPS on purpose (the
//! paper: GPS is too noisy), and its error decays with M/C_x, so it does not drift. `sin(γf)`
//! replaces the paper's `γf`, for consistency with eq. (1) (docs/model-reference.md §5.2 allows it). The
//! velocity estimate also serves the leader's damping term `k_d ẋ'`, which needs a velocity
//! the paper's sensor list does not provide.

use super::params::PlantParams;
use crate::geom::Vec2;

/// State of the estimator of one vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingEstimator {
    pitch_filtered_rad: f64,
    roll_filtered_rad: f64,
    velocity_mps: Vec2,
    att_decay: f64,
    vel_decay: [f64; 2],
    drag: [f64; 2],
}

impl HeadingEstimator {
    /// An estimator at rest (v = 0 at take-off) for period `period_s`.
    pub fn new(p: &PlantParams, filter_tau_s: f64, period_s: f64) -> HeadingEstimator {
        HeadingEstimator {
            pitch_filtered_rad: 0.0,
            roll_filtered_rad: 0.0,
            velocity_mps: Vec2::zeros(),
            att_decay: libm::exp(-period_s / filter_tau_s),
            vel_decay: [
                libm::exp(-p.drag_ns_per_m[0] * period_s / p.mass_kg),
                libm::exp(-p.drag_ns_per_m[1] * period_s / p.mass_kg),
            ],
            drag: [p.drag_ns_per_m[0], p.drag_ns_per_m[1]],
        }
    }

    /// The estimated horizontal velocity at the current sample, m/s.
    pub fn velocity_mps(&self) -> Vec2 {
        self.velocity_mps
    }

    /// The estimated course ψ̂ = atan2(vy, vx), rad.
    pub fn course_rad(&self) -> f64 {
        libm::atan2(self.velocity_mps[1], self.velocity_mps[0])
    }

    /// The estimated speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        libm::hypot(self.velocity_mps[0], self.velocity_mps[1])
    }

    /// Advances one period with the measured pitch and roll of this sample and the total force
    /// commanded for the coming period.
    pub fn advance(&mut self, pitch_meas_rad: f64, roll_meas_rad: f64, thrust_total_n: f64) {
        let a = self.att_decay;
        self.pitch_filtered_rad = a * self.pitch_filtered_rad + (1.0 - a) * pitch_meas_rad;
        self.roll_filtered_rad = a * self.roll_filtered_rad + (1.0 - a) * roll_meas_rad;
        let drive = [libm::sin(self.pitch_filtered_rad), libm::sin(self.roll_filtered_rad)];
        for (i, d) in drive.iter().enumerate() {
            let e = self.vel_decay[i];
            self.velocity_mps[i] = e * self.velocity_mps[i] + (1.0 - e) * thrust_total_n * d / self.drag[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_tilt_converges_to_the_drag_balance_speed() {
        let p = PlantParams::default();
        let mut h = HeadingEstimator::new(&p, 0.3, 0.1);
        let (tilt, thrust) = (0.134, 2.97);
        for _ in 0..1000 {
            h.advance(tilt, 0.0, thrust);
        }
        let v = thrust * libm::sin(tilt) / p.drag_ns_per_m[0];
        assert!((h.velocity_mps()[0] - v).abs() < 1e-9);
        assert!(h.course_rad().abs() < 1e-12);
        for _ in 0..1000 {
            h.advance(0.0, -tilt, thrust);
        }
        assert!((h.course_rad() + core::f64::consts::FRAC_PI_2).abs() < 1e-6, "{}", h.course_rad());
    }
}
