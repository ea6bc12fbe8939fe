//! The payloads of [`Ev`](super::Ev): what models tell each other, beside the enum that carries it.
//!
//! These types belong to no model: the sender builds them, the receiver reads them, and the event
//! log encodes them (`encode`: floats as bits, little-endian integers, fixed field order; changing
//! it changes every fingerprint). Vehicles are named by index (0-based, scenario order) unless a
//! field says id.

use crate::airship::control::OwnMeasurement;
use crate::geom::Vec2;
use crate::reference::Reference;

/// Why a run aborts: a vehicle's state component became NaN or infinite.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AbortCause {
    /// The vehicle's id (the paper's, as in the summary; every other payload names vehicles
    /// by index).
    pub vehicle_id: u32,
    /// The state component.
    pub field: &'static str,
}

/// Two envelopes touched: the centres of vehicles `vehicles` (indices, lower first) came
/// closer than the sum of their envelope radii during the step that ends now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The two vehicles, by index, lower first.
    pub vehicles: [u32; 2],
    /// Distance of their centres at the end of the step, m.
    pub distance_m: f64,
    /// Their relative speed at the end of the step, m/s.
    pub relative_speed_mps: f64,
}

impl Contact {
    /// Appends the canonical bytes for the fingerprint.
    pub fn encode(&self, out: &mut Vec<u8>) {
        for v in self.vehicles {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for v in [self.distance_m, self.relative_speed_mps] {
            out.extend_from_slice(&v.to_bits().to_le_bytes());
        }
    }
}

/// One neighbour's relative position as measured by a proximity sensor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeighbourMeasurement {
    /// Index of the sensed vehicle.
    pub vehicle: u32,
    /// (x_j − x_i, y_j − y_i) + noise, m.
    pub rel_m: Vec2,
    /// z_j − z_i + noise, m, from its own stream: for separation only, which keeps clear of
    /// envelopes in three dimensions (docs/model.md, "Separation"); no detector reads it.
    pub dz_m: f64,
}

/// Everything one vehicle measures at a sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Index of the measuring vehicle.
    pub vehicle: u32,
    /// Its own state, noisy.
    pub own: OwnMeasurement,
    /// The neighbours it senses, in the order of its sensing list (the formation graph's:
    /// what the detectors use).
    pub neighbours: Vec<NeighbourMeasurement>,
    /// The other vehicles within the proximity sensor's range, by index: for separation only,
    /// never for detection (docs/model.md, "Separation").
    pub nearby: Vec<NeighbourMeasurement>,
}

impl Measurement {
    /// Appends the canonical bytes (floats as bits) for the fingerprint.
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.vehicle.to_le_bytes());
        let o = &self.own;
        for v in o.pos_m.iter().chain(&o.att_rad).chain(&o.rates_radps).chain(std::iter::once(&o.vz_mps)) {
            out.extend_from_slice(&v.to_bits().to_le_bytes());
        }
        for list in [&self.neighbours, &self.nearby] {
            out.extend_from_slice(&(list.len() as u32).to_le_bytes());
            for n in list {
                out.extend_from_slice(&n.vehicle.to_le_bytes());
                out.extend_from_slice(&n.rel_m[0].to_bits().to_le_bytes());
                out.extend_from_slice(&n.rel_m[1].to_bits().to_le_bytes());
                out.extend_from_slice(&n.dz_m.to_bits().to_le_bytes());
            }
        }
    }
}

/// What a packet carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Payload {
    /// The sender's course estimate ψ̂ of eq. (9), rad (for the nonabrupt detector).
    pub course_rad: f64,
    /// The sender's velocity estimate, m/s.
    pub velocity_mps: Vec2,
    /// A leader's reference x*, y* and its velocity (node 0 for its followers).
    pub reference: Option<(Vec2, Vec2)>,
    /// How far the sender is from its slot: |formation error| for a follower, its distance to
    /// the reference for a leader, m (what the detectors of its followers check).
    pub slot_error_m: f64,
}

/// One packet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Packet {
    /// Sending vehicle index.
    pub from: u32,
    /// Receiving vehicle index.
    pub to: u32,
    /// Per-link sequence number (set by the network).
    pub seq: u64,
    /// Send time, ns.
    pub sent_ns: u64,
    /// Contents.
    pub payload: Payload,
}

