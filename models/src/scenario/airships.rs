//! Validation of the airship world: time settings, parameters, formation graphs, references,
//! and the initial layout on the ground.

use std::collections::BTreeMap;

use engine::SimDuration;

use super::schema::{
    EdgeSpec, FaultKindSpec, FaultSpec, FormationSpec, NetworkSpec, PlantSpec, ReferenceSpec, ThreatSpec,
    TimeSpec,
};
use super::validate::Checker;
use crate::airship::params::{ControlGains, PlantParams, SensorNoise};
use crate::detect::config::DetectionSpec;
use crate::faults::{Fault, FaultKind};
use crate::network::{Jitter, LossModel, NetworkOptions, Outage};
use crate::onboard::{FollowSpec, Role};
use crate::ph::{C64, PhPath, PhReference, Pose, Tangents, Threat, rounded_square};
use crate::plant::SpacingPair;
use crate::reference::{Polyline, Reference};

/// Closest two vehicles may start on the ground, m.
pub const START_SEPARATION_M_MIN: f64 = 1.0;

/// Most vehicles in one scenario.
pub const VEHICLES_MAX: usize = 100_000;

/// One vehicle, validated and laid out.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleSpec {
    /// The paper's id.
    pub id: u32,
    /// Formation id.
    pub formation: u32,
    /// Commanded altitude as z (down), m.
    pub z_ref_m: f64,
    /// Start position on the ground, m.
    pub start_m: [f64; 2],
    /// Guidance role.
    pub role: Role,
    /// The formation's initial heading, rad.
    pub initial_heading_rad: f64,
    /// Indices of the vehicles its proximity sensors see.
    pub senses: Vec<u32>,
}

/// A validated airship world.
#[derive(Clone, Debug, PartialEq)]
pub struct AirshipWorld {
    /// Integration step h.
    pub step: SimDuration,
    /// Sensor and control period T_s.
    pub sample: SimDuration,
    /// p in T_n = p·T_s.
    pub network_period_samples: u32,
    /// Plant parameters.
    pub plant: PlantParams,
    /// Control gains.
    pub gains: ControlGains,
    /// Sensor noise.
    pub noise: SensorNoise,
    /// Every vehicle, by index (formation order, then member order).
    pub vehicles: Vec<VehicleSpec>,
    /// Follower–leader pairs scored for spacing (each follower's first edge).
    pub pairs: Vec<SpacingPair>,
    /// Spacing is scored from this time, s.
    pub metrics_from_s: f64,
    /// Threats that appear during the run, in time order of the file.
    pub threats: Vec<ThreatEvent>,
    /// Safety margin of re-planned paths, m.
    pub threat_margin_m: f64,
    /// Faults to inject, in file order.
    pub faults: Vec<Fault>,
    /// The network, if the onboard computers talk.
    pub network: Option<NetworkOptions>,
    /// Detection and reconfiguration, with the DNFD monitors by vehicle index.
    pub detection: Option<(DetectionSpec, Vec<bool>)>,
    /// Mission decisions, if any.
    pub mission: Option<crate::mission::world::MissionWorld>,
}

/// Checks a loss process's probabilities.
fn loss(c: &mut Checker, p: &str, l: &LossModel) -> LossModel {
    match l {
        LossModel::None => {}
        LossModel::Bernoulli { prob } => c.probability(&format!("{p}.prob"), *prob),
        LossModel::GilbertElliott { p_good_bad, p_bad_good, loss_good, loss_bad } => {
            for (n, v) in [
                ("p_good_bad", p_good_bad),
                ("p_bad_good", p_bad_good),
                ("loss_good", loss_good),
                ("loss_bad", loss_bad),
            ] {
                c.probability(&format!("{p}.{n}"), *v);
            }
        }
    }
    *l
}

