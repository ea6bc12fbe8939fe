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
}
