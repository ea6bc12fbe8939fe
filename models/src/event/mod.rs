//! The closed event enum of every idcfd simulation, and the lanes of one instant.
//!
//! Each variant's lane is fixed here (DESIGN.md, "Lanes within one instant"); the table in
//! `ARCHITECTURE.md` mirrors [`lanes`] and a test pins the two together. Payloads stay small
//! (large ones are boxed) so that a pending event is cheap in the kernel's slab.

use engine::Lane;

mod payload;

pub use payload::{
    AbortCause, Alarm, Contact, Detector, Measurement, NeighbourMeasurement, Packet, Payload, Reattachment,
    RouteOrder,
};

/// The lanes of one co-simulation instant, lower first.
pub mod lanes {
    use engine::Lane;

    /// Plant integration step that brings every airship to t, and the envelope contacts it
    /// found: sensors must see x(t).
    pub const DYNAMICS: Lane = Lane(0);
    /// Fault onsets and body damage at t: the interval before t used healthy forces.
    pub const FAULT: Lane = Lane(1);
    /// Sampling at T_s of own state and neighbour ranges: reads x(t) after faults.
    pub const SENSOR: Lane = Lane(2);
    /// Packet deliveries, sent earlier and delayed: data available at t.
    pub const NETWORK: Lane = Lane(3);
    /// Heading estimator, DAFD and DNFD evaluations: use the samples and packets of t.
    pub const DETECT: Lane = Lane(4);
    /// Guidance, flight control and reconfiguration: acts on the detections of t.
    pub const CONTROL: Lane = Lane(5);
    /// Markov combat transitions, decision epochs, re-planning: mission level, slowest.
    pub const DECISION: Lane = Lane(6);
    /// Benchmark models (PHOLD) that share no instant with a co-simulation.
    pub const BENCH: Lane = Lane(7);

    /// Every lane with its name, in delivery order.
    pub const ALL: [(Lane, &str); 8] = [
        (DYNAMICS, "DYNAMICS"),
        (FAULT, "FAULT"),
        (SENSOR, "SENSOR"),
        (NETWORK, "NETWORK"),
        (DETECT, "DETECT"),
        (CONTROL, "CONTROL"),
        (DECISION, "DECISION"),
        (BENCH, "BENCH"),
    ];

    /// The name of a lane, `"?"` for one not in [`ALL`].
    pub fn name(lane: Lane) -> &'static str {
        ALL.iter().find(|(l, _)| *l == lane).map_or("?", |(_, n)| n)
    }
}

/// Every event is at most 16 bytes: the kernel's payload slab holds one per pending event, and
/// PHOLD at 10 000 pending lost 15 % of its rate when a 48-byte variant crept in. Payloads larger
/// than a few words are boxed.
const _: () = assert!(size_of::<Ev>() <= 16, "Ev grew beyond 16 bytes: box the new payload");

/// Every event of an idcfd simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum Ev {
    /// PHOLD: one hold event for a logical process.
    Phold,
    /// Plant: integrate every airship from t − h to t.
    Step,
    /// Plant: the integration left the finite numbers; the run ends here (sent by the plant to
    /// itself, so that the cause is in the event log and the trace).
    RunAborted(Box<AbortCause>),
    /// Plant: two envelopes touched in the step that ends now (sent by the plant to itself
    /// right after the step, so that the contact is in the event log and the trace); by default
    /// both vehicles are lost.
    Collision(Box<Contact>),
    /// Plant: sample every airship's sensors at t.
    Sample,
    /// Onboard: this vehicle's measurements of t.
    Measured(Box<Measurement>),
    /// Onboard: run guidance and flight control at t.
    ControlTick,
    /// Onboard: run the detectors on the sample of t.
    DetectTick,
    /// Onboard: a detection, broadcast by its monitor to every vehicle.
    Alarm(Box<Alarm>),
    /// Plant: a vehicle re-attached (its spacing is scored against its new leader, and its
    /// proximity sensor tracks it).
    Reattached(Box<Reattachment>),
    /// Plant: a vehicle's motor force commands, held until the next.
    Command {
        /// Vehicle index.
        vehicle: u32,
        /// F₁..F₄, N (boxed: it would quadruple the size of every event).
        forces_n: Box<[f64; 4]>,
    },
    /// Network: an onboard hands a packet to the network now.
    Send(Box<Packet>),
    /// Onboard: a packet arrives.
    Deliver(Box<Packet>),
    /// Plant: fault number `fault` of the scenario begins now.
    FaultOnset {
        /// Index into the scenario's faults.
        fault: u32,
    },
    /// Onboard (leaders): threat number `threat` of the scenario appears now.
    ThreatAppears {
        /// Index into the scenario's threats.
        threat: u32,
    },
    /// Log: a leader re-planned its reference (sent to itself so that it is in the event log).
    Replanned {
        /// Vehicle index.
        vehicle: u32,
        /// The threat that caused it.
        threat: u32,
        /// Whether a detour was needed.
        detoured: bool,
        /// Whether a flyable path was found (if not, the old reference is kept).
        ok: bool,
    },
    /// Mission: a decision epoch: group `group`'s reference reaches its next node now.
    Epoch {
        /// The group (mission track number).
        group: u32,
    },
    /// Mission: a Markov combat transition: the unit of the zone group `group` crosses engaged
    /// it, and `lost` of its vehicles are hit.
    Engage {
        /// The group.
        group: u32,
        /// Vehicles hit.
        lost: u8,
    },
    /// Mission: scripted hit number `hit` of the scenario (one vehicle of its formation).
    ScriptedHit {
        /// Index into the scenario's scripted hits.
        hit: u32,
    },
    /// Plant: body damage to vehicle `vehicle`: a sudden loss of all its buoyancy. In lane
    /// DECISION with the combat transition that causes it; the plant applies it from this
    /// instant on (the next step integrates the interval after it, as for a FAULT onset).
    Hit {
        /// Vehicle index.
        vehicle: u32,
    },
    /// Onboard: a new route reference from the mission (leaders fly it; followers keep it in
    /// case they are promoted).
    Route(Box<RouteOrder>),
    /// Onboard and plant: vehicle `vehicle` leads a sub-formation split off its formation: it
    /// follows nobody any more.
    Detached {
        /// Vehicle index.
        vehicle: u32,
    },
}

