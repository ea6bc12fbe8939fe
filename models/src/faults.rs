//! The fault library (docs/model-reference.md §6): actuator faults on one motor and buoyancy loss, as pure
//! functions of time.
//!
//! Convention of eq. (3): `F_j(t) = F_jn(t) − δ_j(t)` with `δ_j = 0` before the onset t_f, where
//! `F_jn` is the fault-free (commanded, saturated) output. Each kind gives the output after t_f:
//!
//! | kind | F_j(t) for t ≥ t_f |
//! |---|---|
//! | lock-in-place | F_jn(t_f) |
//! | hard-over, abrupt | F_HOF (default F_max) |
//! | hard-over, ramp | F_jn(t) + (F_HOF − F_jn(t)) · min(1, (t − t_f)/T_r) |
//! | hard-over, first order | F_jn(t) + (F_HOF − F_jn(t)) · (1 − e^{−(t − t_f)/τ}) |
//! | float | 0 |
//! | loss of effectiveness | κ_e · F_jn(t) |
//!
//! Buoyancy: sudden `F_B(t) = F_B0 (1 − β)` from t_f; gradual
//! `F_B(t) = F_B0 · max(0, 1 − β (t − t_f)/T_LOB)`.
//!
//! A [`FaultPlan`] is a fault whose vehicle, onset or numbers may be drawn per seed: each drawn
//! value has a stream of its own, `scenario/faults/{k}/{field}` (`{field}` as in the scenario:
//! `vehicle`, `onset_s`, `kind.force_n`), so adding a draw shifts no other draw and no model's
//! stream, and a plan with nothing to draw creates no stream at all.

use engine::Stream;

/// What goes wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    /// The motor output freezes at its value at the onset.
    LockInPlace,
    /// The motor jumps to `force_n` (abrupt).
    HardOver {
        /// F_HOF, N.
        force_n: f64,
    },
    /// The motor ramps to `force_n` over `ramp_s` (nonabrupt).
    HardOverRamp {
        /// F_HOF, N.
        force_n: f64,
        /// T_r, s.
        ramp_s: f64,
    },
    /// The motor approaches `force_n` with time constant `tau_s` (nonabrupt).
    HardOverFirstOrder {
        /// F_HOF, N.
        force_n: f64,
        /// τ_r, s.
        tau_s: f64,
    },
    /// The motor free-wheels: no thrust.
    Float,
    /// The motor delivers `factor` (κ_e ∈ [0, 1)) of its command.
    LossOfEffectiveness {
        /// κ_e.
        factor: f64,
    },
    /// A step loss of the fraction β of the buoyancy (body damage).
    BuoyancyLossSudden {
        /// β ∈ [0, 1].
        fraction: f64,
    },
    /// A linear loss of the fraction β over `duration_s`.
    BuoyancyLossGradual {
        /// β ∈ [0, 1].
        fraction: f64,
        /// T_LOB, s.
        duration_s: f64,
    },
}

