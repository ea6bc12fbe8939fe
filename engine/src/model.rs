//! What the kernel drives and what watches it: the `Model` trait, and the `Recorder` that sees
//! every delivered event as a `Delivery`.

use std::any::Any;

use crate::context::Context;
use crate::fingerprint::Fingerprint;
use crate::time::SimTime;
use crate::{Event, Lane, ModelId};

/// A simulation component: it owns its state and reacts to events addressed to it.
///
/// `init` runs once, in id order, at the start time; `handle` runs for each event delivered to
/// the model. Both reach time, the queue and randomness only through the [`Context`]. The
/// `Any` bound lets [`Simulation::model`](crate::Simulation::model) hand a model back as its
/// concrete type.
pub trait Model<E: Event>: Any {
    /// Called once before the first event, at the start time, in model-id order.
    fn init(&mut self, _cx: &mut Context<'_, E>) {}
    /// Called for every event delivered to this model, in kernel order.
    fn handle(&mut self, event: E, cx: &mut Context<'_, E>);
}

/// Everything the kernel knows about one delivered event, handed to a [`Recorder`].
#[derive(Debug)]
pub struct Delivery<'a, E> {
    /// Delivery time (the new `now`).
    pub at: SimTime,
    /// Same-instant lane.
    pub lane: Lane,
    /// The global sequence number of its scheduling call: FIFO among equal `(time, lane)`.
    pub seq: u64,
    /// Receiving model.
    pub to: ModelId,
    /// The event itself.
    pub event: &'a E,
    /// The canonical record that was hashed into the fingerprint: the header, then the
    /// event's [`Event::encode`] bytes (layout on [`Fingerprint`]).
    pub record: &'a [u8],
    /// The fingerprint after this event.
    pub fingerprint: Fingerprint,
    /// Index of this event among all delivered events of the run, from 0.
    pub index: u64,
}

/// Sees every delivered event, in delivery order, before its handler runs.
pub trait Recorder<E: Event> {
    /// Called once per delivered event, before its handler runs. `delivery` borrows the
    /// kernel's buffers: a recorder copies what it keeps.
    fn record(&mut self, delivery: &Delivery<'_, E>);
}

/// A recorder that keeps nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoRecorder;

impl<E: Event> Recorder<E> for NoRecorder {
    #[inline]
    fn record(&mut self, _delivery: &Delivery<'_, E>) {}
}
