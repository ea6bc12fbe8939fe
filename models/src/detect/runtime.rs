//! The settings every vehicle's detectors share, derived once from the scenario: DAFD's
//! observer, the change tests' windows and thresholds (eqs. (10)–(14)), T_s, T_n, the cruise
//! speeds and who monitors.

use super::change::ChangeTestParams;
use super::config::{DetectionSpec, DnfdSettings, ThresholdLaw};
use super::dafd::DafdParams;
use super::threshold::ThresholdTable;
use crate::airship::params::PlantParams;

/// The settings every vehicle's detectors share, derived once from the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectionRuntime {
    /// The scenario's settings.
    pub spec: DetectionSpec,
    /// DAFD's observer.
    pub dafd: Option<DafdParams>,
    /// The decision test on the own (subsampled) sequence.
    pub own_test: ChangeTestParams,
    /// The test on k's sequence (at T_n).
    pub k_test: ChangeTestParams,
    /// The threshold at which k's decisions are read inside eq. (15)'s window when F claims
    /// that k did not change (`dnfd.k_window_p_f`; `k_test`'s table by default).
    pub k_window_table: ThresholdTable,
    /// The paper's test (full rate, binomial n_s, ν floor 0.5°), for comparison only.
    pub paper_test: ChangeTestParams,
    /// T_s, ns.
    pub period_ns: u64,
    /// T_n, ns.
    pub tn_ns: u64,
    /// Cruise speed V of each formation leader's reference (by vehicle index), m/s.
    pub cruise_mps: Vec<f64>,
    /// Vehicles allowed to run DNFD (by index).
    pub dnfd_monitors: Vec<bool>,
    /// The formation's separation distance (`control.separation_m`), m: 0 until the world sets it.
    pub separation_m: f64,
    /// `spec.dnfd`, or its defaults when the scenario has none (the settings the slot gate and
    /// PROXIMITY's rules read either way).
    pub dnfd_settings: DnfdSettings,
    /// How long a follower needs to take up a new speed, ns: two time constants M/C_x of
    /// eq. (1)'s velocity on the nominal plant (86 % of a step; 8 s nominal). A follower
    /// re-attached from afar is not judged by whether it closes before then, and a vehicle
    /// accuses a follower only once it has kept its own slot that long (`proximity.rs`).
    pub speed_settle_ns: u64,
}

impl DetectionRuntime {
    /// The runtime settings for a world sampled every `period_ns` with T_n = p T_s.
    pub fn new(
        spec: DetectionSpec,
        params: &PlantParams,
        period_ns: u64,
        p: u32,
        cruise_mps: Vec<f64>,
        dnfd_monitors: Vec<bool>,
    ) -> DetectionRuntime {
        let period_s = period_ns as f64 * 1e-9;
        let dafd = spec.dafd.map(|d| DafdParams {
            period_s,
            drag_per_s: params.drag_ns_per_m[0] / params.mass_kg,
            gain_mps2: (params.mass_kg * params.gravity_mps2 - params.buoyancy_n) / params.mass_kg,
            tau_f_s: d.tau_f_s,
            tau_d_s: d.tau_d_s,
            poles: d.poles,
            window_s: d.window_s,
            residual_tau_s: d.residual_tau_s,
        });
        let n = spec.dnfd.clone().unwrap_or_default();
        let tn_ns = period_ns * u64::from(p);
        let (test_ns, window_ns) = (u64::from(n.n1) * period_ns, u64::from(n.n2) * period_ns);
        let table_at = |spacing_ns: u64, p_f: f64| {
            let (nn, mm) = ((test_ns / spacing_ns) as u32, ((window_ns - test_ns) / spacing_ns) as u32);
            match n.threshold {
                ThresholdLaw::BetaBinomial => ThresholdTable::beta_binomial(nn, mm, n.alpha, p_f),
                ThresholdLaw::Binomial => ThresholdTable::binomial(nn, mm, n.alpha, p_f),
            }
        };
        let table = |spacing_ns: u64| table_at(spacing_ns, n.p_f);
        let spec_at = |spacing_ns: u64, floor_deg: f64, table: ThresholdTable| ChangeTestParams {
            test_ns,
            window_ns,
            spacing_ns,
            alpha: n.alpha,
            nu_floor_rad: floor_deg.to_radians(),
            table,
        };
        let own_spacing = period_ns * u64::from(n.stride_samples.max(1));
        let paper_table = ThresholdTable::binomial(n.n1, n.n2 - n.n1, n.alpha, n.p_f);
        DetectionRuntime {
            dafd,
            own_test: spec_at(own_spacing, n.nu_floor_deg, table(own_spacing)),
            k_test: spec_at(tn_ns, n.nu_floor_deg, table(tn_ns)),
            k_window_table: table_at(tn_ns, n.k_window_p_f.unwrap_or(n.p_f)),
            paper_test: spec_at(period_ns, 0.5, paper_table),
            spec,
            period_ns,
            tn_ns,
            cruise_mps,
            dnfd_monitors,
            separation_m: 0.0,
            dnfd_settings: n,
            speed_settle_ns: (2.0 * params.mass_kg / params.drag_ns_per_m[0] * 1e9) as u64,
        }
    }
}