/// Validates the network section; `None` when the network is disabled.
pub(crate) fn network(c: &mut Checker, n: &NetworkSpec, w: &AirshipWorld) -> Option<NetworkOptions> {
    let base = "world.Airships.network";
    let index = |c: &mut Checker, path: String, id: u32| -> u32 {
        match w.vehicles.iter().position(|v| v.id == id) {
            Some(i) => i as u32,
            None => {
                c.fail(path, format!("no vehicle {id} in the scenario"));
                0
            }
        }
    };
    let default_loss = loss(c, &format!("{base}.loss"), &n.loss);
    let mut loss_overrides = Vec::new();
    for (i, (from, to, l)) in n.loss_links.iter().enumerate() {
        let p = format!("{base}.loss_links[{i}]");
        let f = index(c, format!("{p}.0"), *from);
        let t = index(c, format!("{p}.1"), *to);
        loss_overrides.push(((f, t), loss(c, &format!("{p}.2"), l)));
    }
    if !(n.delay_ms.is_finite() && n.delay_ms >= 0.0) {
        c.fail(format!("{base}.delay_ms"), format!("must be a finite number ≥ 0, got {}", n.delay_ms));
    }
    let jitter = n.jitter;
    let (field, ms) = match jitter {
        Jitter::None => ("", 0.0),
        Jitter::Uniform { max_ms } => ("max_ms", max_ms),
        Jitter::Exponential { mean_ms } => ("mean_ms", mean_ms),
    };
    if !(ms.is_finite() && ms >= 0.0) {
        c.fail(format!("{base}.jitter.{field}"), format!("must be a finite number ≥ 0, got {ms}"));
    }
    let tick = period(c, &format!("{base}.tick_ms"), n.tick_ms);
    let mut outages = Vec::new();
    for (i, o) in n.outages.iter().enumerate() {
        let p = format!("{base}.outages[{i}]");
        if !(o.start_s.is_finite() && o.end_s.is_finite() && o.start_s >= 0.0) {
            c.fail(p.clone(), format!("times must be finite and ≥ 0, got {} .. {} s", o.start_s, o.end_s));
        } else if o.end_s <= o.start_s {
            c.fail(
                format!("{p}.end_s"),
                format!("the outage ends ({} s) before it starts ({} s)", o.end_s, o.start_s),
            );
        }
        let links = o.links.as_ref().map(|ls| {
            ls.iter()
                .enumerate()
                .map(|(k, (f, t))| {
                    (index(c, format!("{p}.links[{k}].0"), *f), index(c, format!("{p}.links[{k}].1"), *t))
                })
                .collect()
        });
        outages.push(Outage { start_s: o.start_s, end_s: o.end_s, links });
    }
    n.enabled.then(|| NetworkOptions {
        period_samples: w.network_period_samples,
        loss: default_loss,
        loss_overrides,
        delay_ms: n.delay_ms,
        jitter,
        tick_ns: tick.as_ns().max(1),
        outages,
    })
}

