//! The detection settings of a scenario (`world.Airships.detection`), with their defaults
//! (docs/model-reference.md §1.4, §5.5, A9–A14; docs/detection.md says where they depart from the paper).
//! The RON schema and the runtime settings are the same structs.

use serde::{Deserialize, Serialize};

/// Everything about detection and reconfiguration. Absent: no detectors run.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectionSpec {
    /// Detectors start at this time, s (after take-off and the string has stretched out behind
    /// its accelerating leader). Default 80.
    pub start_s: f64,
    /// Monitors within two hops of a reconfiguration hold their tests this long, s. Default 30
    /// (≥ N_2 T_s + t_dc).
    pub hold_s: f64,
    /// The abrupt detector (default on).
    pub dafd: Option<DafdSettings>,
    /// The nonabrupt detector (default on).
    pub dnfd: Option<DnfdSettings>,
    /// Losses seen by the proximity sensors.
    pub proximity: ProximitySettings,
    /// User detectors, each by the name its program registered (`tools::library`;
    /// docs/writing-a-detector.md), run after the shipped ones in this order. Default none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub custom: Vec<CustomDetectorSpec>,
}

/// One user detector named in a scenario.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CustomDetectorSpec {
    /// The name its program registered.
    pub name: String,
    /// Its settings by name, each a number (what they mean is the detector's). Default none.
    #[serde(default)]
    pub params: std::collections::BTreeMap<String, f64>,
}

impl Default for DetectionSpec {
    fn default() -> DetectionSpec {
        DetectionSpec {
            start_s: 80.0,
            hold_s: 30.0,
            dafd: Some(DafdSettings::default()),
            dnfd: Some(DnfdSettings::default()),
            proximity: ProximitySettings::default(),
            custom: Vec::new(),
        }
    }
}

/// DAFD settings (docs/model-reference.md §1.4, A9).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct DafdSettings {
    /// τ_f of eq. (6), s. Default 1.
    pub tau_f_s: f64,
    /// τ_d of eq. (7), s. Default 0.2.
    pub tau_d_s: f64,
    /// Observer error poles −σ ± jω as (σ, ω), 1/s. Default (1.0, 0.7).
    pub poles: (f64, f64),
    /// Evaluation window T_w, s. Default 1.
    pub window_s: f64,
    /// Low-pass of the residual before its evaluation, s. Default 0.3 (0: the paper's raw RMS).
    pub residual_tau_s: f64,
    /// J_th, m: from `idcfd calibrate` (1.3 × the largest fault-free J_r). None: record only.
    pub threshold_m: Option<f64>,
    /// J_r must exceed J_th this long, s. Default 0.3.
    pub confirm_s: f64,
    /// A monitor whose own measured tilt (|γ| or |φ|) exceeded this in the last T_w is out of
    /// its own envelope (the tilt commands are limited to 0.25 rad = 14.3°) and does not
    /// evaluate, deg. Default 20.
    pub attitude_gate_deg: f64,
    /// Spread of the polytope of eq. (4) (C/M and T̄/M at ±spread), checked for observer
    /// stability. Default 0.2.
    pub polytope_spread: f64,
}

impl Default for DafdSettings {
    fn default() -> DafdSettings {
        DafdSettings {
            tau_f_s: 1.0,
            tau_d_s: 0.2,
            poles: (1.0, 0.7),
            window_s: 1.0,
            residual_tau_s: 0.3,
            threshold_m: None,
            confirm_s: 0.3,
            attitude_gate_deg: 20.0,
            polytope_spread: 0.2,
        }
    }
}

