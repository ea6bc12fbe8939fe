//! The deterministic part of a run summary (DESIGN.md, the `--json` contract).
//!
//! Wall-clock figures are added by `tools` and never enter the fingerprint. The plant's parts
//! (vehicles, faults, collisions, formation figures) are built here from [`PlantCore`].

use serde::{Deserialize, Serialize};

pub use crate::mission::summary::{
    DecisionSummary, EngagementSummary, KnownFaultSummary, KnownLossSummary, MissionFormationSummary,
    MissionSummary, UsableSummary,
};
use crate::plant::{PlantCore, Status};

/// What a finished run reports, independent of the machine it ran on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Master seed.
    pub seed: u64,
    /// Simulated time reached, s.
    pub sim_time_s: f64,
    /// Events delivered.
    pub events: u64,
    /// Final fingerprint, 16 hex digits.
    pub fingerprint: String,
    /// What was simulated: `"phold"` or `"airships"`.
    pub world: &'static str,
    /// Every vehicle (empty for PHOLD).
    pub vehicles: Vec<VehicleSummary>,
    /// Faults that have begun, in scenario order.
    pub faults: Vec<FaultSummary>,
    /// Envelope contacts, in time order.
    pub collisions: Vec<CollisionSummary>,
    /// Detections, by time then monitor.
    pub detections: Vec<DetectionSummary>,
    /// Re-attachments after detections and losses, by time then vehicle.
    pub reconfigurations: Vec<ReconfigurationSummary>,
    /// Detector statistics per vehicle (scenarios with detection).
    pub detectors: Vec<MonitorStats>,
    /// Formation figures (airship worlds only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formation: Option<FormationSummary>,
    /// Leader re-plans around threats, in vehicle order.
    pub replans: Vec<ReplanSummary>,
    /// Network counters (airship worlds with a network).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub network: Option<NetworkSummary>,
    /// Mission decisions and their outcome (scenarios with a mission).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mission: Option<MissionSummary>,
    /// The values this seed drew for the scenario's distributions, in scenario order (empty
    /// without distributions).
    pub drawn: Vec<DrawnSummary>,
}

/// One value drawn for this seed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DrawnSummary {
    /// The field path as `idcfd check` prints it, such as `world.Airships.faults[0].onset_s`.
    pub path: String,
    /// The value drawn, in the field's unit (a vehicle as its id).
    pub value: f64,
}

/// Network counters over every link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NetworkSummary {
    /// Packets sent.
    pub sent: u64,
    /// Packets delivered (stale ones included).
    pub delivered: u64,
    /// Packets lost (random loss and outages).
    pub lost: u64,
    /// Of those, lost to outages.
    pub lost_outage: u64,
    /// Delivered packets dropped by receivers as older than one already received.
    pub stale_dropped: u64,
}

/// One re-plan of a leader's reference.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplanSummary {
    /// The leader's id.
    pub vehicle: u32,
    /// When, s.
    pub time_s: f64,
    /// Index of the threat in the scenario.
    pub threat: u32,
    /// Whether a detour was needed.
    pub detoured: bool,
    /// Whether a flyable path was found (if not, the old reference was kept).
    pub ok: bool,
}

/// One vehicle at the end of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VehicleSummary {
    /// The paper's id.
    pub id: u32,
    /// Its formation.
    pub formation: u32,
    /// `"healthy"`, `"faulty"` or `"lost"`.
    pub status: &'static str,
    /// When it was lost, s.
    pub lost_at_s: Option<f64>,
    /// Altitude above ground at the end, m.
    pub final_altitude_m: f64,
    /// First time within 0.5 m of its commanded altitude, s (null if never).
    pub takeoff_s: Option<f64>,
    /// The plant it flew with (drawn per seed under model mismatch; the nominal values without).
    pub plant: VehiclePlantSummary,
}

/// One vehicle's own plant parameters.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VehiclePlantSummary {
    /// M, kg.
    pub mass_kg: f64,
    /// F_B, N.
    pub buoyancy_n: f64,
    /// C_x, C_y, C_z, N·s/m.
    pub drag_ns_per_m: [f64; 3],
    /// Gain of motors 1..4 (force produced per newton commanded).
    pub motor_gain: [f64; 4],
}

/// One contact between two envelopes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CollisionSummary {
    /// When (the end of the integration step in which they touched), s.
    pub time_s: f64,
    /// The two vehicles' ids.
    pub vehicles: [u32; 2],
    /// Of those, the ones that were faulty (a fault had begun) when they touched.
    pub faulty: Vec<u32>,
    /// Their relative speed, m/s.
    pub relative_speed_mps: f64,
}

/// One injected fault.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FaultSummary {
    /// Faulty vehicle id.
    pub vehicle: u32,
    /// Motor 1..4 for actuator faults.
    pub motor: Option<u8>,
    /// Fault kind.
    pub kind: &'static str,
    /// Onset, s.
    pub onset_s: f64,
    /// How large the fault is: F_HOF of a hard-over (N), κ_e of a loss of effectiveness, β of a
    /// buoyancy loss; null for lock-in-place and float.
    pub magnitude: Option<f64>,
}

/// One detection.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DetectionSummary {
    /// `"DAFD"`, `"DNFD"`, `"PROXIMITY"`, or a user detector's registered name.
    pub detector: &'static str,
    /// The detecting vehicle.
    pub monitor: u32,
    /// The vehicle flagged.
    pub suspect: u32,
    /// When, s.
    pub time_s: f64,
    /// The detector's score at the alarm (`event::Alarm::score`).
    pub score: f64,
}

