//! The RON schema of a scenario file: plain data, exactly as written by the user.
//!
//! Every struct and enum has `deny_unknown_fields`; enums are externally tagged. Field names
//! carry units. Defaults, where a field may be omitted, are named on the field.

use serde::{Deserialize, Serialize};

use super::distribution::{IdSpec, RealSpec};
use crate::airship::params::{ControlGains, SensorNoise};
use crate::network::{Jitter, LossModel};

/// The top level of a scenario file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name shown in summaries and traces.
    pub name: String,
    /// Master seed (default 1); `idcfd run --seed` overrides it.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Simulated time span, s (> 0).
    pub duration_s: f64,
    /// What is simulated.
    pub world: WorldSpec,
}

fn default_seed() -> u64 {
    1
}

/// What a scenario simulates.
// Parsed once per file: the size of the airship variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum WorldSpec {
    /// The PHOLD benchmark: `lps` logical processes exchanging hold events.
    Phold {
        /// Logical processes, ≥ 1.
        lps: u32,
        /// Events each LP starts with, ≥ 1.
        init_events: u32,
        /// Probability in [0, 1] that a new event goes to a random LP.
        remote_prob: f64,
        /// Mean exponential time increment, s (> 0).
        mean_increment_s: f64,
    },
    /// Airship formations: plant, sensors, onboard control.
    Airships {
        /// Integration step, sensor period and network period.
        time: TimeSpec,
        /// Physical parameters shared by every airship (defaults: docs/model-reference.md §1.2).
        #[serde(default)]
        plant: PlantSpec,
        /// Flight-control and guidance gains (defaults: docs/model-reference.md §1.3, §3).
        #[serde(default)]
        control: ControlGains,
        /// Sensor noise (defaults: docs/model-reference.md §1.2, A4).
        #[serde(default)]
        sensors: SensorNoise,
        /// The formations; vehicle ids are unique across all of them.
        formations: Vec<FormationSpec>,
        /// Formation figures (spacing error) count from this time, s (default 60): the
        /// initial take-off and acceleration transient is not scored.
        #[serde(default = "default_metrics_from_s")]
        metrics_from_s: f64,
        /// Threats that appear during the run; every leader re-plans around them (default none).
        #[serde(default)]
        threats: Vec<ThreatSpec>,
        /// Safety margin R_s − R_T of the re-planned paths, m (default 2: docs/model-reference.md A17).
        #[serde(default = "default_threat_margin_m")]
        threat_margin_m: f64,
        /// Faults injected into the plant (default none).
        #[serde(default)]
        faults: Vec<FaultSpec>,
        /// The network between the onboard computers (default: lossless, 1 tick of delay).
        #[serde(default)]
        network: NetworkSpec,
        /// Fault detection and reconfiguration (default: none).
        #[serde(default)]
        detection: Option<crate::detect::config::DetectionSpec>,
        /// Mission decisions over a route graph (default: none; the leaders fly their
        /// references).
        #[serde(default)]
        mission: Option<crate::mission::config::MissionSpec>,
    },
}

/// Every network knob (docs/model-reference.md §6, A20). Packets go out every T_n = p·T_s
/// (`time.network_period_samples`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct NetworkSpec {
    /// Whether the onboard computers talk at all (default true).
    pub enabled: bool,
    /// Loss process of every link (default None).
    pub loss: LossModel,
    /// Per-link loss processes: (from id, to id, loss).
    pub loss_links: Vec<(u32, u32, LossModel)>,
    /// Fixed delay, ms (default 0; at least one tick is always added).
    pub delay_ms: f64,
    /// Random delay (default None).
    pub jitter: Jitter,
    /// Delay quantum, ms (default 1).
    pub tick_ms: f64,
    /// Outages.
    pub outages: Vec<OutageSpec>,
}