/// Validates the faults: a known vehicle, a motor 1..4 exactly for actuator faults, parameters
/// in range, and an onset inside the run.
pub(crate) fn faults(
    c: &mut Checker,
    specs: &[FaultSpec],
    duration: SimDuration,
    w: &AirshipWorld,
) -> Vec<Fault> {
    let fmax = w.plant.thrust_n_max;
    let mut out = Vec::new();
    for (i, f) in specs.iter().enumerate() {
        let p = format!("world.Airships.faults[{i}]");
        let before = c.error_count();
        let vehicle = w.vehicles.iter().position(|v| v.id == f.vehicle);
        if vehicle.is_none() {
            c.fail(format!("{p}.vehicle"), format!("no vehicle {} in the scenario", f.vehicle));
        }
        let force = |c: &mut Checker, force_n: &Option<f64>| {
            let v = force_n.unwrap_or(fmax);
            if !(v.is_finite() && (0.0..=fmax).contains(&v)) {
                c.fail(
                    format!("{p}.kind.force_n"),
                    format!("must be in [0, {fmax}] N (the motor range), got {v}"),
                );
            }
            v
        };
        let kind = match &f.kind {
            FaultKindSpec::LockInPlace => FaultKind::LockInPlace,
            FaultKindSpec::HardOver { force_n } => FaultKind::HardOver { force_n: force(c, force_n) },
            FaultKindSpec::HardOverRamp { force_n, ramp_s } => {
                c.positive(&format!("{p}.kind.ramp_s"), *ramp_s);
                FaultKind::HardOverRamp { force_n: force(c, force_n), ramp_s: *ramp_s }
            }
            FaultKindSpec::HardOverFirstOrder { force_n, tau_s } => {
                c.positive(&format!("{p}.kind.tau_s"), *tau_s);
                FaultKind::HardOverFirstOrder { force_n: force(c, force_n), tau_s: *tau_s }
            }
            FaultKindSpec::Float => FaultKind::Float,
            FaultKindSpec::LossOfEffectiveness { factor } => {
                if !(0.0..1.0).contains(factor) {
                    c.fail(format!("{p}.kind.factor"), format!("κ_e must be in [0, 1), got {factor}"));
                }
                FaultKind::LossOfEffectiveness { factor: *factor }
            }
            FaultKindSpec::BuoyancyLossSudden { fraction } => {
                c.probability(&format!("{p}.kind.fraction"), *fraction);
                FaultKind::BuoyancyLossSudden { fraction: *fraction }
            }
            FaultKindSpec::BuoyancyLossGradual { fraction, duration_s } => {
                c.probability(&format!("{p}.kind.fraction"), *fraction);
                c.positive(&format!("{p}.kind.duration_s"), *duration_s);
                FaultKind::BuoyancyLossGradual { fraction: *fraction, duration_s: *duration_s }
            }
        };
        let motor = match (kind.is_actuator(), f.motor) {
            (true, Some(m)) if (1..=4).contains(&m) => Some(m - 1),
            (true, Some(m)) => {
                c.fail(format!("{p}.motor"), format!("motor {m} does not exist: motors are 1..4"));
                None
            }
            (true, None) => {
                c.fail(format!("{p}.motor"), format!("a {} fault needs a motor (1..4)", kind.name()));
                None
            }
            (false, Some(m)) => {
                c.fail(
                    format!("{p}.motor"),
                    format!("a {} fault acts on the envelope, not on motor {m}", kind.name()),
                );
                None
            }
            (false, None) => None,
        };
        match SimDuration::from_secs_f64(f.onset_s) {
            Ok(at) if at > duration => c.fail(
                format!("{p}.onset_s"),
                format!("{} s is after the end of the scenario ({duration})", f.onset_s),
            ),
            Ok(_) => {}
            Err(e) => c.fail(format!("{p}.onset_s"), format!("{e} (vehicle {})", f.vehicle)),
        }
        if c.error_count() == before
            && let Some(v) = vehicle
        {
            out.push(Fault { vehicle: v as u32, motor, kind, onset_s: f.onset_s });
        }
    }
    out
}

/// A threat and when it appears.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThreatEvent {
    /// Appearance time.
    pub at: SimDuration,
    /// The disc.
    pub threat: Threat,
}

/// Validates the threats: times inside the run, finite centres, positive radii, and PH
/// references for the leaders that must re-plan around them.
pub(crate) fn threats(
    c: &mut Checker,
    specs: &[ThreatSpec],
    margin_m: f64,
    duration: SimDuration,
    w: &AirshipWorld,
) -> Vec<ThreatEvent> {
    if !(margin_m.is_finite() && margin_m >= 0.0) {
        c.fail("world.Airships.threat_margin_m", format!("must be a finite number ≥ 0, got {margin_m}"));
    }
    if !specs.is_empty() {
        for v in &w.vehicles {
            if let Role::Leader(Reference::Polyline(_)) = v.role {
                c.fail(
                    "world.Airships.threats",
                    format!("leader {} of formation {} must fly a Ph or RoundedSquare reference to re-plan around threats", v.id, v.formation),
                );
            }
        }
    }
    let mut out = Vec::new();
    for (i, t) in specs.iter().enumerate() {
        let p = format!("world.Airships.threats[{i}]");
        c.positive(&format!("{p}.radius_m"), t.radius_m);
        if !(t.centre_m.0.is_finite() && t.centre_m.1.is_finite()) {
            c.fail(
                format!("{p}.centre_m"),
                format!("must be finite, got ({}, {})", t.centre_m.0, t.centre_m.1),
            );
        }
        let at = match SimDuration::from_secs_f64(t.appears_s) {
            Ok(at) if at <= duration => at,
            Ok(_) => {
                c.fail(
                    format!("{p}.appears_s"),
                    format!("{} s is after the end of the scenario ({duration})", t.appears_s),
                );
                continue;
            }
            Err(e) => {
                c.fail(format!("{p}.appears_s"), e.to_string());
                continue;
            }
        };
        out.push(ThreatEvent {
            at,
            threat: Threat { centre: C64::new(t.centre_m.0, t.centre_m.1), radius_m: t.radius_m },
        });
    }
    out
}