/// One re-attachment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReconfigurationSummary {
    /// The re-attached vehicle.
    pub vehicle: u32,
    /// The vehicle it followed.
    pub from: Option<u32>,
    /// The vehicle it follows now (null: it leads).
    pub to: Option<u32>,
    /// When, s.
    pub time_s: f64,
    /// Its new range ρ*, m.
    pub range_m: f64,
    /// Time from the re-attachment until its spacing error fell below 1.5 m and stayed there
    /// for 10 s, s; null if it never did.
    pub settled_after_s: Option<f64>,
}

/// What one vehicle's detectors saw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MonitorStats {
    /// The vehicle.
    pub vehicle: u32,
    /// Disjoint windows of its own change test (the scenario's threshold).
    pub windows: u64,
    /// Of those, "changed".
    pub windows_changed: u64,
    /// Disjoint windows of the paper's test (full rate, binomial n_s).
    pub paper_windows: u64,
    /// Of those, "changed".
    pub paper_windows_changed: u64,
    /// Per monitored vehicle.
    pub suspects: Vec<SuspectStats>,
}

/// One monitor on one monitored vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuspectStats {
    /// The monitored vehicle.
    pub suspect: u32,
    /// Time DAFD evaluated it (gates open), s.
    pub dafd_monitored_s: f64,
    /// Largest DAFD J_r over that time, m.
    pub dafd_max_residual_m: f64,
    /// Time DNFD evaluated it (gates open), s.
    pub dnfd_monitored_s: f64,
    /// Episodes of F = 1 (before confirmation).
    pub dnfd_f1_episodes: u64,
}

/// Formation figures over the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormationSummary {
    /// RMS of (|distance to followed vehicle| − ρ*) over pairs of healthy vehicles (neither
    /// faulty nor lost) after the initial transient (`metrics_from_s`), m; null when nothing was
    /// scored.
    pub spacing_error_rms_m: Option<f64>,
    /// Closest approach of two healthy (neither faulty nor lost) airborne airships (altitude
    /// ≥ 1 m), centre to centre, at the samples, m; null if none.
    pub min_separation_m: Option<f64>,
    /// When it was reached (first), s; null if none.
    pub min_separation_time_s: Option<f64>,
    /// The two vehicles' ids; null if none.
    pub min_separation_pair: Option<[u32; 2]>,
    /// The same from the first re-attachment on; absent when nothing re-attached.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_separation_after_reconfiguration_m: Option<f64>,
}

/// Per-vehicle lines of the summary.
pub fn vehicle_summaries(p: &PlantCore) -> Vec<VehicleSummary> {
    p.vehicles
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let (status, lost_at_s) = match v.status {
                Status::Healthy if p.is_faulty(i) => ("faulty", None),
                Status::Healthy => ("healthy", None),
                Status::Lost { at_s } => ("lost", Some(at_s)),
            };
            VehicleSummary {
                id: v.id,
                formation: v.formation,
                status,
                lost_at_s,
                // + 0.0 turns the −0.0 of a vehicle on the ground into 0.0.
                final_altitude_m: -v.state[crate::airship::dynamics::Z] + 0.0,
                takeoff_s: v.takeoff_s,
                plant: VehiclePlantSummary {
                    mass_kg: v.plant.params.mass_kg,
                    buoyancy_n: v.plant.params.buoyancy_n,
                    drag_ns_per_m: v.plant.params.drag_ns_per_m,
                    motor_gain: v.plant.motor_gain,
                },
            }
        })
        .collect()
}

/// The faults that have begun, in scenario order.
pub fn fault_summaries(p: &PlantCore) -> Vec<FaultSummary> {
    p.faults
        .iter()
        .filter(|f| f.at_onset_n.is_some())
        .map(|f| FaultSummary {
            vehicle: p.vehicles[f.fault.vehicle as usize].id,
            motor: f.fault.motor.map(|m| m + 1),
            kind: f.fault.kind.name(),
            onset_s: f.fault.onset_s,
            magnitude: f.fault.kind.magnitude(),
        })
        .collect()
}

/// The formation figures of the summary.
pub fn formation_summary(p: &PlantCore) -> FormationSummary {
    let id = |i: u32| p.vehicles[i as usize].id;
    let min = p.metrics.min_separation_m;
    FormationSummary {
        spacing_error_rms_m: p.metrics.spacing_error_rms_m(),
        min_separation_m: min.is_finite().then_some(min),
        min_separation_time_s: p.metrics.min_separation_time_s,
        min_separation_pair: p.metrics.min_separation_pair.map(|[a, b]| [id(a), id(b)]),
        min_separation_after_reconfiguration_m: p
            .metrics
            .min_separation_after_reconfiguration_m
            .filter(|m| m.is_finite()),
    }
}

/// Every collision, with ids.
pub fn collision_summaries(p: &PlantCore) -> Vec<CollisionSummary> {
    let id = |i: u32| p.vehicles[i as usize].id;
    p.collisions
        .iter()
        .map(|c| CollisionSummary {
            time_s: c.time_s,
            vehicles: c.vehicles.map(id),
            faulty: c.vehicles.iter().zip(c.faulty).filter(|(_, f)| *f).map(|(v, _)| id(*v)).collect(),
            relative_speed_mps: c.contact.relative_speed_mps,
        })
        .collect()
}