impl engine::Event for Ev {
    fn lane(&self) -> Lane {
        match self {
            Ev::Phold => lanes::BENCH,
            Ev::Step | Ev::RunAborted(_) | Ev::Collision(_) => lanes::DYNAMICS,
            Ev::Sample | Ev::Measured(_) => lanes::SENSOR,
            Ev::ControlTick | Ev::Command { .. } | Ev::Reattached(_) => lanes::CONTROL,
            Ev::DetectTick | Ev::Alarm(_) => lanes::DETECT,
            Ev::ThreatAppears { .. }
            | Ev::Replanned { .. }
            | Ev::Epoch { .. }
            | Ev::Engage { .. }
            | Ev::ScriptedHit { .. }
            | Ev::Route(_)
            | Ev::Detached { .. }
            | Ev::Hit { .. } => lanes::DECISION,
            Ev::FaultOnset { .. } => lanes::FAULT,
            Ev::Send(_) => lanes::CONTROL,
            Ev::Deliver(_) => lanes::NETWORK,
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Ev::Phold => "Phold",
            Ev::Step => "Step",
            Ev::RunAborted(_) => "RunAborted",
            Ev::Collision(_) => "Collision",
            Ev::Sample => "Sample",
            Ev::Measured(_) => "Measured",
            Ev::ControlTick => "ControlTick",
            Ev::DetectTick => "DetectTick",
            Ev::Alarm(_) => "Alarm",
            Ev::Reattached(_) => "Reattached",
            Ev::Command { .. } => "Command",
            Ev::ThreatAppears { .. } => "ThreatAppears",
            Ev::FaultOnset { .. } => "FaultOnset",
            Ev::Send(_) => "Send",
            Ev::Deliver(_) => "Deliver",
            Ev::Replanned { .. } => "Replanned",
            Ev::Epoch { .. } => "Epoch",
            Ev::Engage { .. } => "Engage",
            Ev::ScriptedHit { .. } => "ScriptedHit",
            Ev::Hit { .. } => "Hit",
            Ev::Route(_) => "Route",
            Ev::Detached { .. } => "Detached",
        }
    }

    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Ev::Phold => out.push(0),
            Ev::Step => out.push(1),
            Ev::RunAborted(c) => {
                out.push(14);
                out.extend_from_slice(&c.vehicle_id.to_le_bytes());
                out.extend_from_slice(c.field.as_bytes());
            }
            Ev::Collision(c) => {
                out.push(21);
                c.encode(out);
            }
            Ev::Sample => out.push(2),
            Ev::Measured(m) => {
                out.push(3);
                m.encode(out);
            }
            Ev::ControlTick => out.push(4),
            Ev::DetectTick => out.push(11),
            Ev::Alarm(a) => {
                out.push(12);
                a.encode(out);
            }
            Ev::Reattached(r) => {
                out.push(13);
                out.extend_from_slice(&r.vehicle.to_le_bytes());
                for v in [r.from, r.to] {
                    out.extend_from_slice(&v.unwrap_or(u32::MAX).to_le_bytes());
                }
                for v in [r.range_m, r.los_rad, r.time_s()] {
                    out.extend_from_slice(&v.to_bits().to_le_bytes());
                }
            }
            Ev::Command { vehicle, forces_n } => {
                out.push(5);
                out.extend_from_slice(&vehicle.to_le_bytes());
                for f in forces_n.iter() {
                    out.extend_from_slice(&f.to_bits().to_le_bytes());
                }
            }
            Ev::Send(p) => {
                out.push(9);
                p.encode(out);
            }
            Ev::Deliver(p) => {
                out.push(10);
                p.encode(out);
            }
            Ev::FaultOnset { fault } => {
                out.push(8);
                out.extend_from_slice(&fault.to_le_bytes());
            }
            Ev::ThreatAppears { threat } => {
                out.push(6);
                out.extend_from_slice(&threat.to_le_bytes());
            }
            Ev::Replanned { vehicle, threat, detoured, ok } => {
                out.push(7);
                out.extend_from_slice(&vehicle.to_le_bytes());
                out.extend_from_slice(&threat.to_le_bytes());
                out.push(u8::from(*detoured));
                out.push(u8::from(*ok));
            }
            Ev::Epoch { group } => {
                out.push(15);
                out.extend_from_slice(&group.to_le_bytes());
            }
            Ev::Engage { group, lost } => {
                out.push(16);
                out.extend_from_slice(&group.to_le_bytes());
                out.push(*lost);
            }
            Ev::ScriptedHit { hit } => {
                out.push(17);
                out.extend_from_slice(&hit.to_le_bytes());
            }
            Ev::Hit { vehicle } => {
                out.push(18);
                out.extend_from_slice(&vehicle.to_le_bytes());
            }
            Ev::Route(r) => {
                out.push(19);
                r.encode(out);
            }
            Ev::Detached { vehicle } => {
                out.push(20);
                out.extend_from_slice(&vehicle.to_le_bytes());
            }
        }
    }
}
