//! `engine`: a deterministic discrete-event kernel.
//!
//! It knows nothing of airships. Its main types: [`SimTime`]/[`SimDuration`] (integer
//! nanoseconds), [`Model`] (a component that handles events of one closed enum `E: Event`),
//! [`Context`] (a handler's only door to time, the queue and randomness), [`SimInit`]
//! (declare ids, install models, init) and [`Simulation`] (run, step, stats, fingerprint),
//! [`Stream`] (per-model random numbers with samplers on `libm`), [`Recorder`] (sees every
//! delivered event) and [`Fingerprint`] (a hash chain over the delivered events).
//!
//! # Using it, in three steps
//!
//! 1. Define one event enum and implement [`Event`] for it: a lane per variant, a name, and a
//!    canonical byte encoding. Write each component as a [`Model`].
//! 2. Wire a bench: [`SimInit::declare`] every model's name to get its [`ModelId`], construct the
//!    models with the ids they talk to, [`SimInit::install`] them, and [`SimInit::init`].
//! 3. Run it: [`Simulation::run_until`] with a [`Recorder`] (or [`NoRecorder`]), then read the
//!    [`RunStats`], the [`Fingerprint`] and the models' state ([`Simulation::model`]).
//!
//! # The ordering contract
//!
//! Events are delivered in increasing `(time, lane, seq)`, where `lane` is fixed by the event's
//! variant ([`Event::lane`]) and `seq` is a global counter of scheduling calls. Hence:
//! - an event is never delivered before its time, and time never goes back;
//! - at one instant, every event of a lower lane is delivered before any event of a higher lane.
//!   The present is `(time, lane)`: a handler may send at the current instant into its own lane
//!   or a higher one, and sending into a lower one is scheduling into the past
//!   ([`SchedError::PastLane`]). So the delivered keys never decrease, and a lane's guarantee
//!   ("sensors see the state after every dynamics step of t") cannot be broken from a later lane;
//! - among events with equal time and lane, the one scheduled first is delivered first (FIFO):
//!   if model A sends M1 then M2 to B for the same instant and lane, B handles M1 first, and if A
//!   schedules M1 before C schedules M2 (in kernel order), M1 comes first;
//! - the heap or bucket structure never breaks a tie: the key is total.
//!
//! `init` runs for every model in id order at the start time, before any event.
//!
//! # Determinism
//!
//! A run is a function of the models, the master seed and nothing else: no clock, no OS entropy,
//! no hash-map iteration. Each model draws only from its own [`Stream`], keyed by the seed and
//! the model's declared name, so adding a model never shifts another's draws. The hash chain
//! that certifies this bit for bit is documented on [`Fingerprint`].
//!
//! # Limits
//!
//! Scheduling into the past (an earlier time, or an earlier lane at the current time), to an
//! unknown target, beyond the time range or beyond the cap on pending events
//! ([`PENDING_EVENTS_MAX_DEFAULT`], configurable) is a [`SchedError`] that names the event, its
//! target and, where they matter, `now` and the requested time; it ends the run once the handler
//! returns. More than [`INSTANT_EVENTS_MAX_DEFAULT`] events at one instant (configurable) end it
//! with [`RunError::InstantCap`] rather than hang.

#![warn(missing_docs)]

mod context;
mod error;
mod fingerprint;
mod model;
mod queue;
mod rng;
mod sim;
mod time;

use std::fmt;

pub use context::{Context, RunStats};
pub use error::{InitError, RunError, SchedError};
pub use fingerprint::Fingerprint;
pub use model::{Delivery, Model, NoRecorder, Recorder};
pub use rng::{Stream, stream_id};
pub use sim::{INSTANT_EVENTS_MAX_DEFAULT, PENDING_EVENTS_MAX_DEFAULT, SimInit, Simulation};
pub use time::{NS_PER_S, SimDuration, SimTime, TimeError};

/// A model's id, handed out by [`SimInit::declare`] in declaration order, never reused.
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct ModelId(pub u32);

impl ModelId {
    /// The id as an index into per-model vectors.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Display for ModelId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// Same-instant priority: lower lanes are delivered first (see the ordering contract).
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Lane(pub u8);

/// A handle to cancel a pending event, returned by the scheduling calls of [`Context`].
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug)]
pub struct EventKey {
    slot: u32,
    seq: u64,
}

impl EventKey {
    /// A key that matches no event (returned when scheduling failed).
    pub const INVALID: EventKey = EventKey { slot: u32::MAX, seq: u64::MAX };

    /// The global sequence number the event was scheduled with.
    pub fn seq(self) -> u64 {
        self.seq
    }
}

/// The closed event type of a simulation.
pub trait Event: fmt::Debug + 'static {
    /// The lane of this event's variant; fixed per variant.
    fn lane(&self) -> Lane;
    /// A stable name of the variant, for diagnostics and traces.
    fn kind(&self) -> &'static str;
    /// Appends the canonical bytes of this event: a variant tag, then the payload in a fixed
    /// order, integers little-endian and floats as `to_bits()`. Must be a pure function of the
    /// value: it feeds the [`Fingerprint`].
    fn encode(&self, out: &mut Vec<u8>);
}