/// DNFD settings (docs/model-reference.md §5.5, A10–A13).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct DnfdSettings {
    /// Which vehicles monitor (ids); None: every follower.
    pub monitors: Option<Vec<u32>>,
    /// N_1 (own sequence, at T_s). Default 50.
    pub n1: u32,
    /// N_2 (own sequence, at T_s). Default 150.
    pub n2: u32,
    /// α. Default 0.95.
    pub alpha: f64,
    /// Design false-alarm probability p_F of one test. Default 1e-3.
    pub p_f: f64,
    /// Threshold law: `BetaBinomial` (default: the band is estimated) or `Binomial` (the paper).
    pub threshold: ThresholdLaw,
    /// The own sequence is subsampled at this stride (1: every sample), so that its samples
    /// are as far apart as k's (T_n). Default 5.
    pub stride_samples: u32,
    /// Floor on ν, deg: the smallest heading change the test reports. Default 4 (chosen on
    /// fault-free straights, docs/detection.md).
    pub nu_floor_deg: f64,
    /// t_dc, s; None (default): 2 (ρ_ij + ρ_jk)/V + `t_dc_margin_s`, from the current geometry
    /// and the formation's cruise speed V (25 s for case B's 3 m string).
    pub t_dc_s: Option<f64>,
    /// Margin of the geometric t_dc, s. Default 10.
    pub t_dc_margin_s: f64,
    /// N_c, consecutive F = 1 before declaring. Default 5.
    pub confirm: u32,
    /// A "changed" of k's test counts in eq. (15) once it holds on this many consecutive
    /// decisions of k (shorter runs are the test's false alarms, not a change of k that could
    /// explain the monitor's). Default 1, the paper's rule: 3 lifts DNFD's share of case B's
    /// float but names healthy vehicles in case A (measured, docs/detection.md).
    pub k_confirm: u32,
    /// The false-alarm probability at which each of k's decisions inside eq. (15)'s window is
    /// read when F claims that k did not change over all of t_dc; None (default): `p_f`, the
    /// paper's rule. The claim covers every decision of the window, so one test's p_F makes it
    /// fail, under no change of k, about t_dc / T_n times as often (docs/detection.md). Made
    /// the default with the followers' velocity damping and reverted again (issue 16, tenth
    /// pass): under 30–50 % packet loss the float on 6 made 8 name its healthy leader 7.
    pub k_window_p_f: Option<f64>,
    /// In eq. (15)'s first case a "changed" of k counts only if k's heading moved by at least
    /// this fraction of the monitor's own change (the shifts of the two tests' windows): k's
    /// change must be large enough to explain i's; a change of k made while k says it is out
    /// of its own slot counts whatever its size (k's word may only withhold an accusation). 0:
    /// the paper's rule (any change of k explains). Default 0.25, chosen on calibration seeds 1001–1040 (docs/detection.md):
    /// with the followers' velocity damping the linearised string gain is at most 1 per link,
    /// so a quarter leaves a factor 4 for transients and the two windows' misalignment.
    pub k_explains_ratio: f64,
    /// DNFD is off below this own speed, m/s. Default 0.2.
    pub speed_min_mps: f64,
    /// F (and a PROXIMITY range alarm) stays 0 unless the monitor measures j at least this
    /// far from j's slot on the formation's plan (its own position plus its proximity
    /// measurement of j, never j's word), m. Default 1.5.
    pub slot_error_m: f64,
    /// ... and farther from its slot than the monitor is from its own by at least this, m:
    /// of two vehicles that drift apart only the one that left the formation's geometry is
    /// accused. Default 0.5 (the noise of the difference of two GPS fixes, σ = 0.3 m each).
    pub slot_margin_m: f64,
    /// Both change tests run on the heading minus the plan's heading at the vehicle's slot, so
    /// that a planned turn is not a change. Default true.
    pub plan_relative: bool,
}

impl Default for DnfdSettings {
    fn default() -> DnfdSettings {
        DnfdSettings {
            monitors: None,
            n1: 50,
            n2: 150,
            alpha: 0.95,
            p_f: 1e-3,
            threshold: ThresholdLaw::BetaBinomial,
            stride_samples: 5,
            nu_floor_deg: 4.0,
            t_dc_s: None,
            t_dc_margin_s: 10.0,
            confirm: 5,
            k_confirm: 1,
            k_window_p_f: None,
            k_explains_ratio: 0.25,
            speed_min_mps: 0.2,
            slot_error_m: 1.5,
            slot_margin_m: 0.5,
            plan_relative: true,
        }
    }
}

/// How n_s is derived.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum ThresholdLaw {
    /// The paper's binomial bound (eq. (14), corrected reading).
    Binomial,
    /// The beta-binomial law of the count inside an estimated band.
    BetaBinomial,
}

/// Loss detection by the proximity sensors (docs/model-reference.md §7.2).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProximitySettings {
    /// A followed vehicle farther than this × ρ* (for `missing_samples` samples) is lost. Default 3 (at PH corners the string stretches to 2ρ*).
    pub range_factor: f64,
    /// A followed vehicle missing from this many consecutive samples is lost. Default 3.
    pub missing_samples: u32,
}

impl Default for ProximitySettings {
    fn default() -> ProximitySettings {
        ProximitySettings { range_factor: 3.0, missing_samples: 3 }
    }
}
