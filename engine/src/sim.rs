//! `SimInit` (declare, install, init), `Simulation` (run, step, stats) and `Context`.
//!
//! Invariants: `now` never decreases; every pending event sits in the queue exactly once and in
//! the slab until it is popped; a slab slot is reused only after its queue entry was popped, so
//! an `EventKey` (slot, seq) can never cancel a later event; all errors of a handler surface from
//! `run_until` right after that handler returns.

use std::any::Any;
use std::collections::BTreeMap;
use std::fmt;

use crate::fingerprint::{Fingerprint, encode_header};
use crate::queue::RadixQueue;
use crate::rng::{Stream, stream_id};
use crate::time::{SimDuration, SimTime};
use crate::{Event, EventKey, Lane, ModelId};

/// Default cap on events delivered at one instant: a zero-delay loop becomes an error.
pub const INSTANT_EVENTS_MAX_DEFAULT: u64 = 1_000_000;

/// Default cap on pending events (the slab's `u32` slot index bounds it anyway).
pub const PENDING_EVENTS_MAX_DEFAULT: usize = 1 << 30;

/// Sequence numbers must leave the top byte of the order key to the lane.
const SEQ_MAX: u64 = (1 << 56) - 1;

/// A simulation component: it owns its state and reacts to events addressed to it.
///
/// `init` runs once, in id order, at the start time; `handle` runs for each event delivered to
/// the model. Both reach time, the queue and randomness only through the [`Context`].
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
    /// Global insertion number: FIFO among equal `(time, lane)`.
    pub seq: u64,
    /// Receiving model.
    pub to: ModelId,
    /// The event itself.
    pub event: &'a E,
    /// The canonical record that was hashed into the fingerprint.
    pub record: &'a [u8],
    /// The fingerprint after this event.
    pub fingerprint: Fingerprint,
    /// Index of this event among all delivered events of the run, from 0.
    pub index: u64,
}

/// Sees every delivered event, in delivery order, before its handler runs.
pub trait Recorder<E: Event> {
    /// Called once per delivered event.
    fn record(&mut self, delivery: &Delivery<'_, E>);
}

/// A recorder that keeps nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoRecorder;

impl<E: Event> Recorder<E> for NoRecorder {
    #[inline]
    fn record(&mut self, _delivery: &Delivery<'_, E>) {}
}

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

/// Counters of a simulation so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct RunStats {
    /// Current simulation time.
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

struct Slot<E> {
    /// `(lane << 56) | seq`.
    order: u64,
    to: ModelId,
    event: Option<E>,
}

/// The kernel state a handler may touch through its `Context`.
struct Core<E: Event> {
    now: SimTime,
    /// Lane of the event being handled; `None` during `init` and between run calls.
    current_lane: Option<Lane>,
    queue: RadixQueue,
    slab: Vec<Slot<E>>,
    free: Vec<u32>,
    next_seq: u64,
    streams: Vec<Stream>,
    seed: u64,
    stop: bool,
    error: Option<SchedError>,
    abort: Option<String>,
    stats: RunStats,
    pending_max: usize,
    /// Test switch: among equal (time, lane), the last scheduled first.
    reverse_ties: bool,
}

impl<E: Event> Core<E> {
    /// The sequence number kept in an order key.
    fn seq_of(&self, order: u64) -> u64 {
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
    fn pop_due(&mut self, limit: SimTime) -> Option<(SimTime, u64, ModelId, E)> {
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

impl<E: Event> Context<'_, E> {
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
    /// delivered (that would be the past: [`SchedError::PastLane`]).
    #[inline]
    pub fn send(&mut self, to: ModelId, event: E) -> EventKey {
        let now = self.core.now;
        let result = self.core.schedule(now, to, event);
        self.record(result)
    }

    /// Delivers `event` to `to` after `delay`.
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

    /// Delivers `event` to `to` at `at`. A time before `now` is an error; the run also aborts
    /// with it once this handler returns, so an ignored error cannot hide.
    pub fn schedule_at(&mut self, at: SimTime, to: ModelId, event: E) -> Result<EventKey, SchedError> {
        let result = self.core.schedule(at, to, event);
        if let Err(e) = &result {
            self.core.error.get_or_insert_with(|| e.clone());
        }
        result
    }

    /// Cancels a pending event. Returns whether it was still pending.
    pub fn cancel(&mut self, key: EventKey) -> bool {
        self.core.cancel(key)
    }

    /// Ends the current run call after this handler returns.
    pub fn stop(&mut self) {
        self.core.stop = true;
    }

    /// Ends the run with an error once this handler returns (non-finite state and the like).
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

/// Assembles a simulation: declare every model's id first, then install the models (which may
/// hold each other's ids), then `init`.
pub struct SimInit<E: Event> {
    seed: u64,
    names: Vec<String>,
    by_name: BTreeMap<String, ModelId>,
    by_stream: BTreeMap<u64, ModelId>,
    models: Vec<Option<Box<dyn Model<E>>>>,
    instant_events_max: u64,
    pending_max: usize,
    reverse_ties: bool,
}

impl<E: Event> fmt::Debug for SimInit<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SimInit").field("seed", &self.seed).field("names", &self.names).finish()
    }
}

impl<E: Event> SimInit<E> {
    /// An empty simulation under the master seed `seed`.
    pub fn new(seed: u64) -> SimInit<E> {
        SimInit {
            seed,
            names: Vec::new(),
            by_name: BTreeMap::new(),
            by_stream: BTreeMap::new(),
            models: Vec::new(),
            instant_events_max: INSTANT_EVENTS_MAX_DEFAULT,
            pending_max: PENDING_EVENTS_MAX_DEFAULT,
            reverse_ties: false,
        }
    }

