//! The kernel core a handler touches (time, the pending events, the random streams, the
//! counters) and `Context`, a handler's only door to it.
//!
//! Invariants: every pending event sits in the queue exactly once and in the slab until it is
//! popped; a slab slot is reused only after its queue entry was popped, so an `EventKey`
//! (slot, seq) can never cancel a later event; a scheduling error of a handler is kept in the
//! core (the first one wins) until the kernel takes it when the handler returns.

use std::fmt;

use crate::error::SchedError;
use crate::queue::RadixQueue;
use crate::rng::Stream;
use crate::time::{SimDuration, SimTime};
use crate::{Event, EventKey, Lane, ModelId};

/// Sequence numbers must leave the top byte of the order key to the lane.
const SEQ_MAX: u64 = (1 << 56) - 1;

/// Counters of a simulation so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct RunStats {
    /// The simulation time when the counters were read.
    pub now: SimTime,
    /// Events delivered to handlers (cancelled ones are not counted).
    pub delivered: u64,
    /// Events scheduled, including those later cancelled.
    pub scheduled: u64,
    /// Events cancelled before delivery.
    pub cancelled: u64,
    /// Live (not cancelled) events pending now.
    pub pending: usize,
    /// The largest `pending` seen.
    pub pending_peak: usize,
    /// Whether the last run call ended because a model called [`Context::stop`].
    pub stopped: bool,
}

/// The out-of-line part of one queue entry.
struct Slot<E> {
    /// `(lane << 56) | seq`, with `seq` mirrored under the reverse-ties test switch.
    order: u64,
    /// The receiving model.
    to: ModelId,
    /// The payload; `None` once delivered or cancelled.
    event: Option<E>,
}

/// The kernel state a handler may touch through its `Context`.
pub(crate) struct Core<E: Event> {
    /// The current simulation time.
    pub(crate) now: SimTime,
    /// Lane of the event being handled; `None` during `init` and between run calls.
    pub(crate) current_lane: Option<Lane>,
    /// The pending entries: time and slab slot.
    pub(crate) queue: RadixQueue,
    /// The rest of each entry, indexed by slot.
    slab: Vec<Slot<E>>,
    /// Slots whose entry was popped, free for reuse.
    free: Vec<u32>,
    /// The sequence number of the next scheduling call.
    next_seq: u64,
    /// One random stream per model, by id.
    streams: Vec<Stream>,
    /// The master seed.
    pub(crate) seed: u64,
    /// A handler called [`Context::stop`].
    pub(crate) stop: bool,
    /// The first scheduling error of the current call.
    pub(crate) error: Option<SchedError>,
    /// The first abort reason of the current call.
    pub(crate) abort: Option<String>,
    /// The counters (their `now` is filled in when read).
    pub(crate) stats: RunStats,
    /// The cap on live pending events.
    pending_max: usize,
    /// Test switch: among equal (time, lane), the last scheduled first.
    reverse_ties: bool,
}

impl<E: Event> Core<E> {
    /// An empty core at `t0`: one stream per model, in id order.
    pub(crate) fn new(
        t0: SimTime,
        streams: Vec<Stream>,
        seed: u64,
        pending_max: usize,
        reverse_ties: bool,
    ) -> Core<E> {
        Core {
            now: t0,
            current_lane: None,
            queue: RadixQueue::new(t0.as_ns()),
            slab: Vec::new(),
            free: Vec::new(),
            next_seq: 0,
            streams,
            seed,
            stop: false,
            error: None,
            abort: None,
            stats: RunStats { now: t0, ..RunStats::default() },
            pending_max,
            reverse_ties,
        }
    }

    /// Bytes held by the slab of pending payloads and its free list.
    pub(crate) fn slab_bytes(&self) -> usize {
        self.slab.capacity() * size_of::<Slot<E>>() + self.free.capacity() * 4
    }

    /// The sequence number kept in an order key.
    pub(crate) fn seq_of(&self, order: u64) -> u64 {
        if self.reverse_ties { SEQ_MAX - (order & SEQ_MAX) } else { order & SEQ_MAX }
    }

    fn schedule(&mut self, at: SimTime, to: ModelId, event: E) -> Result<EventKey, SchedError> {
        if at < self.now {
            return Err(SchedError::Past { event: format!("{event:?}"), to, now: self.now, at });
        }
        let lane = event.lane();
        if let Some(current) = self.current_lane
            && at == self.now
            && lane < current
        {
            return Err(SchedError::PastLane { event: format!("{event:?}"), to, now: at, lane, current });
        }
        if to.index() >= self.streams.len() {
            return Err(SchedError::UnknownTarget { event: format!("{event:?}"), to });
        }
        if self.stats.pending >= self.pending_max || self.slab.len() > u32::MAX as usize {
            return Err(SchedError::QueueFull { event: format!("{event:?}"), pending_max: self.pending_max });
        }
        let seq = self.next_seq;
        assert!(seq <= SEQ_MAX, "sequence numbers exhausted");
        self.next_seq += 1;
        let key_seq = if self.reverse_ties { SEQ_MAX - seq } else { seq };
        let order = (u64::from(lane.0) << 56) | key_seq;
        let slot = Slot { order, to, event: Some(event) };
        let index = match self.free.pop() {
            Some(i) => {
                self.slab[i as usize] = slot;
                i
            }
            None => {
                self.slab.push(slot);
                (self.slab.len() - 1) as u32
            }
        };
        self.queue.push(at.as_ns(), order, index);
        self.stats.scheduled += 1;
        self.stats.pending += 1;
        self.stats.pending_peak = self.stats.pending_peak.max(self.stats.pending);
        Ok(EventKey { slot: index, seq })
    }