fn period(c: &mut Checker, path: &str, ms: f64) -> SimDuration {
    if !(ms.is_finite() && ms > 0.0) {
        c.fail(path, format!("must be a finite number of ms > 0, got {ms}"));
        return SimDuration::ZERO;
    }
    c.duration_s(path, ms / 1e3)
}

fn time(c: &mut Checker, t: &TimeSpec) -> (SimDuration, SimDuration, u32) {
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

fn plant(c: &mut Checker, p: &PlantSpec) -> PlantParams {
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
            c.fail(format!("{base}.{name}"), format!("must be a finite number ≥ 0, got {v}"));
        }
    }
    for (name, v) in [("drag_x_ns_per_m", p.drag_x_ns_per_m), ("drag_y_ns_per_m", p.drag_y_ns_per_m)] {
        if v == 0.0 {
            c.fail(format!("{base}.{name}"), "must be > 0: the heading estimator of eq. (9) divides by it");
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
        c.fail(format!("{base}.thrust_tilt_deg"), format!("must be below 90°, got {}", p.thrust_tilt_deg));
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

fn gains(c: &mut Checker, g: &ControlGains) {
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
    ] {
        if !(v.is_finite() && v >= 0.0) {
            c.fail(format!("{base}.{name}"), format!("must be a finite number ≥ 0, got {v}"));
        }
    }
}

fn noise(c: &mut Checker, n: &SensorNoise) {
    for (name, v) in [
        ("gps_m", n.gps_m),
        ("altitude_m", n.altitude_m),
        ("attitude_rad", n.attitude_rad),
        ("gyro_radps", n.gyro_radps),
        ("vertical_speed_mps", n.vertical_speed_mps),
        ("proximity_m", n.proximity_m),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            c.fail(format!("world.Airships.sensors.{name}"), format!("must be a finite σ ≥ 0, got {v}"));
        }
    }
}

/// Builds a PH reference, reporting an unflyable or degenerate path at `p`.
#[allow(clippy::too_many_arguments)] // the fields of two schema variants
fn ph_reference(
    c: &mut Checker,
    p: &str,
    poses: &[Pose],
    closed: bool,
    speed_mps: f64,
    start_s: f64,
    tangent_scale: Option<f64>,
    lateral_accel_mps2_max: f64,
) -> Option<Reference> {
    let before = c.error_count();
    c.positive(&format!("{p}.speed_mps"), speed_mps);
    if !(start_s.is_finite() && start_s >= 0.0) {
        c.fail(format!("{p}.start_s"), format!("must be a finite time ≥ 0 s, got {start_s}"));
    }
    c.positive(&format!("{p}.lateral_accel_mps2_max"), lateral_accel_mps2_max);
    if let Some(k) = tangent_scale
        && !(k.is_finite() && k > 0.0)
    {
        c.fail(format!("{p}.tangent_scale"), format!("must be a finite number > 0, got {k}"));
    }
    if c.error_count() > before {
        return None;
    }
    let tangents = match tangent_scale {
        Some(k) => Tangents::Fixed(k),
        None => Tangents::Tuned { kappa_max_per_m: lateral_accel_mps2_max / (speed_mps * speed_mps) },
    };
    match PhPath::through(poses, closed, tangents) {
        Ok(path) => Some(Reference::Ph(PhReference {
            path,
            speed_mps,
            start_s,
            tangents,
            kappa_max_per_m: lateral_accel_mps2_max / (speed_mps * speed_mps),
        })),
        Err(e) => {
            c.fail(p.to_owned(), e.to_string());
            None
        }
    }
}