    /// Sets the cap on events delivered at one instant.
    /// A test switch, never for results: among events of equal (time, lane), deliver the last
    /// scheduled first instead of FIFO. The run is then a different (still deterministic) run
    /// with a different fingerprint: the determinism suite uses it to show that its
    /// fingerprint comparison can fail.
    pub fn reverse_same_instant_order(mut self) -> Self {
        self.reverse_ties = true;
        self
    }

    pub fn instant_events_max(mut self, cap: u64) -> Self {
        self.instant_events_max = cap;
        self
    }

    /// Sets the cap on pending events.
    pub fn pending_max(mut self, cap: usize) -> Self {
        self.pending_max = cap;
        self
    }

    /// Reserves the next id for a model with a stable, unique name; the name also selects the
    /// model's random stream.
    pub fn declare(&mut self, name: impl Into<String>) -> Result<ModelId, InitError> {
        let name = name.into();
        if self.by_name.contains_key(&name) {
            return Err(InitError::DuplicateName(name));
        }
        let sid = stream_id(&name);
        if let Some(other) = self.by_stream.get(&sid) {
            return Err(InitError::StreamCollision { a: self.names[other.index()].clone(), b: name });
        }
        let id = ModelId(u32::try_from(self.names.len()).expect("more than u32::MAX models"));
        self.by_name.insert(name.clone(), id);
        self.by_stream.insert(sid, id);
        self.names.push(name);
        self.models.push(None);
        Ok(id)
    }

    /// The id declared under `name`.
    pub fn id_of(&self, name: &str) -> Option<ModelId> {
        self.by_name.get(name).copied()
    }

    /// Installs the model for a declared id.
    pub fn install(&mut self, id: ModelId, model: impl Model<E>) -> Result<(), InitError> {
        let slot = self.models.get_mut(id.index()).ok_or(InitError::UnknownId(id))?;
        if slot.is_some() {
            return Err(InitError::AlreadyInstalled(self.names[id.index()].clone()));
        }
        *slot = Some(Box::new(model));
        Ok(())
    }

    /// Runs every model's `init` at `t0`, in id order, and returns the simulation.
    pub fn init(self, t0: SimTime) -> Result<Simulation<E>, InitError> {
        let mut models = Vec::with_capacity(self.models.len());
        for (i, m) in self.models.into_iter().enumerate() {
            models.push(m.ok_or_else(|| InitError::NotInstalled(self.names[i].clone()))?);
        }
        let streams = self.names.iter().map(|n| Stream::new(self.seed, n)).collect();
        let core = Core {
            now: t0,
            current_lane: None,
            queue: RadixQueue::new(t0.as_ns()),
            slab: Vec::new(),
            free: Vec::new(),
            next_seq: 0,
            streams,
            seed: self.seed,
            stop: false,
            error: None,
            abort: None,
            stats: RunStats { now: t0, ..RunStats::default() },
            pending_max: self.pending_max,
            reverse_ties: self.reverse_ties,
        };
        let mut sim = Simulation {
            core,
            models,
            names: self.names,
            fingerprint: Fingerprint::initial(),
            record: Vec::with_capacity(256),
            instant_events_max: self.instant_events_max,
            instant_events: 0,
        };
        for i in 0..sim.models.len() {
            let me = ModelId(i as u32);
            let mut cx = Context { core: &mut sim.core, me };
            sim.models[i].init(&mut cx);
            sim.take_handler_error(me).map_err(InitError::Run)?;
        }
        Ok(sim)
    }
}

/// A running simulation.
pub struct Simulation<E: Event> {
    core: Core<E>,
    models: Vec<Box<dyn Model<E>>>,
    names: Vec<String>,
    fingerprint: Fingerprint,
    record: Vec<u8>,
    instant_events_max: u64,
    instant_events: u64,
}

impl<E: Event> fmt::Debug for Simulation<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Simulation")
            .field("stats", &self.core.stats)
            .field("fingerprint", &self.fingerprint)
            .finish()
    }
}

impl<E: Event> Simulation<E> {
    /// Delivers every event due at or before `end`, then sets `now = end` (unless a model
    /// stopped the run first).
    pub fn run_until(&mut self, end: SimTime, rec: &mut dyn Recorder<E>) -> Result<RunStats, RunError> {
        self.run(end, u64::MAX, rec)
    }

