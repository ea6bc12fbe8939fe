//! Validation of the faults and threats: vehicles, motors, kinds, times inside the run.

use engine::SimDuration;

use super::world::AirshipWorld;
use crate::faults::{Fault, FaultKind};
use crate::formation::Role;
use crate::ph::{C64, Threat, ThreatEvent};
use crate::reference::Reference;
use crate::scenario::checker::Checker;
use crate::scenario::schema::{FaultKindSpec, FaultSpec, ThreatSpec};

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
        let vehicle = w.vehicle_index(f.vehicle);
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
        c.out_of_range(
            "world.Airships.threat_margin_m",
            format!("must be a finite number ≥ 0, got {margin_m}"),
        );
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