fn reference(c: &mut Checker, path: &str, r: &ReferenceSpec) -> Option<Reference> {
    match r {
        ReferenceSpec::Ph {
            speed_mps,
            start_s,
            waypoints,
            closed,
            tangent_scale,
            lateral_accel_mps2_max,
        } => {
            let p = format!("{path}.Ph");
            if waypoints.len() < 2 {
                c.fail(format!("{p}.waypoints"), format!("needs at least 2 poses, got {}", waypoints.len()));
                return None;
            }
            if let Some((i, w)) = waypoints
                .iter()
                .enumerate()
                .find(|(_, w)| !(w.0.is_finite() && w.1.is_finite() && w.2.is_finite()))
            {
                c.fail(
                    format!("{p}.waypoints[{i}]"),
                    format!("must be finite, got ({}, {}, {})", w.0, w.1, w.2),
                );
                return None;
            }
            let poses: Vec<Pose> = waypoints
                .iter()
                .map(|w| Pose { pos: C64::new(w.0, w.1), heading_rad: w.2.to_radians() })
                .collect();
            ph_reference(
                c,
                &p,
                &poses,
                *closed,
                *speed_mps,
                *start_s,
                *tangent_scale,
                *lateral_accel_mps2_max,
            )
        }
        ReferenceSpec::RoundedSquare {
            speed_mps,
            start_s,
            origin_m,
            straight_m,
            corner_m,
            tangent_scale,
            lateral_accel_mps2_max,
        } => {
            let p = format!("{path}.RoundedSquare");
            let before = c.error_count();
            c.positive(&format!("{p}.straight_m"), *straight_m);
            c.positive(&format!("{p}.corner_m"), *corner_m);
            if !(origin_m.0.is_finite() && origin_m.1.is_finite()) {
                c.fail(
                    format!("{p}.origin_m"),
                    format!("must be finite, got ({}, {})", origin_m.0, origin_m.1),
                );
            }
            if c.error_count() > before {
                return None;
            }
            let poses = rounded_square(C64::new(origin_m.0, origin_m.1), *straight_m, *corner_m);
            ph_reference(c, &p, &poses, true, *speed_mps, *start_s, *tangent_scale, *lateral_accel_mps2_max)
        }
        ReferenceSpec::Polyline { speed_mps, start_s, waypoints, closed } => {
            let p = format!("{path}.Polyline");
            c.positive(&format!("{p}.speed_mps"), *speed_mps);
            if !(start_s.is_finite() && *start_s >= 0.0) {
                c.fail(format!("{p}.start_s"), format!("must be a finite time ≥ 0 s, got {start_s}"));
            }
            if waypoints.len() < 2 {
                c.fail(
                    format!("{p}.waypoints"),
                    format!("needs at least 2 waypoints, got {}", waypoints.len()),
                );
                return None;
            }
            let mut ok = true;
            for (i, w) in waypoints.iter().enumerate() {
                if !(w.0.is_finite() && w.1.is_finite()) {
                    c.fail(format!("{p}.waypoints[{i}]"), format!("must be finite, got ({}, {})", w.0, w.1));
                    ok = false;
                }
            }
            let n = waypoints.len();
            let segments = if *closed { n } else { n - 1 };
            for i in 0..segments {
                let (a, b) = (waypoints[i], waypoints[(i + 1) % n]);
                if a == b {
                    c.fail(
                        format!("{p}.waypoints[{}]", (i + 1) % n),
                        format!("repeats waypoint {i} ({}, {}): a segment of zero length", a.0, a.1),
                    );
                    ok = false;
                }
            }
            ok.then(|| {
                let points = waypoints.iter().map(|w| [w.0, w.1]).collect();
                Reference::Polyline(Polyline::new(points, *speed_mps, start_s.max(0.0), *closed))
            })
        }
    }
}

/// Checks one formation's graph: every member but the leader follows a member, the leader
/// follows no one, and every follower chain reaches the leader. Returns the first edge of each
/// follower (by member id) when the graph is sound.
fn graph<'a>(c: &mut Checker, path: &str, f: &'a FormationSpec) -> Option<BTreeMap<u32, &'a EdgeSpec>> {
    let before = c.error_count();
    if !f.members.contains(&f.leader) {
        c.fail(
            format!("{path}.leader"),
            format!("leader {} is not a member of formation {}", f.leader, f.id),
        );
    }
    let mut first: BTreeMap<u32, &EdgeSpec> = BTreeMap::new();
    let mut seen: Vec<(u32, u32)> = Vec::new();
    for (k, e) in f.edges.iter().enumerate() {
        let ep = format!("{path}.edges[{k}]");
        for (field, v) in [("follower", e.follower), ("leader", e.leader)] {
            if !f.members.contains(&v) {
                c.fail(format!("{ep}.{field}"), format!("vehicle {v} is not a member of formation {}", f.id));
            }
        }
        if e.follower == e.leader {
            c.fail(ep.clone(), format!("vehicle {} follows itself", e.follower));
        }
        if e.follower == f.leader {
            c.fail(
                format!("{ep}.follower"),
                format!("vehicle {} is the formation leader and follows no one", f.leader),
            );
        }
        if seen.contains(&(e.follower, e.leader)) {
            c.fail(ep.clone(), format!("duplicate edge {} → {}", e.follower, e.leader));
        }
        seen.push((e.follower, e.leader));
        c.positive(&format!("{ep}.range_m"), e.range_m);
        if !e.los_deg.is_finite() {
            c.fail(format!("{ep}.los_deg"), format!("must be finite, got {}", e.los_deg));
        }
        first.entry(e.follower).or_insert(e);
    }
    for m in &f.members {
        if *m != f.leader && !first.contains_key(m) {
            c.fail(
                format!("{path}.edges"),
                format!(
                    "vehicle {m} of formation {} follows no one and is not its leader {}",
                    f.id, f.leader
                ),
            );
        }
    }
    if c.error_count() > before {
        return None;
    }
    // Every chain of first edges must end at the leader.
    for m in &f.members {
        let mut chain = vec![*m];
        let mut at = *m;
        while at != f.leader {
            at = first[&at].leader;
            if chain.contains(&at) {
                chain.push(at);
                let text: Vec<String> = chain.iter().map(u32::to_string).collect();
                c.fail(
                    format!("{path}.edges"),
                    format!("follower chain {} never reaches leader {}", text.join(" → "), f.leader),
                );
                return None;
            }
            chain.push(at);
        }
    }
    Some(first)
}

