//! The validated airship world: every vehicle laid out, and the typed parameters of every model.

use std::collections::{BTreeMap, BTreeSet};

use engine::SimDuration;

use crate::airship::params::{ControlGains, PlantParams, SensorNoise};
use crate::contact::CollisionParams;
use crate::detect::config::DetectionSpec;
use crate::faults::FaultPlan;
use crate::formation::Role;
use crate::geom::Vec2;
use crate::network::NetworkOptions;
use crate::ph::ThreatEvent;
use crate::plant::SpacingPair;

/// Closest two vehicles may start on the ground, m, whatever their envelopes (which must not
/// touch either).
pub const START_SEPARATION_M_MIN: f64 = 1.0;

/// Most vehicles in one scenario.
pub const VEHICLES_MAX: usize = 100_000;

/// One vehicle, validated and laid out.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleSetup {
    /// The paper's id.
    pub id: u32,
    /// Formation id.
    pub formation: u32,
    /// Commanded altitude as z (down), m.
    pub z_ref_m: f64,
    /// Start position on the ground, m.
    pub start_m: Vec2,
    /// Guidance role.
    pub role: Role,
    /// The formation's initial heading, rad.
    pub initial_heading_rad: f64,
    /// Indices of the vehicles its proximity sensors see.
    pub senses: Vec<u32>,
    /// How far its slot lies behind the formation's leader along the initial heading, m (the
    /// sum of ρ* cos λ* up its chain of first edges): a promoted leader flies the reference
    /// this far behind.
    pub slot_behind_m: f64,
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
    /// Nominal plant parameters (what the onboard computers and detectors use).
    pub plant: PlantParams,
    /// Envelope size and what contact does.
    pub collision: CollisionParams,
    /// Model mismatch: each vehicle's plant parameters dispersed by ± this, %.
    pub dispersion_pct: f64,
    /// Control gains.
    pub gains: ControlGains,
    /// Sensor noise.
    pub noise: SensorNoise,
    /// Every vehicle, by index (formation order, then member order).
    pub vehicles: Vec<VehicleSetup>,
    /// Follower–leader pairs scored for spacing (each follower's first edge).
    pub pairs: Vec<SpacingPair>,
    /// Spacing is scored from this time, s.
    pub metrics_from_s: f64,
    /// Threats that appear during the run, in time order of the file.
    pub threats: Vec<ThreatEvent>,
    /// Safety margin of re-planned paths, m.
    pub threat_margin_m: f64,
    /// Faults to inject, in file order, with what each draws per seed.
    pub faults: Vec<FaultPlan>,
    /// The network, if the onboard computers talk.
    pub network: Option<NetworkOptions>,
    /// Detection and reconfiguration, with the DNFD monitors by vehicle index.
    pub detection: Option<(DetectionSpec, Vec<bool>)>,
    /// Mission decisions, if any.
    pub mission: Option<crate::mission::world::MissionWorld>,
    /// The user detectors the scenario was validated against (those `detection.custom` names).
    pub registry: crate::detect::api::Registry,
    /// Index of each vehicle id in `vehicles` (the first, were an id repeated).
    pub(super) index_of_id: BTreeMap<u32, usize>,
    /// Every member id of every formation, laid out or not: a formation whose graph or reference
    /// is invalid has its error already and is not laid out, and its members are not reported
    /// missing again where other sections name them.
    pub(super) declared_ids: BTreeSet<u32>,
}

impl AirshipWorld {
    /// The index in `vehicles` of the vehicle with id `id`, if there is one (O(log n)).
    pub fn vehicle_index(&self, id: u32) -> Option<usize> {
        self.index_of_id.get(&id).copied()
    }

    /// Whether `id` is a member of a formation that was not laid out because of an error already
    /// reported (its graph or its reference): a check that finds no vehicle `id` then reports
    /// nothing, since the real cause is named once, where it is.
    pub(crate) fn set_aside(&self, id: u32) -> bool {
        self.declared_ids.contains(&id) && !self.index_of_id.contains_key(&id)
    }
}