impl FaultKind {
    /// The name used in summaries.
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::LockInPlace => "lock_in_place",
            FaultKind::HardOver { .. } => "hard_over",
            FaultKind::HardOverRamp { .. } => "hard_over_ramp",
            FaultKind::HardOverFirstOrder { .. } => "hard_over_first_order",
            FaultKind::Float => "float",
            FaultKind::LossOfEffectiveness { .. } => "loss_of_effectiveness",
            FaultKind::BuoyancyLossSudden { .. } => "buoyancy_loss_sudden",
            FaultKind::BuoyancyLossGradual { .. } => "buoyancy_loss_gradual",
        }
    }

    /// The number that says how large the fault is: F_HOF of a hard-over, κ_e of a loss of
    /// effectiveness, β of a buoyancy loss; none for lock-in-place and float.
    pub fn magnitude(&self) -> Option<f64> {
        match *self {
            FaultKind::HardOver { force_n }
            | FaultKind::HardOverRamp { force_n, .. }
            | FaultKind::HardOverFirstOrder { force_n, .. } => Some(force_n),
            FaultKind::LossOfEffectiveness { factor } => Some(factor),
            FaultKind::BuoyancyLossSudden { fraction } | FaultKind::BuoyancyLossGradual { fraction, .. } => {
                Some(fraction)
            }
            FaultKind::LockInPlace | FaultKind::Float => None,
        }
    }

    /// The kind's number named `name` as in the scenario (`force_n`, `ramp_s`, ...), to set a
    /// drawn value; none if the kind has no such number.
    pub fn param_mut(&mut self, name: &str) -> Option<&mut f64> {
        match (self, name) {
            (FaultKind::HardOver { force_n }, "force_n")
            | (FaultKind::HardOverRamp { force_n, .. }, "force_n")
            | (FaultKind::HardOverFirstOrder { force_n, .. }, "force_n") => Some(force_n),
            (FaultKind::HardOverRamp { ramp_s, .. }, "ramp_s") => Some(ramp_s),
            (FaultKind::HardOverFirstOrder { tau_s, .. }, "tau_s") => Some(tau_s),
            (FaultKind::LossOfEffectiveness { factor }, "factor") => Some(factor),
            (FaultKind::BuoyancyLossSudden { fraction }, "fraction")
            | (FaultKind::BuoyancyLossGradual { fraction, .. }, "fraction") => Some(fraction),
            (FaultKind::BuoyancyLossGradual { duration_s, .. }, "duration_s") => Some(duration_s),
            (
                FaultKind::LockInPlace
                | FaultKind::HardOver { .. }
                | FaultKind::HardOverRamp { .. }
                | FaultKind::HardOverFirstOrder { .. }
                | FaultKind::Float
                | FaultKind::LossOfEffectiveness { .. }
                | FaultKind::BuoyancyLossSudden { .. }
                | FaultKind::BuoyancyLossGradual { .. },
                _,
            ) => None,
        }
    }

    /// Whether the fault acts on one motor (rather than on the buoyancy).
    pub fn is_actuator(&self) -> bool {
        match self {
            FaultKind::LockInPlace
            | FaultKind::HardOver { .. }
            | FaultKind::HardOverRamp { .. }
            | FaultKind::HardOverFirstOrder { .. }
            | FaultKind::Float
            | FaultKind::LossOfEffectiveness { .. } => true,
            FaultKind::BuoyancyLossSudden { .. } | FaultKind::BuoyancyLossGradual { .. } => false,
        }
    }
}

/// The actual output of a motor at `t_s` under `kind` with onset `onset_s`, given its fault-free
/// output `nominal_n` now and `at_onset_n` at the onset.
pub fn actuator_output(kind: &FaultKind, nominal_n: f64, at_onset_n: f64, t_s: f64, onset_s: f64) -> f64 {
    if t_s < onset_s {
        return nominal_n;
    }
    let since = t_s - onset_s;
    match *kind {
        FaultKind::LockInPlace => at_onset_n,
        FaultKind::HardOver { force_n } => force_n,
        FaultKind::HardOverRamp { force_n, ramp_s } => {
            nominal_n + (force_n - nominal_n) * (since / ramp_s).min(1.0)
        }
        FaultKind::HardOverFirstOrder { force_n, tau_s } => {
            nominal_n + (force_n - nominal_n) * (1.0 - libm::exp(-since / tau_s))
        }
        FaultKind::Float => 0.0,
        FaultKind::LossOfEffectiveness { factor } => factor * nominal_n,
        FaultKind::BuoyancyLossSudden { .. } | FaultKind::BuoyancyLossGradual { .. } => nominal_n,
    }
}

/// The buoyancy at `t_s` under `kind` with onset `onset_s`, from the healthy `initial_n`.
pub fn buoyancy(kind: &FaultKind, initial_n: f64, t_s: f64, onset_s: f64) -> f64 {
    if t_s < onset_s {
        return initial_n;
    }
    match *kind {
        FaultKind::BuoyancyLossSudden { fraction } => initial_n * (1.0 - fraction),
        FaultKind::BuoyancyLossGradual { fraction, duration_s } => {
            initial_n * (1.0 - fraction * (t_s - onset_s) / duration_s).max(0.0)
        }
        FaultKind::LockInPlace
        | FaultKind::HardOver { .. }
        | FaultKind::HardOverRamp { .. }
        | FaultKind::HardOverFirstOrder { .. }
        | FaultKind::Float
        | FaultKind::LossOfEffectiveness { .. } => initial_n,
    }
}

