//! Validation of the faults and threats: vehicles, motors, kinds, times inside the run, and the
//! whole support of every distribution a fault draws from.

use engine::SimDuration;

use super::world::AirshipWorld;
use crate::faults::{Distribution, Fault, FaultKind, FaultPlan};
use crate::formation::Role;
use crate::ph::{C64, Threat, ThreatEvent};
use crate::reference::Reference;
use crate::scenario::checker::Checker;
use crate::scenario::distribution::{IdSpec, RealSpec};
use crate::scenario::schema::{FaultKindSpec, FaultSpec, ThreatSpec};

/// Validates the faults: a known vehicle, a motor 1..4 exactly for actuator faults, parameters
/// in range, and an onset inside the run. A distribution is checked on its whole support: every
/// vehicle of a `OneOf` exists, a `Uniform`'s bounds are finite and ordered, and every bound or
/// listed value passes the check a plain value would.
pub(crate) fn faults(
    c: &mut Checker,
    specs: &[FaultSpec],
    duration: SimDuration,
    w: &AirshipWorld,
) -> Vec<FaultPlan> {
    let fmax = w.plant.thrust_n_max;
    let mut out = Vec::new();
    for (i, f) in specs.iter().enumerate() {
        let p = format!("world.Airships.faults[{i}]");
        let before = c.error_count();
        let (vehicle, vehicles) = vehicles(c, &format!("{p}.vehicle"), &f.vehicle, w);
        let mut params = Vec::new();
        let mut num = |c: &mut Checker,
                       name: &'static str,
                       spec: &RealSpec,
                       check: &dyn Fn(&mut Checker, &str, f64)| {
            let (v, d) = real(c, &format!("{p}.kind.{name}"), spec, check);
            params.extend(d.map(|d| (name, d)));
            v
        };
        let force = |c: &mut Checker, path: &str, v: f64| {
            if !(v.is_finite() && (0.0..=fmax).contains(&v)) {
                c.fail(path, format!("must be in [0, {fmax}] N (the motor range), got {v}"));
            }
        };
        let fmax_spec = RealSpec::Value(fmax);
        let positive = |c: &mut Checker, path: &str, v: f64| c.positive(path, v);
        let probability = |c: &mut Checker, path: &str, v: f64| c.probability(path, v);
        let kind = match &f.kind {
            FaultKindSpec::LockInPlace => FaultKind::LockInPlace,
            FaultKindSpec::HardOver { force_n } => FaultKind::HardOver {
                force_n: num(c, "force_n", force_n.as_ref().unwrap_or(&fmax_spec), &force),
            },
            FaultKindSpec::HardOverRamp { force_n, ramp_s } => FaultKind::HardOverRamp {
                force_n: num(c, "force_n", force_n.as_ref().unwrap_or(&fmax_spec), &force),
                ramp_s: num(c, "ramp_s", ramp_s, &positive),
            },
            FaultKindSpec::HardOverFirstOrder { force_n, tau_s } => FaultKind::HardOverFirstOrder {
                force_n: num(c, "force_n", force_n.as_ref().unwrap_or(&fmax_spec), &force),
                tau_s: num(c, "tau_s", tau_s, &positive),
            },
            FaultKindSpec::Float => FaultKind::Float,
            FaultKindSpec::LossOfEffectiveness { factor } => {
                let effectiveness = |c: &mut Checker, path: &str, v: f64| {
                    if !(0.0..1.0).contains(&v) {
                        c.fail(path, format!("κ_e must be in [0, 1), got {v}"));
                    }
                };
                FaultKind::LossOfEffectiveness { factor: num(c, "factor", factor, &effectiveness) }
            }
            FaultKindSpec::BuoyancyLossSudden { fraction } => {
                FaultKind::BuoyancyLossSudden { fraction: num(c, "fraction", fraction, &probability) }
            }
            FaultKindSpec::BuoyancyLossGradual { fraction, duration_s } => FaultKind::BuoyancyLossGradual {
                fraction: num(c, "fraction", fraction, &probability),
                duration_s: num(c, "duration_s", duration_s, &positive),
            },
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
        let label = match &f.vehicle {
            IdSpec::Value(id) => id.to_string(),
            IdSpec::OneOf(ids) => format!("OneOf({ids:?})"),
        };
        let onset = |c: &mut Checker, path: &str, t: f64| match SimDuration::from_secs_f64(t) {
            Ok(at) if at > duration => {
                c.fail(path, format!("{t} s is after the end of the scenario ({duration})"))
            }
            Ok(_) => {}
            Err(e) => c.fail(path, format!("{e} (vehicle {label})")),
        };
        let (onset_s, onset_draw) = real(c, &format!("{p}.onset_s"), &f.onset_s, &onset);
        if c.error_count() == before
            && let Some(v) = vehicle
        {
            out.push(FaultPlan {
                fault: Fault { vehicle: v, motor, kind, onset_s },
                vehicles,
                onset_s: onset_draw,
                params,
            });
        }
    }
    out
}

/// The vehicle of a fault: its index if fixed (the first one's if drawn), and the indices a
/// `OneOf` draws from (empty if fixed).
fn vehicles(c: &mut Checker, path: &str, spec: &IdSpec, w: &AirshipWorld) -> (Option<u32>, Vec<u32>) {
    match spec {
        IdSpec::Value(id) => {
            let v = w.vehicle_index(*id);
            if v.is_none() && !w.set_aside(*id) {
                c.fail(path, format!("no vehicle {id} in the scenario"));
            }
            (v.map(|v| v as u32), Vec::new())
        }
        IdSpec::OneOf(ids) => {
            if ids.is_empty() {
                c.fail(path, "OneOf([]) names no vehicle: list at least one");
            }
            let mut out = Vec::new();
            for id in ids {
                match w.vehicle_index(*id) {
                    Some(v) => out.push(v as u32),
                    None if w.set_aside(*id) => {}
                    None => c.fail(path, format!("OneOf names vehicle {id}, which is not in the scenario")),
                }
            }
            (out.first().copied(), out)
        }
    }
}

/// A real number of a fault: its value now (a fixed value, or a placeholder from the support
/// that the draw replaces) and its distribution if drawn. `check` reports a value at `path` that
/// a plain number may not take; a distribution's bounds and listed values must pass it too.
fn real(
    c: &mut Checker,
    path: &str,
    spec: &RealSpec,
    check: &dyn Fn(&mut Checker, &str, f64),
) -> (f64, Option<Distribution>) {
    match spec {
        RealSpec::Value(v) => {
            check(c, path, *v);
            (*v, None)
        }
        RealSpec::Uniform(lo, hi) => {
            if !(lo.is_finite() && hi.is_finite()) {
                c.out_of_range(path, format!("Uniform's bounds must be finite, got Uniform({lo}, {hi})"));
            } else if lo >= hi {
                c.out_of_range(
                    path,
                    format!("Uniform's bounds must be ordered (lo < hi), got Uniform({lo}, {hi})"),
                );
            } else {
                check(c, path, *lo);
                check(c, path, *hi);
            }
            (*lo, Some(Distribution::Uniform { lo: *lo, hi: *hi }))
        }
        RealSpec::OneOf(xs) => {
            if xs.is_empty() {
                c.fail(path, "OneOf([]) lists no value: list at least one");
            }
            for x in xs {
                check(c, path, *x);
            }
            (xs.first().copied().unwrap_or(0.0), Some(Distribution::OneOf(xs.clone())))
        }
    }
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