pub(crate) fn validate(
    c: &mut Checker,
    time_spec: &TimeSpec,
    plant_spec: &PlantSpec,
    control: &ControlGains,
    sensors: &SensorNoise,
    formations: &[FormationSpec],
    metrics_from_s: f64,
) -> AirshipWorld {
    let (step, sample, p) = time(c, time_spec);
    let params = plant(c, plant_spec);
    gains(c, control);
    noise(c, sensors);
    if !(metrics_from_s.is_finite() && metrics_from_s >= 0.0) {
        c.fail("world.Airships.metrics_from_s", format!("must be a finite time ≥ 0 s, got {metrics_from_s}"));
    }
    if formations.is_empty() {
        c.fail("world.Airships.formations", "needs at least one formation");
    }
    // Vehicle ids are unique across the whole scenario.
    let mut index_of: BTreeMap<u32, u32> = BTreeMap::new();
    let mut formation_ids: Vec<u32> = Vec::new();
    for (fi, f) in formations.iter().enumerate() {
        let path = format!("world.Airships.formations[{fi}]");
        if formation_ids.contains(&f.id) {
            c.fail(format!("{path}.id"), format!("duplicate formation id {}", f.id));
        }
        formation_ids.push(f.id);
        if f.members.is_empty() {
            c.fail(format!("{path}.members"), format!("formation {} has no members", f.id));
        }
        for (mi, m) in f.members.iter().enumerate() {
            if index_of.contains_key(m) {
                c.fail(format!("{path}.members[{mi}]"), format!("duplicate vehicle id {m}"));
            } else if index_of.len() < VEHICLES_MAX {
                index_of.insert(*m, index_of.len() as u32);
            }
        }
        c.positive(&format!("{path}.altitude_m"), f.altitude_m);
    }
    if index_of.len() >= VEHICLES_MAX {
        c.fail("world.Airships.formations", format!("more than {VEHICLES_MAX} vehicles"));
    }
    let mut vehicles: Vec<Option<VehicleSpec>> = vec![None; index_of.len()];
    let mut pairs = Vec::new();
    for (fi, f) in formations.iter().enumerate() {
        let path = format!("world.Airships.formations[{fi}]");
        let reference = reference(c, &format!("{path}.reference"), &f.reference);
        let (Some(first), Some(reference)) = (graph(c, &path, f), reference) else { continue };
        let heading = reference.initial_heading_rad();
        // Lay the formation out on the ground: the leader at the reference start, each follower
        // at its offset behind the vehicle it follows, along the initial heading.
        let mut start: BTreeMap<u32, [f64; 2]> = BTreeMap::new();
        start.insert(f.leader, reference.start_m());
        // Each pass places the members whose leader is placed; stop when a pass places none
        // (duplicate members, already reported, would otherwise keep the count short forever).
        loop {
            let placed = start.len();
            for m in &f.members {
                if start.contains_key(m) {
                    continue;
                }
                let e = first[m];
                if let Some(l) = start.get(&e.leader).copied() {
                    let a = e.los_deg.to_radians() + heading;
                    start.insert(*m, [l[0] - e.range_m * libm::cos(a), l[1] - e.range_m * libm::sin(a)]);
                }
            }
            if start.len() == placed {
                break;
            }
        }
        for m in &f.members {
            let Some(&idx) = index_of.get(m) else { continue };
            let follows: Vec<FollowSpec> = f
                .edges
                .iter()
                .filter(|e| e.follower == *m)
                .filter_map(|e| {
                    Some(FollowSpec {
                        vehicle: *index_of.get(&e.leader)?,
                        range_m: e.range_m,
                        los_rad: e.los_deg.to_radians(),
                    })
                })
                .collect();
            if let Some(e) = first.get(m) {
                pairs.push(SpacingPair { follower: idx, leader: index_of[&e.leader], range_m: e.range_m });
            }
            let senses = follows.iter().map(|f| f.vehicle).collect();
            let role = if *m == f.leader { Role::Leader(reference.clone()) } else { Role::Follower(follows) };
            vehicles[idx as usize] = Some(VehicleSpec {
                id: *m,
                formation: f.id,
                z_ref_m: -f.altitude_m,
                start_m: start[m],
                role,
                initial_heading_rad: heading,
                senses,
            });
        }
    }
    let vehicles: Vec<VehicleSpec> = vehicles.into_iter().flatten().collect();
    // Nobody starts on top of anybody else.
    let mut clashes = 0;
    for (i, a) in vehicles.iter().enumerate() {
        for b in &vehicles[i + 1..] {
            let d = libm::hypot(a.start_m[0] - b.start_m[0], a.start_m[1] - b.start_m[1]);
            if d < START_SEPARATION_M_MIN && clashes < 5 {
                clashes += 1;
                c.fail(
                    "world.Airships.formations",
                    format!(
                        "vehicles {} and {} start {d:.3} m apart (at least {START_SEPARATION_M_MIN} m needed)",
                        a.id, b.id
                    ),
                );
            }
        }
    }
    pairs.sort_by_key(|p| p.follower);
    AirshipWorld {
        step,
        sample,
        network_period_samples: p,
        plant: params,
        gains: *control,
        noise: *sensors,
        vehicles,
        pairs,
        metrics_from_s,
        threats: Vec::new(),
        threat_margin_m: 2.0,
        faults: Vec::new(),
        network: None,
        detection: None,
        mission: None,
    }
}

