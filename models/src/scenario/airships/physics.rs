//! Validation of the time settings, plant parameters, control gains and sensor noise.

use engine::SimDuration;

use crate::airship::params::{ControlGains, PlantParams, SensorNoise};
use crate::contact::{CollisionEffect, CollisionParams, envelope_radius_m};
use crate::scenario::checker::Checker;
use crate::scenario::schema::{CollisionSpec, PlantSpec, TimeSpec};

pub(super) fn period(c: &mut Checker, path: &str, ms: f64) -> SimDuration {
    if !(ms.is_finite() && ms > 0.0) {
        c.out_of_range(path, format!("must be a finite number of ms > 0, got {ms}"));
        return SimDuration::ZERO;
    }
    c.duration_s(path, ms / 1e3)
}

pub(super) fn time(c: &mut Checker, t: &TimeSpec) -> (SimDuration, SimDuration, u32) {
    let step = period(c, "world.Airships.time.step_ms", t.step_ms);
    let sample = period(c, "world.Airships.time.sample_ms", t.sample_ms);
    if step > SimDuration::ZERO && sample > SimDuration::ZERO && !step.divides(sample) {
        c.fail(
            "world.Airships.time.sample_ms",
            format!("T_s = {} ms must be a whole multiple of the step h = {} ms", t.sample_ms, t.step_ms),
        );
    }
    if t.network_period_samples == 0 {
        c.fail(
            "world.Airships.time.network_period_samples",
            "p in T_n = p·T_s must be a positive integer, got 0",
        );
    }
    (step, sample, t.network_period_samples)
}

pub(super) fn plant(c: &mut Checker, p: &PlantSpec) -> PlantParams {
    let base = "world.Airships.plant";
    for (name, v) in [
        ("mass_kg", p.mass_kg),
        ("gravity_mps2", p.gravity_mps2),
        ("thrust_n_max", p.thrust_n_max),
        ("arm_m", p.arm_m),
        ("inertia_yaw_kgm2", p.inertia_yaw_kgm2),
        ("inertia_pitch_kgm2", p.inertia_pitch_kgm2),
        ("inertia_roll_kgm2", p.inertia_roll_kgm2),
        ("thrust_tilt_deg", p.thrust_tilt_deg),
    ] {
        c.positive(&format!("{base}.{name}"), v);
    }
    for (name, v) in [
        ("buoyancy_ratio", p.buoyancy_ratio),
        ("buoyancy_arm_m", p.buoyancy_arm_m),
        ("drag_x_ns_per_m", p.drag_x_ns_per_m),
        ("drag_y_ns_per_m", p.drag_y_ns_per_m),
        ("drag_z_ns_per_m", p.drag_z_ns_per_m),
        ("drag_yaw_nms_per_rad", p.drag_yaw_nms_per_rad),
        ("drag_pitch_nms_per_rad", p.drag_pitch_nms_per_rad),
        ("drag_roll_nms_per_rad", p.drag_roll_nms_per_rad),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            c.out_of_range(format!("{base}.{name}"), format!("must be a finite number ≥ 0, got {v}"));
        }
    }
    for (name, v) in [("drag_x_ns_per_m", p.drag_x_ns_per_m), ("drag_y_ns_per_m", p.drag_y_ns_per_m)] {
        if v == 0.0 {
            c.out_of_range(
                format!("{base}.{name}"),
                "must be > 0: the heading estimator of eq. (9) divides by it",
            );
        }
    }
    if p.buoyancy_ratio >= 1.0 {
        c.fail(
            format!("{base}.buoyancy_ratio"),
            format!(
                "must be below 1 (F_B < M g: the motors only push up, so a lighter-than-air airship cannot hold its altitude), got {}",
                p.buoyancy_ratio
            ),
        );
    }
    if p.thrust_tilt_deg >= 90.0 {
        c.out_of_range(
            format!("{base}.thrust_tilt_deg"),
            format!("must be below 90°, got {}", p.thrust_tilt_deg),
        );
    }
    let params = PlantParams {
        mass_kg: p.mass_kg,
        gravity_mps2: p.gravity_mps2,
        buoyancy_n: p.buoyancy_ratio * p.mass_kg * p.gravity_mps2,
        thrust_n_max: p.thrust_n_max,
        arm_m: [p.arm_m; 4],
        buoyancy_arm_m: p.buoyancy_arm_m,
        thrust_tilt_rad: p.thrust_tilt_deg.to_radians(),
        inertia_yaw_kgm2: p.inertia_yaw_kgm2,
        inertia_pitch_kgm2: p.inertia_pitch_kgm2,
        inertia_roll_kgm2: p.inertia_roll_kgm2,
        drag_ns_per_m: [p.drag_x_ns_per_m, p.drag_y_ns_per_m, p.drag_z_ns_per_m],
        drag_nms_per_rad: [p.drag_yaw_nms_per_rad, p.drag_pitch_nms_per_rad, p.drag_roll_nms_per_rad],
    };
    let hover = params.hover_thrust_n();
    if hover.is_finite() && hover > 4.0 * params.thrust_n_max {
        c.fail(
            format!("{base}.thrust_n_max"),
            format!(
                "4 motors × {} N cannot lift the net weight M g − F_B = {hover:.3} N",
                params.thrust_n_max
            ),
        );
    }
    params
}

