//! The closed event enum of every idcfd simulation, and the lanes of one instant.
//!
//! Each variant's lane is fixed here (DESIGN.md, "Lanes within one instant"); the table in
//! `ARCHITECTURE.md` mirrors [`lanes`] and a test pins the two together. Payloads stay small
//! (large ones are boxed) so that a pending event is cheap in the kernel's slab.

use engine::Lane;

/// The lanes of one co-simulation instant, lower first.
pub mod lanes {
    use engine::Lane;

    /// Plant integration step that brings every airship to t: sensors must see x(t).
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

/// Every event of an idcfd simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum Ev {
    /// PHOLD: one hold event for a logical process.
    Phold,
}

impl engine::Event for Ev {
    fn lane(&self) -> Lane {
        match self {
            Ev::Phold => lanes::BENCH,
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Ev::Phold => "Phold",
        }
    }

    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Ev::Phold => out.push(0),
        }
    }
}