/// Checks the detection settings; the DNFD monitors by vehicle index.
pub(crate) fn detection(
    c: &mut Checker,
    d: &DetectionSpec,
    w: &AirshipWorld,
) -> Option<(DetectionSpec, Vec<bool>)> {
    let base = "world.Airships.detection";
    let before = c.error_count();
    for (f, v) in [("start_s", d.start_s), ("hold_s", d.hold_s)] {
        if !(v.is_finite() && v >= 0.0) {
            c.fail(format!("{base}.{f}"), format!("must be a finite time ≥ 0 s, got {v}"));
        }
    }
    c.positive(&format!("{base}.proximity.range_factor"), d.proximity.range_factor);
    if d.proximity.missing_samples == 0 {
        c.fail(format!("{base}.proximity.missing_samples"), "must be at least 1");
    }
    if let Some(a) = &d.dafd {
        let p = format!("{base}.dafd");
        for (f, v) in
            [("tau_f_s", a.tau_f_s), ("tau_d_s", a.tau_d_s), ("window_s", a.window_s), ("poles.0", a.poles.0)]
        {
            c.positive(&format!("{p}.{f}"), v);
        }
        for (f, v) in [
            ("poles.1", a.poles.1),
            ("residual_tau_s", a.residual_tau_s),
            ("confirm_s", a.confirm_s),
            ("polytope_spread", a.polytope_spread),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                c.fail(format!("{p}.{f}"), format!("must be finite and ≥ 0, got {v}"));
            }
        }
        if a.polytope_spread >= 1.0 {
            c.fail(format!("{p}.polytope_spread"), format!("must be below 1, got {}", a.polytope_spread));
        }
        c.positive(&format!("{p}.attitude_gate_deg"), a.attitude_gate_deg);
        if let Some(th) = a.threshold_m {
            c.positive(&format!("{p}.threshold_m"), th);
        }
    }
    let mut monitors = vec![false; w.vehicles.len()];
    if let Some(n) = &d.dnfd {
        let p = format!("{base}.dnfd");
        if n.n1 == 0 || n.n2 <= n.n1 {
            c.fail(format!("{p}.n2"), format!("needs 0 < n1 < n2, got n1 = {}, n2 = {}", n.n1, n.n2));
        }
        let stride = n.stride_samples.max(1);
        if n.stride_samples == 0 || n.n1 % stride != 0 || n.n2 % stride != 0 {
            c.fail(
                format!("{p}.stride_samples"),
                format!("must be ≥ 1 and divide n1 = {} and n2 = {}, got {}", n.n1, n.n2, n.stride_samples),
            );
        }
        let pn = w.network_period_samples.max(1);
        if n.n1 % pn != 0 || n.n2 % pn != 0 {
            c.fail(format!("{p}.n1"), format!("n1 = {} and n2 = {} must be multiples of network_period_samples = {pn} (equal window durations for k's sequence)", n.n1, n.n2));
        }
        if n.n2 > 100_000 {
            c.fail(format!("{p}.n2"), format!("at most 100000 samples, got {}", n.n2));
        }
        for (f, v) in [("alpha", n.alpha), ("p_f", n.p_f)] {
            if !(v > 0.0 && v < 1.0) {
                c.fail(format!("{p}.{f}"), format!("must lie strictly between 0 and 1, got {v}"));
            }
        }
        if !(n.nu_floor_deg.is_finite() && n.nu_floor_deg >= 0.0) {
            c.fail(format!("{p}.nu_floor_deg"), format!("must be finite and ≥ 0, got {}", n.nu_floor_deg));
        }
        if n.confirm == 0 {
            c.fail(format!("{p}.confirm"), "must be at least 1");
        }
        if let Some(t) = n.t_dc_s {
            c.positive(&format!("{p}.t_dc_s"), t);
        }
        for (f, v) in [("t_dc_margin_s", n.t_dc_margin_s), ("speed_min_mps", n.speed_min_mps)] {
            if !(v.is_finite() && v >= 0.0) {
                c.fail(format!("{p}.{f}"), format!("must be finite and ≥ 0, got {v}"));
            }
        }
        c.positive(&format!("{p}.slot_error_m"), n.slot_error_m);
        // G_DNFD: monitor i needs indegree ≥ 2, its own heading and k's over the network.
        let asked: Vec<(String, u32)> = match &n.monitors {
            Some(ids) => ids.iter().enumerate().map(|(k, id)| (format!("{p}.monitors[{k}]"), *id)).collect(),
            None => w
                .vehicles
                .iter()
                .filter(|v| matches!(v.role, Role::Follower(_)))
                .map(|v| (format!("{p}.monitors"), v.id))
                .collect(),
        };
        for (path, id) in asked {
            let Some(i) = w.vehicles.iter().position(|v| v.id == id) else {
                c.fail(path, format!("no vehicle {id} in the scenario"));
                continue;
            };
            match &w.vehicles[i].role {
                Role::Leader(_) => c.fail(
                    path,
                    format!("vehicle {id} leads formation {} and has no leader to monitor", w.vehicles[i].formation),
                ),
                Role::Follower(_) if w.network.is_none() => c.fail(
                    path,
                    format!("vehicle {id} has indegree 1 in G_DNFD: without a network it never receives k's heading"),
                ),
                Role::Follower(_) => monitors[i] = true,
            }
        }
    }
    let spread = d.dafd.map_or(0.0, |a| a.polytope_spread);
    if let Some(a) = d.dafd.filter(|_| c.error_count() == before) {
        let spec = crate::detect::dafd::DafdSpec {
            period_s: w.sample.as_secs_f64(),
            drag_per_s: w.plant.drag_ns_per_m[0] / w.plant.mass_kg,
            gain_mps2: w.plant.hover_thrust_n() / w.plant.mass_kg,
            tau_f_s: a.tau_f_s,
            tau_d_s: a.tau_d_s,
            poles: a.poles,
            window_s: a.window_s,
            residual_tau_s: a.residual_tau_s,
        };
        if !spec.vertices_stable(spread) {
            c.fail(
                format!("{base}.dafd.poles"),
                format!("the observer is unstable at a vertex of the ±{spread} polytope"),
            );
        }
    }
    (c.error_count() == before).then(|| (d.clone(), monitors))
}