/// A fault of one vehicle, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fault {
    /// Vehicle index.
    pub vehicle: u32,
    /// Motor index 0..3 for actuator faults.
    pub motor: Option<u8>,
    /// What goes wrong.
    pub kind: FaultKind,
    /// Onset, s.
    pub onset_s: f64,
}

/// A distribution a fault's real number is drawn from, validated (finite, ordered, in range).
#[derive(Clone, Debug, PartialEq)]
pub enum Distribution {
    /// Uniform on [lo, hi).
    Uniform {
        /// Lower bound, included.
        lo: f64,
        /// Upper bound, excluded.
        hi: f64,
    },
    /// One of these values, each equally likely (not empty).
    OneOf(Vec<f64>),
}

impl Distribution {
    /// One draw from `s`.
    pub fn draw(&self, s: &mut Stream) -> f64 {
        match self {
            Distribution::Uniform { lo, hi } => s.uniform_range(*lo, *hi),
            Distribution::OneOf(xs) => xs[s.below(xs.len() as u64) as usize],
        }
    }
}

/// A value of a fault drawn per seed, and what it was.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawn {
    /// The field as written in the scenario under the fault: `vehicle`, `onset_s`, `kind.force_n`.
    pub field: String,
    /// The value: a vehicle index for `vehicle`, else the number in the scenario's unit.
    pub value: f64,
}

/// A fault as the scenario gives it: its fixed values, and the ones drawn per seed instead.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultPlan {
    /// The fault; a drawn field holds a placeholder that [`FaultPlan::draw`] replaces.
    pub fault: Fault,
    /// Vehicle indices one of which is drawn (`vehicle: OneOf([...])`); empty: the vehicle is fixed.
    pub vehicles: Vec<u32>,
    /// The onset's distribution, if it is drawn.
    pub onset_s: Option<Distribution>,
    /// The kind's drawn numbers by name (`force_n`, `ramp_s`, ...), in the kind's field order.
    pub params: Vec<(&'static str, Distribution)>,
}

impl FaultPlan {
    /// A plan that draws nothing.
    pub fn fixed(fault: Fault) -> FaultPlan {
        FaultPlan { fault, vehicles: Vec::new(), onset_s: None, params: Vec::new() }
    }