impl Default for NetworkSpec {
    fn default() -> NetworkSpec {
        NetworkSpec {
            enabled: true,
            loss: LossModel::None,
            loss_links: Vec::new(),
            delay_ms: 0.0,
            jitter: Jitter::None,
            tick_ms: 1.0,
            outages: Vec::new(),
        }
    }
}

/// An interval with links down.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutageSpec {
    /// Start, s.
    pub start_s: f64,
    /// End, s (> start).
    pub end_s: f64,
    /// The links (from id, to id) that are down; left out: all of them.
    #[serde(default)]
    pub links: Option<Vec<(u32, u32)>>,
}

/// A fault of one vehicle (docs/model-reference.md §6), delivered as an event in lane FAULT at its onset.
///
/// The vehicle, the onset and every number of the kind may be a distribution, drawn per seed at
/// assembly (`scenario::distribution`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// The faulty vehicle's id, or `OneOf([ids])`.
    pub vehicle: IdSpec,
    /// Motor 1..4 for actuator faults; left out for buoyancy losses.
    #[serde(default)]
    pub motor: Option<u8>,
    /// What goes wrong.
    pub kind: FaultKindSpec,
    /// Onset t_f, s (≥ 0, not after the end), or a distribution inside the run.
    pub onset_s: RealSpec,
}

/// Fault kinds as written in a scenario; every number may be a distribution.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum FaultKindSpec {
    /// The motor output freezes at its value at the onset.
    LockInPlace,
    /// The motor jumps to `force_n` (default F_max).
    HardOver {
        /// F_HOF, N.
        #[serde(default)]
        force_n: Option<RealSpec>,
    },
    /// The motor ramps to `force_n` (default F_max) over `ramp_s`.
    HardOverRamp {
        /// F_HOF, N.
        #[serde(default)]
        force_n: Option<RealSpec>,
        /// T_r, s (> 0).
        ramp_s: RealSpec,
    },
    /// The motor approaches `force_n` (default F_max) with time constant `tau_s`.
    HardOverFirstOrder {
        /// F_HOF, N.
        #[serde(default)]
        force_n: Option<RealSpec>,
        /// τ_r, s (> 0).
        tau_s: RealSpec,
    },
    /// The motor free-wheels: no thrust.
    Float,
    /// The motor delivers `factor` of its command (κ_e ∈ [0, 1); default 0.5).
    LossOfEffectiveness {
        /// κ_e.
        #[serde(default = "default_effectiveness")]
        factor: RealSpec,
    },
    /// A step loss of `fraction` of the buoyancy (default 1: body damage).
    BuoyancyLossSudden {
        /// β ∈ [0, 1].
        #[serde(default = "default_one")]
        fraction: RealSpec,
    },
    /// A linear loss of `fraction` (default 1) of the buoyancy over `duration_s` (default 60).
    BuoyancyLossGradual {
        /// β ∈ [0, 1].
        #[serde(default = "default_one")]
        fraction: RealSpec,
        /// T_LOB, s (> 0).
        #[serde(default = "default_lob_duration_s")]
        duration_s: RealSpec,
    },
}

fn default_effectiveness() -> RealSpec {
    RealSpec::Value(0.5)
}

fn default_one() -> RealSpec {
    RealSpec::Value(1.0)
}

fn default_lob_duration_s() -> RealSpec {
    RealSpec::Value(60.0)
}

fn default_threat_margin_m() -> f64 {
    2.0
}

/// A threat disc that appears at a given time.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ThreatSpec {
    /// When it appears, s (≥ 0, before the end).
    pub appears_s: f64,
    /// Centre (x, y), m.
    pub centre_m: (f64, f64),
    /// Radius R_T, m (> 0).
    pub radius_m: f64,
}

fn default_metrics_from_s() -> f64 {
    60.0
}