    fn cancel(&mut self, key: EventKey) -> bool {
        let reverse = self.reverse_ties;
        let seq_of = |order: u64| if reverse { SEQ_MAX - (order & SEQ_MAX) } else { order & SEQ_MAX };
        match self.slab.get_mut(key.slot as usize) {
            Some(slot) if seq_of(slot.order) == key.seq && slot.event.is_some() => {
                slot.event = None;
                self.stats.pending -= 1;
                self.stats.cancelled += 1;
                true
            }
            Some(_) | None => false,
        }
    }

    /// Pops the next live event due at or before `limit`, skipping cancelled ones.
    #[inline]
    pub(crate) fn pop_due(&mut self, limit: SimTime) -> Option<(SimTime, u64, ModelId, E)> {
        loop {
            let slab = &self.slab;
            let (time_ns, index) = self.queue.pop_due(limit.as_ns(), |s| slab[s as usize].order)?;
            let slot = &mut self.slab[index as usize];
            let taken = slot.event.take();
            let (order, to) = (slot.order, slot.to);
            self.free.push(index);
            if let Some(event) = taken {
                self.stats.pending -= 1;
                return Some((SimTime::from_ns(time_ns), order, to, event));
            }
        }
    }
}

/// A handler's only door to time, the queue and randomness.
pub struct Context<'a, E: Event> {
    core: &'a mut Core<E>,
    me: ModelId,
}

impl<E: Event> fmt::Debug for Context<'_, E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Context").field("now", &self.core.now).field("me", &self.me).finish()
    }
}

impl<'a, E: Event> Context<'a, E> {
    /// The door of model `me` to `core`, for one `init` or `handle` call.
    pub(crate) fn new(core: &'a mut Core<E>, me: ModelId) -> Context<'a, E> {
        Context { core, me }
    }

    /// The current simulation time.
    #[inline]
    pub fn now(&self) -> SimTime {
        self.core.now
    }

    /// The id of the model being called.
    #[inline]
    pub fn me(&self) -> ModelId {
        self.me
    }

    /// The master seed of the run (to derive extra named streams with [`Stream::new`]).
    pub fn seed(&self) -> u64 {
        self.core.seed
    }

    /// Delivers `event` to `to` at the current instant, after every event already pending for
    /// this instant in the same or a lower lane. Its lane must not be lower than the lane being
    /// delivered (that would be the past: [`SchedError::PastLane`]). Returns the key that
    /// cancels it, or [`EventKey::INVALID`] if it cannot be scheduled; the run then ends with
    /// that error once this handler returns.
    #[inline]
    pub fn send(&mut self, to: ModelId, event: E) -> EventKey {
        let now = self.core.now;
        let result = self.core.schedule(now, to, event);
        self.record(result)
    }

    /// Delivers `event` to `to` after `delay`. Returns the key that cancels it, or
    /// [`EventKey::INVALID`] if it cannot be scheduled; the run then ends with that error once
    /// this handler returns.
    #[inline]
    pub fn schedule_in(&mut self, delay: SimDuration, to: ModelId, event: E) -> EventKey {
        let now = self.core.now;
        match now.checked_add(delay) {
            Some(at) => {
                let result = self.core.schedule(at, to, event);
                self.record(result)
            }
            None => self.record(Err(SchedError::Overflow { event: format!("{event:?}"), to, now, delay })),
        }
    }

    /// Delivers `event` to `to` at `at`. Returns the key that cancels it, or why it cannot be
    /// scheduled (a time before `now`, a lane already passed, an unknown target, a full queue);
    /// the run also ends with that error once this handler returns, so an ignored error cannot
    /// hide.
    pub fn schedule_at(&mut self, at: SimTime, to: ModelId, event: E) -> Result<EventKey, SchedError> {
        let result = self.core.schedule(at, to, event);
        if let Err(e) = &result {
            self.core.error.get_or_insert_with(|| e.clone());
        }
        result
    }

    /// Cancels a pending event. Returns `true` if it was still pending, `false` if it was
    /// already delivered or cancelled (or the key is [`EventKey::INVALID`]).
    pub fn cancel(&mut self, key: EventKey) -> bool {
        self.core.cancel(key)
    }

    /// Ends the current run call after this handler returns.
    pub fn stop(&mut self) {
        self.core.stop = true;
    }

    /// Ends the run with [`RunError::Aborted`](crate::RunError::Aborted) once this handler
    /// returns (non-finite state and the like). The first reason given in a call is kept.
    pub fn abort(&mut self, reason: impl Into<String>) {
        self.core.abort.get_or_insert_with(|| reason.into());
    }

    /// This model's own random stream.
    #[inline]
    pub fn rng(&mut self) -> &mut Stream {
        &mut self.core.streams[self.me.index()]
    }

    fn record(&mut self, result: Result<EventKey, SchedError>) -> EventKey {
        match result {
            Ok(k) => k,
            Err(e) => {
                self.core.error.get_or_insert(e);
                EventKey::INVALID
            }
        }
    }
}