/// Largest `dispersion_pct` accepted: beyond ±20 % a vehicle leaves the polytope the
/// detectors are designed for (eq. (4), docs/model-reference.md §1.4).
pub const DISPERSION_PCT_MAX: f64 = 20.0;

/// The envelopes, what contact does, and the model mismatch, in %.
pub(super) fn collision_and_dispersion(
    c: &mut Checker,
    p: &PlantSpec,
    params: &PlantParams,
) -> (CollisionParams, f64) {
    let base = "world.Airships.plant";
    let radius = match p.envelope_radius_m {
        Some(r) => {
            if !(r.is_finite() && r >= 0.0) {
                c.out_of_range(
                    format!("{base}.envelope_radius_m"),
                    format!("must be a finite number ≥ 0, got {r}"),
                );
            }
            r
        }
        // From an invalid mass or inertia (already an error) no radius: nothing more to report.
        None => Some(envelope_radius_m(params)).filter(|r| r.is_finite()).unwrap_or(0.0),
    };
    let effect = match p.on_collision {
        CollisionSpec::Lost => CollisionEffect::Lost,
        CollisionSpec::Damage { buoyancy_loss } => {
            if !(buoyancy_loss > 0.0 && buoyancy_loss <= 1.0) {
                c.out_of_range(
                    format!("{base}.on_collision.buoyancy_loss"),
                    format!("must be a fraction in (0, 1], got {buoyancy_loss}"),
                );
            }
            CollisionEffect::Damage { buoyancy_loss }
        }
    };
    let d = p.dispersion_pct;
    if !(d.is_finite() && (0.0..=DISPERSION_PCT_MAX).contains(&d)) {
        c.out_of_range(
            format!("{base}.dispersion_pct"),
            format!("must be a percentage in [0, {DISPERSION_PCT_MAX}], got {d}"),
        );
    }
    // The net weight is dispersed as a factor in [1 − d, 1 + d] of a positive nominal (the
    // hover check), so no dispersion within the cap makes a vehicle lighter than air.
    (CollisionParams { envelope_radius_m: radius, effect }, d)
}

pub(super) fn gains(c: &mut Checker, g: &ControlGains) {
    let base = "world.Airships.control";
    for (name, v) in [
        ("follower_tau_s", g.follower_tau_s),
        ("tilt_rad_max", g.tilt_rad_max),
        ("heading_filter_tau_s", g.heading_filter_tau_s),
    ] {
        c.positive(&format!("{base}.{name}"), v);
    }
    for (name, v) in [
        ("altitude_kp_n_per_m", g.altitude_kp_n_per_m),
        ("altitude_kd_ns_per_m", g.altitude_kd_ns_per_m),
        ("altitude_ki_n_per_ms", g.altitude_ki_n_per_ms),
        ("altitude_integral_n_max", g.altitude_integral_n_max),
        ("attitude_kp_nm_per_rad", g.attitude_kp_nm_per_rad),
        ("attitude_kd_nms_per_rad", g.attitude_kd_nms_per_rad),
        ("attitude_ki_nm_per_rads", g.attitude_ki_nm_per_rads),
        ("attitude_integral_nm_max", g.attitude_integral_nm_max),
        ("yaw_kp_nm_per_rad", g.yaw_kp_nm_per_rad),
        ("yaw_kd_nms_per_rad", g.yaw_kd_nms_per_rad),
        ("leader_kp_rad_per_m", g.leader_kp_rad_per_m),
        ("leader_kd_rads_per_m", g.leader_kd_rads_per_m),
        ("follower_kp_rad_per_m", g.follower_kp_rad_per_m),
        ("follower_kd_rads_per_m", g.follower_kd_rads_per_m),
        ("heading_speed_mps_min", g.heading_speed_mps_min),
        ("proximity_tracker_accel_mps2", g.proximity_tracker_accel_mps2),
        ("separation_m", g.separation_m),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            c.out_of_range(format!("{base}.{name}"), format!("must be a finite number ≥ 0, got {v}"));
        }
    }
}

pub(super) fn reattach_speed(c: &mut Checker, g: &ControlGains) {
    let v = g.reattach_speed_mps;
    if !(v.is_finite() && v > 0.0) {
        c.out_of_range(
            "world.Airships.control.reattach_speed_mps".to_owned(),
            format!("must be a finite speed > 0 (a re-attached slot would never be reached), got {v}"),
        );
    }
}

pub(super) fn noise(c: &mut Checker, n: &SensorNoise) {
    for (name, v) in [
        ("gps_m", n.gps_m),
        ("altitude_m", n.altitude_m),
        ("attitude_rad", n.attitude_rad),
        ("gyro_radps", n.gyro_radps),
        ("vertical_speed_mps", n.vertical_speed_mps),
        ("proximity_m", n.proximity_m),
        ("proximity_range_m", n.proximity_range_m),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            c.out_of_range(
                format!("world.Airships.sensors.{name}"),
                format!("must be a finite σ ≥ 0, got {v}"),
            );
        }
    }
}
