//! The kernel's errors: why an event could not be scheduled, why a run stopped, and why a
//! simulation could not be assembled.
//!
//! Each error names the event (its `Debug` text), the model and the simulation time it concerns,
//! so its message can be read without a trace.

use std::fmt;

use crate::time::{SimDuration, SimTime};
use crate::{Lane, ModelId};

/// Why an event could not be scheduled.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SchedError {
    /// The requested time is earlier than `now`.
    Past { event: String, to: ModelId, now: SimTime, at: SimTime },
    /// The requested time is `now` but the event's lane was already passed at this instant:
    /// it would be delivered after events that must follow it.
    PastLane { event: String, to: ModelId, now: SimTime, lane: Lane, current: Lane },
    /// `now + delay` does not fit in `u64` nanoseconds.
    Overflow { event: String, to: ModelId, now: SimTime, delay: SimDuration },
    /// No model has this id.
    UnknownTarget { event: String, to: ModelId },
    /// The pending-event cap was reached.
    QueueFull { event: String, pending_max: usize },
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
    /// A handler (or an `init`) tried to schedule an event that cannot be scheduled.
    Sched { model: String, at: SimTime, error: SchedError },
    /// More than `cap` events were delivered at one instant: a zero-delay loop.
    InstantCap { at: SimTime, cap: u64, last_event: String, last_model: String },
    /// A model gave up: non-finite state, a broken physical invariant.
    Aborted { model: String, at: SimTime, reason: String },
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
    /// Two models declared with one name.
    DuplicateName(String),
    /// Two names hash to one stream number (practically impossible; checked anyway).
    StreamCollision { a: String, b: String },
    /// `install` got an id that `declare` did not hand out.
    UnknownId(ModelId),
    /// `install` got an id twice.
    AlreadyInstalled(String),
    /// A declared model was never installed.
    NotInstalled(String),
    /// A model's `init` failed.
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