/// Time settings: every period a whole number of nanoseconds, h dividing T_s.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Integration step h, ms (default 10).
    #[serde(default = "default_step_ms")]
    pub step_ms: f64,
    /// Sensor and control period T_s, ms (default 100); a multiple of h.
    #[serde(default = "default_sample_ms")]
    pub sample_ms: f64,
    /// p in T_n = p·T_s, the network period in samples (default 5), a positive integer.
    #[serde(default = "default_network_period_samples")]
    pub network_period_samples: u32,
}

fn default_step_ms() -> f64 {
    10.0
}

fn default_sample_ms() -> f64 {
    100.0
}

fn default_network_period_samples() -> u32 {
    5
}

/// Physical parameters of the airships (docs/model-reference.md §1.2). Any field left out takes its default.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct PlantSpec {
    /// M, kg (2.0).
    pub mass_kg: f64,
    /// g, m/s² (9.81).
    pub gravity_mps2: f64,
    /// F_B / (M g) (0.85: "almost lighter than air").
    pub buoyancy_ratio: f64,
    /// Thrust limit of each motor, N (3.5).
    pub thrust_n_max: f64,
    /// Moment arm of every motor, m (0.6).
    pub arm_m: f64,
    /// l_B, m (0.15).
    pub buoyancy_arm_m: f64,
    /// ρ, thrust tilt from the vertical, degrees (10).
    pub thrust_tilt_deg: f64,
    /// J_θ, kg·m² (0.56).
    pub inertia_yaw_kgm2: f64,
    /// J_γ, kg·m² (0.28).
    pub inertia_pitch_kgm2: f64,
    /// J_φ, kg·m² (0.28).
    pub inertia_roll_kgm2: f64,
    /// C_x, N·s/m (0.5).
    pub drag_x_ns_per_m: f64,
    /// C_y, N·s/m (0.5).
    pub drag_y_ns_per_m: f64,
    /// C_z, N·s/m (1.5).
    pub drag_z_ns_per_m: f64,
    /// C_θ, N·m·s/rad (0.2).
    pub drag_yaw_nms_per_rad: f64,
    /// C_γ, N·m·s/rad (0.2).
    pub drag_pitch_nms_per_rad: f64,
    /// C_φ, N·m·s/rad (0.2).
    pub drag_roll_nms_per_rad: f64,
    /// Radius of each vehicle's envelope, taken as a sphere, m (default √(2 J_θ / M) = 0.748:
    /// the radius of a uniform disc of mass M whose yaw inertia is J_θ; docs/model.md,
    /// "Collisions").
    pub envelope_radius_m: Option<f64>,
    /// What contact between two envelopes does (default `Lost`: both vehicles are lost).
    pub on_collision: CollisionSpec,
    /// Model mismatch: each vehicle's mass, net weight (through its buoyancy), linear drag and
    /// motor gains are the nominal values times a factor uniform on [1 − d, 1 + d],
    /// d = dispersion_pct / 100, drawn per seed
    /// from the vehicle's stream (default 3; 0: the exact nominal plant; docs/model.md,
    /// "Model mismatch").
    pub dispersion_pct: f64,
}

/// What contact between two envelopes does to both vehicles.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum CollisionSpec {
    /// Both vehicles are lost where they touched (as a crash on the ground).
    #[default]
    Lost,
    /// Both envelopes are torn: each loses this fraction β ∈ (0, 1] of its buoyancy at once and
    /// flies on as a faulty vehicle.
    Damage {
        /// β, the fraction of buoyancy lost.
        buoyancy_loss: f64,
    },
}

impl Default for PlantSpec {
    fn default() -> PlantSpec {
        PlantSpec {
            mass_kg: 2.0,
            gravity_mps2: 9.81,
            buoyancy_ratio: 0.85,
            thrust_n_max: 3.5,
            arm_m: 0.6,
            buoyancy_arm_m: 0.15,
            thrust_tilt_deg: 10.0,
            inertia_yaw_kgm2: 0.56,
            inertia_pitch_kgm2: 0.28,
            inertia_roll_kgm2: 0.28,
            drag_x_ns_per_m: 0.5,
            drag_y_ns_per_m: 0.5,
            drag_z_ns_per_m: 1.5,
            drag_yaw_nms_per_rad: 0.2,
            drag_pitch_nms_per_rad: 0.2,
            drag_roll_nms_per_rad: 0.2,
            envelope_radius_m: None,
            on_collision: CollisionSpec::Lost,
            dispersion_pct: 3.0,
        }
    }
}