    /// The fault of the run with master seed `seed`, this plan being fault `k` of the scenario,
    /// and the values drawn (vehicle, onset, then the kind's numbers).
    pub fn draw(&self, k: usize, seed: u64) -> (Fault, Vec<Drawn>) {
        let mut fault = self.fault;
        let mut drawn = Vec::new();
        let stream = |field: &str| Stream::new(seed, &format!("scenario/faults/{k}/{field}"));
        if !self.vehicles.is_empty() {
            let n = self.vehicles.len() as u64;
            fault.vehicle = self.vehicles[stream("vehicle").below(n) as usize];
            drawn.push(Drawn { field: "vehicle".to_owned(), value: f64::from(fault.vehicle) });
        }
        if let Some(d) = &self.onset_s {
            fault.onset_s = d.draw(&mut stream("onset_s"));
            drawn.push(Drawn { field: "onset_s".to_owned(), value: fault.onset_s });
        }
        for (name, d) in &self.params {
            let field = format!("kind.{name}");
            let value = d.draw(&mut stream(&field));
            match fault.kind.param_mut(name) {
                Some(x) => *x = value,
                None => panic!("validation let fault {k} draw `{name}`, a number its kind does not have"),
            }
            drawn.push(Drawn { field, value });
        }
        (fault, drawn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Output just before, at and after the onset (t_f = 10 s), for a command that changes
    /// from 0.8 N at the onset to 1.2 N later.
    fn around(kind: FaultKind) -> [f64; 3] {
        let tf = 10.0;
        [
            actuator_output(&kind, 0.8, 0.8, tf - 1e-9, tf),
            actuator_output(&kind, 0.8, 0.8, tf, tf),
            actuator_output(&kind, 1.2, 0.8, tf + 5.0, tf),
        ]
    }

    #[test]
    fn each_actuator_fault_follows_its_formula_before_at_and_after_onset() {
        assert_eq!(around(FaultKind::LockInPlace), [0.8, 0.8, 0.8]);
        assert_eq!(around(FaultKind::HardOver { force_n: 3.5 }), [0.8, 3.5, 3.5]);
        assert_eq!(around(FaultKind::Float), [0.8, 0.0, 0.0]);
        assert_eq!(around(FaultKind::LossOfEffectiveness { factor: 0.5 }), [0.8, 0.4, 0.6]);
        let ramp = around(FaultKind::HardOverRamp { force_n: 3.5, ramp_s: 20.0 });
        assert_eq!(ramp[..2], [0.8, 0.8]);
        assert!((ramp[2] - (1.2 + (3.5 - 1.2) * 0.25)).abs() < 1e-12);
        let fo = around(FaultKind::HardOverFirstOrder { force_n: 3.5, tau_s: 5.0 });
        assert_eq!(fo[..2], [0.8, 0.8]);
        assert!((fo[2] - (1.2 + (3.5 - 1.2) * (1.0 - libm::exp(-1.0)))).abs() < 1e-12);
        // The ramp saturates at F_HOF.
        assert_eq!(
            actuator_output(&FaultKind::HardOverRamp { force_n: 3.5, ramp_s: 20.0 }, 1.2, 0.8, 40.0, 10.0),
            3.5
        );
    }

    #[test]
    fn buoyancy_losses_follow_their_formulas_before_at_and_after_onset() {
        let fb = 16.677;
        let sudden = FaultKind::BuoyancyLossSudden { fraction: 0.7 };
        assert_eq!(buoyancy(&sudden, fb, 9.999, 10.0), fb);
        assert!((buoyancy(&sudden, fb, 10.0, 10.0) - 0.3 * fb).abs() < 1e-12);
        assert!((buoyancy(&sudden, fb, 50.0, 10.0) - 0.3 * fb).abs() < 1e-12);
        let gradual = FaultKind::BuoyancyLossGradual { fraction: 1.0, duration_s: 60.0 };
        assert_eq!(buoyancy(&gradual, fb, 9.999, 10.0), fb);
        assert_eq!(buoyancy(&gradual, fb, 10.0, 10.0), fb);
        assert!((buoyancy(&gradual, fb, 40.0, 10.0) - 0.5 * fb).abs() < 1e-12);
        assert_eq!(buoyancy(&gradual, fb, 100.0, 10.0), 0.0);
        // Actuator faults leave buoyancy alone, and buoyancy faults leave the motors alone.
        assert_eq!(buoyancy(&FaultKind::Float, fb, 20.0, 10.0), fb);
        assert_eq!(actuator_output(&sudden, 1.1, 0.8, 20.0, 10.0), 1.1);
    }

    #[test]
    fn a_plan_draws_each_value_from_its_own_stream_and_a_fixed_plan_draws_nothing() {
        let fault =
            Fault { vehicle: 1, motor: Some(0), kind: FaultKind::HardOver { force_n: 0.0 }, onset_s: 0.0 };
        assert_eq!(FaultPlan::fixed(fault).draw(0, 7), (fault, Vec::new()));
        let plan = FaultPlan {
            fault,
            vehicles: vec![2, 3, 4],
            onset_s: Some(Distribution::Uniform { lo: 120.0, hi: 560.0 }),
            params: vec![("force_n", Distribution::Uniform { lo: 1.0, hi: 3.5 })],
        };
        let (f, drawn) = plan.draw(0, 7);
        assert!([2, 3, 4].contains(&f.vehicle));
        assert!((120.0..560.0).contains(&f.onset_s));
        assert_eq!(f.kind.magnitude().map(|m| (1.0..3.5).contains(&m)), Some(true));
        let fields: Vec<&str> = drawn.iter().map(|d| d.field.as_str()).collect();
        assert_eq!(fields, ["vehicle", "onset_s", "kind.force_n"]);
        assert_eq!(drawn[1].value, f.onset_s);
        // The onset's draw is the first uniform of its named stream, whatever else is drawn.
        let alone = FaultPlan { vehicles: Vec::new(), params: Vec::new(), ..plan.clone() };
        assert_eq!(alone.draw(0, 7).0.onset_s, f.onset_s);
        let mut s = Stream::new(7, "scenario/faults/0/onset_s");
        assert_eq!(f.onset_s, s.uniform_range(120.0, 560.0));
        // Another fault index is another stream.
        assert_ne!(plan.draw(1, 7).0.onset_s, f.onset_s);
    }
}