impl Packet {
    /// Canonical bytes for the fingerprint.
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.from.to_le_bytes());
        out.extend_from_slice(&self.to.to_le_bytes());
        out.extend_from_slice(&self.seq.to_le_bytes());
        out.extend_from_slice(&self.sent_ns.to_le_bytes());
        let p = &self.payload;
        for v in [p.course_rad, p.velocity_mps[0], p.velocity_mps[1], p.slot_error_m] {
            out.extend_from_slice(&v.to_bits().to_le_bytes());
        }
        match p.reference {
            None => out.push(0),
            Some((pos, vel)) => {
                out.push(1);
                for v in pos.iter().chain(&vel) {
                    out.extend_from_slice(&v.to_bits().to_le_bytes());
                }
            }
        }
    }
}

/// One re-attachment of a vehicle after a detection or a loss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reattachment {
    /// The re-attached vehicle (index).
    pub vehicle: u32,
    /// The vehicle it followed before (index).
    pub from: Option<u32>,
    /// The vehicle it follows now (None: it leads).
    pub to: Option<u32>,
    /// Its new range, m (0 when leading).
    pub range_m: f64,
    /// Its new line of sight, rad.
    pub los_rad: f64,
    /// When, ns since the start.
    pub time_ns: u64,
}

impl Reattachment {
    /// When, s (`time_ns × 1e-9`, the conversion the detectors use).
    pub fn time_s(&self) -> f64 {
        self.time_ns as f64 * 1e-9
    }
}

/// Which detector raised an alarm: one of the shipped three, or a detector a user registered
/// by name (`models::detect::api::Registry`; docs/writing-a-detector.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Detector {
    /// The abrupt detector.
    Dafd,
    /// The nonabrupt detector.
    Dnfd,
    /// The proximity sensors (a loss).
    Proximity,
    /// A user's detector, by its registered name.
    User(&'static str),
}

impl Detector {
    /// The summary's name.
    pub fn name(self) -> &'static str {
        match self {
            Detector::Dafd => "DAFD",
            Detector::Dnfd => "DNFD",
            Detector::Proximity => "PROXIMITY",
            Detector::User(name) => name,
        }
    }
}

/// A detection, broadcast to every vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alarm {
    /// Detector.
    pub detector: Detector,
    /// Monitor (vehicle index).
    pub monitor: u32,
    /// Suspect (vehicle index).
    pub suspect: u32,
    /// When, ns.
    pub time_ns: u64,
    /// The detector's score at the alarm (DAFD: J_r in m; DNFD: the consecutive F = 1
    /// evaluations; PROXIMITY: the consecutive samples missing or far; a user's detector: its own).
    pub score: f64,
}

impl Alarm {
    /// Canonical bytes. A shipped detector's alarm is its tag, monitor, suspect and time, as
    /// before the detector interface (its score is a function of the events before it, and
    /// leaving it out keeps the pinned fingerprints); a user's detector adds the length and
    /// bytes of its name and the score's bits.
    pub fn encode(&self, out: &mut Vec<u8>) {
        let tag: u8 = match self.detector {
            Detector::Dafd => 0,
            Detector::Dnfd => 1,
            Detector::Proximity => 2,
            Detector::User(_) => 3,
        };
        out.push(tag);
        out.extend_from_slice(&self.monitor.to_le_bytes());
        out.extend_from_slice(&self.suspect.to_le_bytes());
        out.extend_from_slice(&self.time_ns.to_le_bytes());
        if let Detector::User(name) = self.detector {
            out.extend_from_slice(&(name.len() as u32).to_le_bytes());
            out.extend_from_slice(name.as_bytes());
            out.extend_from_slice(&self.score.to_bits().to_le_bytes());
        }
    }
}

/// A new reference for one vehicle.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteOrder {
    /// The vehicle (index).
    pub vehicle: u32,
    /// The group's leg.
    pub reference: Reference,
    /// Whether this vehicle starts leading (a split's tail).
    pub lead: bool,
    /// The group holds at its target: a follower keeps its slot along the heading it has now
    /// (its own course estimate is noise once the group is at rest, docs/model-reference.md A5).
    pub hold: bool,
}

impl RouteOrder {
    /// The trace record: vehicle, lead flag, start time and length of the leg.
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.vehicle.to_le_bytes());
        out.push(u8::from(self.lead) | (u8::from(self.hold) << 1));
        if let Reference::Ph(r) = &self.reference {
            out.extend_from_slice(&r.start_s.to_bits().to_le_bytes());
            out.extend_from_slice(&r.path.length().to_bits().to_le_bytes());
        }
    }
}