/// One formation: its members, leader, edges of the formation graph G_FFC, and the leader's
/// reference.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FormationSpec {
    /// Formation id.
    pub id: u32,
    /// Flight altitude, m above ground (> 0); z* = −altitude.
    pub altitude_m: f64,
    /// The member that tracks the reference.
    pub leader: u32,
    /// Vehicle ids (the paper's: 1..n, leader of a string = 1).
    pub members: Vec<u32>,
    /// Who follows whom, with the prescribed geometry; every member but the leader needs one.
    pub edges: Vec<EdgeSpec>,
    /// The leader's reference trajectory.
    pub reference: ReferenceSpec,
}

/// An edge of the formation graph: `follower` keeps range and line of sight to `leader`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EdgeSpec {
    /// The following vehicle.
    pub follower: u32,
    /// The vehicle it follows (and senses).
    pub leader: u32,
    /// ρ*, m (> 0).
    pub range_m: f64,
    /// λ*, the line-of-sight angle to `leader` measured from the heading, degrees.
    pub los_deg: f64,
}

/// A leader reference.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum ReferenceSpec {
    /// Constant speed along straight segments through waypoints.
    Polyline {
        /// Speed along the path, m/s (> 0).
        speed_mps: f64,
        /// Time the reference starts moving, s (≥ 0); it holds at the first waypoint before.
        start_s: f64,
        /// (x, y) waypoints, m; at least two, consecutive ones distinct.
        waypoints: Vec<(f64, f64)>,
        /// Whether the path loops back to its first waypoint (default false).
        #[serde(default)]
        closed: bool,
    },
    /// Pythagorean-hodograph quintics through waypoint poses, flown at constant speed.
    Ph {
        /// Speed along the path, m/s (> 0).
        speed_mps: f64,
        /// Time the reference starts moving, s (≥ 0).
        start_s: f64,
        /// (x m, y m, heading degrees) poses; at least two, consecutive positions distinct.
        waypoints: Vec<(f64, f64, f64)>,
        /// Whether the path loops back to its first pose (default false).
        #[serde(default)]
        closed: bool,
        /// Tangent scale k (|r'| = k·chord at both ends); omitted: tuned per segment against
        /// κ_max = lateral_accel_mps2_max / V².
        #[serde(default)]
        tangent_scale: Option<f64>,
        /// Lateral acceleration the formation can fly, m/s² (default 0.36: T̄ sin 0.25 / M).
        #[serde(default = "default_lateral_accel")]
        lateral_accel_mps2_max: f64,
    },
    /// A closed rounded square (docs/model-reference.md §7.3): four straight legs joined by PH corners,
    /// counter-clockwise from `origin_m` heading +x.
    RoundedSquare {
        /// Speed along the path, m/s (> 0).
        speed_mps: f64,
        /// Time the reference starts moving, s (≥ 0).
        start_s: f64,
        /// Start of the first straight leg, (x, y) m.
        origin_m: (f64, f64),
        /// Length of each straight leg, m (> 0).
        straight_m: f64,
        /// Each corner joins points this far before and after the square's corner, m (> 0).
        corner_m: f64,
        /// Tangent scale of the corners; omitted: tuned against κ_max.
        #[serde(default)]
        tangent_scale: Option<f64>,
        /// Lateral acceleration the formation can fly, m/s² (default 0.36).
        #[serde(default = "default_lateral_accel")]
        lateral_accel_mps2_max: f64,
    },
}

fn default_lateral_accel() -> f64 {
    0.36
}