    /// Delivers at most `events_max` events due at or before `end`. `now` moves to `end` only if
    /// the queue has nothing left before it.
    pub fn run(
        &mut self,
        end: SimTime,
        events_max: u64,
        rec: &mut dyn Recorder<E>,
    ) -> Result<RunStats, RunError> {
        self.core.stats.stopped = false;
        let mut delivered = 0u64;
        while delivered < events_max {
            let Some((at, order, to, event)) = self.core.pop_due(end) else {
                if end != SimTime::MAX && end > self.core.now {
                    self.core.now = end;
                }
                break;
            };
            delivered += 1;
            if at > self.core.now {
                self.core.now = at;
                self.instant_events = 0;
            }
            self.instant_events += 1;
            if self.instant_events > self.instant_events_max {
                return Err(RunError::InstantCap {
                    at,
                    cap: self.instant_events_max,
                    last_event: format!("{event:?}"),
                    last_model: self.names[to.index()].clone(),
                });
            }
            let lane = Lane((order >> 56) as u8);
            let seq = self.core.seq_of(order);
            self.record.clear();
            encode_header(&mut self.record, at.as_ns(), lane.0, seq, to.0);
            event.encode(&mut self.record);
            self.fingerprint = self.fingerprint.chain(&self.record);
            rec.record(&Delivery {
                at,
                lane,
                seq,
                to,
                event: &event,
                record: &self.record,
                fingerprint: self.fingerprint,
                index: self.core.stats.delivered,
            });
            self.core.stats.delivered += 1;
            self.core.current_lane = Some(lane);
            let mut cx = Context { core: &mut self.core, me: to };
            self.models[to.index()].handle(event, &mut cx);
            self.core.current_lane = None;
            self.take_handler_error(to)?;
            if self.core.stop {
                self.core.stop = false;
                self.core.stats.stopped = true;
                break;
            }
        }
        Ok(self.stats())
    }

    /// Delivers the next event, whenever it is due. Returns false when the queue is empty.
    pub fn step(&mut self, rec: &mut dyn Recorder<E>) -> Result<bool, RunError> {
        let before = self.core.stats.delivered;
        self.run(SimTime::MAX, 1, rec)?;
        Ok(self.core.stats.delivered > before)
    }

    fn take_handler_error(&mut self, by: ModelId) -> Result<(), RunError> {
        let model = || self.names[by.index()].clone();
        if let Some(error) = self.core.error.take() {
            return Err(RunError::Sched { model: model(), at: self.core.now, error });
        }
        if let Some(reason) = self.core.abort.take() {
            return Err(RunError::Aborted { model: model(), at: self.core.now, reason });
        }
        Ok(())
    }

    /// The current time.
    pub fn now(&self) -> SimTime {
        self.core.now
    }

    /// Counters so far.
    pub fn stats(&self) -> RunStats {
        RunStats { now: self.core.now, ..self.core.stats }
    }

    /// The fingerprint of everything delivered so far.
    pub fn fingerprint(&self) -> Fingerprint {
        self.fingerprint
    }

    /// The master seed.
    pub fn seed(&self) -> u64 {
        self.core.seed
    }

    /// The declared name of a model.
    pub fn name(&self, id: ModelId) -> Option<&str> {
        self.names.get(id.index()).map(String::as_str)
    }

    /// The model with this id, if it is a `T`.
    pub fn model<T: Model<E>>(&self, id: ModelId) -> Option<&T> {
        let m: &dyn Any = self.models.get(id.index())?.as_ref();
        m.downcast_ref::<T>()
    }

    /// The model with this id, mutably, if it is a `T`.
    pub fn model_mut<T: Model<E>>(&mut self, id: ModelId) -> Option<&mut T> {
        let m: &mut dyn Any = self.models.get_mut(id.index())?.as_mut();
        m.downcast_mut::<T>()
    }

    /// Bytes held by the queue structure itself (payloads live out of line in the slab).
    pub fn queue_bytes(&self) -> usize {
        self.core.queue.capacity_bytes()
    }

    /// Bytes held by the out-of-line slab of pending payloads (and its free list).
    pub fn slab_bytes(&self) -> usize {
        self.core.slab.capacity() * size_of::<Slot<E>>() + self.core.free.capacity() * 4
    }

    /// Queue entries, cancelled ones included.
    pub fn queue_entries(&self) -> usize {
        self.core.queue.len()
    }
}
