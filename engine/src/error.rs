//! The kernel's errors: why an event could not be scheduled, why a run stopped, and why a
//! simulation could not be assembled.
//!
//! Each error carries what it concerns (the event as its `Debug` text, the model, the simulation
//! time), so its message can be read without a trace.

use std::fmt;

use crate::time::{SimDuration, SimTime};
use crate::{Lane, ModelId};

/// Why an event could not be scheduled.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SchedError {
    /// The requested time is earlier than `now`.
    Past {
        /// The event, as its `Debug` text.
        event: String,
        /// The model it was addressed to.
        to: ModelId,
        /// The simulation time of the scheduling call.
        now: SimTime,
        /// The requested delivery time.
        at: SimTime,
    },
    /// The requested time is `now` but the event's lane was already passed at this instant:
    /// it would be delivered after events that must follow it.
    PastLane {
        /// The event, as its `Debug` text.
        event: String,
        /// The model it was addressed to.
        to: ModelId,
        /// The simulation time of the scheduling call, which is also the requested time.
        now: SimTime,
        /// The event's lane.
        lane: Lane,
        /// The lane being delivered at `now`, higher than `lane`.
        current: Lane,
    },
    /// `now + delay` does not fit in `u64` nanoseconds.
    Overflow {
        /// The event, as its `Debug` text.
        event: String,
        /// The model it was addressed to.
        to: ModelId,
        /// The simulation time of the scheduling call.
        now: SimTime,
        /// The requested delay after `now`.
        delay: SimDuration,
    },
    /// No model has this id.
    UnknownTarget {
        /// The event, as its `Debug` text.
        event: String,
        /// The id that no model was declared under.
        to: ModelId,
    },
    /// The pending-event cap was reached.
    QueueFull {
        /// The event, as its `Debug` text.
        event: String,
        /// The cap on pending events ([`SimInit::pending_max`](crate::SimInit::pending_max)).
        pending_max: usize,
    },
}

impl fmt::Display for SchedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SchedError::Past { event, to, now, at } => {
                write!(f, "event {event} for model {to} scheduled into the past: requested {at}, now {now}")
            }
            SchedError::PastLane { event, to, now, lane, current } => write!(
                f,
                "event {event} for model {to} scheduled into the past: lane {} at {now}, \
                 but lane {} of this instant is being delivered",
                lane.0, current.0
            ),
            SchedError::Overflow { event, to, now, delay } => {
                write!(f, "event {event} for model {to}: {now} + {delay} overflows the time range")
            }
            SchedError::UnknownTarget { event, to } => {
                write!(f, "event {event} sent to unknown model {to}")
            }
            SchedError::QueueFull { event, pending_max } => {
                write!(f, "event {event}: the queue is full ({pending_max} pending events)")
            }
        }
    }
}

impl std::error::Error for SchedError {}

/// Why a run stopped with an error. The simulation state stays inspectable.
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    /// A handler (or an `init`) tried to schedule an event that cannot be scheduled. Only the
    /// first such error of the call is kept.
    Sched {
        /// The declared name of the model whose handler (or `init`) scheduled it.
        model: String,
        /// The simulation time of that call.
        at: SimTime,
        /// Why the event could not be scheduled.
        error: SchedError,
    },
    /// More than `cap` events were due at one instant: a zero-delay loop. The event that would
    /// have exceeded the cap was taken from the queue and not delivered.
    InstantCap {
        /// The instant.
        at: SimTime,
        /// The cap on events delivered at one instant
        /// ([`SimInit::instant_events_max`](crate::SimInit::instant_events_max)).
        cap: u64,
        /// The event that would have exceeded the cap, as its `Debug` text.
        last_event: String,
        /// The declared name of the model it was addressed to.
        last_model: String,
    },
    /// A model gave up ([`Context::abort`](crate::Context::abort)): non-finite state, a
    /// broken physical invariant.
    Aborted {
        /// The declared name of the model that gave up.
        model: String,
        /// The simulation time it gave up at.
        at: SimTime,
        /// The reason it gave.
        reason: String,
    },
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Sched { model, at, error } => write!(f, "at {at}, model `{model}`: {error}"),
            RunError::InstantCap { at, cap, last_event, last_model } => write!(
                f,
                "more than {cap} events at {at} (zero-delay loop?); last: {last_event} to `{last_model}`"
            ),
            RunError::Aborted { model, at, reason } => {
                write!(f, "run aborted at {at} by model `{model}`: {reason}")
            }
        }
    }
}

impl std::error::Error for RunError {}

/// Why a simulation could not be assembled.
#[derive(Clone, Debug, PartialEq)]
pub enum InitError {
    /// A model declared under a name already taken (the name).
    DuplicateName(String),
    /// Two names hash to one stream number (practically impossible; checked anyway).
    StreamCollision {
        /// The name declared first.
        a: String,
        /// The name being declared.
        b: String,
    },
    /// `install` got an id that `declare` did not hand out (the id).
    UnknownId(ModelId),
    /// `install` got an id twice (the declared name of its model).
    AlreadyInstalled(String),
    /// A declared model was never installed (its declared name).
    NotInstalled(String),
    /// A model's `init` failed (how).
    Run(RunError),
}

impl fmt::Display for InitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InitError::DuplicateName(n) => write!(f, "model name `{n}` declared twice"),
            InitError::StreamCollision { a, b } => {
                write!(f, "models `{a}` and `{b}` hash to the same random stream")
            }
            InitError::UnknownId(id) => write!(f, "model id {id} was never declared"),
            InitError::AlreadyInstalled(n) => write!(f, "model `{n}` installed twice"),
            InitError::NotInstalled(n) => write!(f, "model `{n}` declared but never installed"),
            InitError::Run(e) => write!(f, "during init: {e}"),
        }
    }
}

impl std::error::Error for InitError {}
