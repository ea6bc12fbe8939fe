//! `SimInit` (declare, install, init) and `Simulation` (run, step, stats, fingerprint).
//!
//! Invariants: `now` never decreases; every delivered event is hashed into the fingerprint and
//! shown to the recorder before its handler runs; all errors of a handler surface from `run`
//! right after that handler returns.

use std::any::Any;
use std::collections::BTreeMap;
use std::fmt;

use crate::context::{Context, Core, RunStats};
use crate::error::{InitError, RunError};
use crate::fingerprint::{Fingerprint, encode_header};
use crate::model::{Delivery, Model, Recorder};
use crate::rng::{Stream, stream_id};
use crate::time::SimTime;
use crate::{Event, Lane, ModelId};

/// Default cap on events delivered at one instant: a zero-delay loop becomes an error.
pub const INSTANT_EVENTS_MAX_DEFAULT: u64 = 1_000_000;

/// Default cap on pending events (the slab's `u32` slot index bounds it anyway).
pub const PENDING_EVENTS_MAX_DEFAULT: usize = 1 << 30;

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

    /// A test switch, never for results: among events of equal (time, lane), deliver the last
    /// scheduled first instead of FIFO. The run is then a different (still deterministic) run
    /// with a different fingerprint: the determinism suite uses it to show that its
    /// fingerprint comparison can fail.
    pub fn reverse_same_instant_order(mut self) -> Self {
        self.reverse_ties = true;
        self
    }

    /// Sets the cap on events delivered at one instant (default
    /// [`INSTANT_EVENTS_MAX_DEFAULT`]); one more ends the run with [`RunError::InstantCap`].
    pub fn instant_events_max(mut self, cap: u64) -> Self {
        self.instant_events_max = cap;
        self
    }

    /// Sets the cap on pending events (default [`PENDING_EVENTS_MAX_DEFAULT`]); scheduling
    /// beyond it is [`SchedError::QueueFull`](crate::SchedError::QueueFull).
    pub fn pending_max(mut self, cap: usize) -> Self {
        self.pending_max = cap;
        self
    }

    /// Reserves the next id for a model with a stable, unique name; the name also selects the
    /// model's random stream. Returns the id, or [`InitError::DuplicateName`] for a name
    /// already declared and [`InitError::StreamCollision`] for a name whose stream number is
    /// taken.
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

    /// The id declared under `name`, or `None` if no model was declared under it.
    pub fn id_of(&self, name: &str) -> Option<ModelId> {
        self.by_name.get(name).copied()
    }

    /// Installs the model for a declared id. Fails with [`InitError::UnknownId`] for an id
    /// `declare` did not hand out and [`InitError::AlreadyInstalled`] for one installed before.
    pub fn install(&mut self, id: ModelId, model: impl Model<E>) -> Result<(), InitError> {
        let slot = self.models.get_mut(id.index()).ok_or(InitError::UnknownId(id))?;
        if slot.is_some() {
            return Err(InitError::AlreadyInstalled(self.names[id.index()].clone()));
        }
        *slot = Some(Box::new(model));
        Ok(())
    }

    /// Runs every model's `init` at `t0`, in id order, and returns the simulation. Fails with
    /// [`InitError::NotInstalled`] if a declared model was never installed, and with
    /// [`InitError::Run`] if an `init` scheduled what cannot be scheduled or aborted.
    pub fn init(self, t0: SimTime) -> Result<Simulation<E>, InitError> {
        let mut models = Vec::with_capacity(self.models.len());
        for (i, m) in self.models.into_iter().enumerate() {
            models.push(m.ok_or_else(|| InitError::NotInstalled(self.names[i].clone()))?);
        }
        let streams = self.names.iter().map(|n| Stream::new(self.seed, n)).collect();
        let core = Core::new(t0, streams, self.seed, self.pending_max, self.reverse_ties);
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
            let mut cx = Context::new(&mut sim.core, me);
            sim.models[i].init(&mut cx);
            sim.take_handler_error(me).map_err(InitError::Run)?;
        }
        Ok(sim)
    }
}

/// A simulation assembled by [`SimInit::init`]: its models, the kernel core and the fingerprint
/// so far. After a [`RunError`] its state stays inspectable.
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
    /// stopped the run first, or `end` is [`SimTime::MAX`]). Returns the counters after the
    /// call, or the error that ended it.
    pub fn run_until(&mut self, end: SimTime, rec: &mut dyn Recorder<E>) -> Result<RunStats, RunError> {
        self.run(end, u64::MAX, rec)
    }

    /// Delivers at most `events_max` events due at or before `end`, and none after a handler
    /// that called [`Context::stop`]. `now` moves to `end` only if the queue has nothing left
    /// at or before it (and `end` is not [`SimTime::MAX`]). Returns the counters after the
    /// call ([`RunStats::stopped`] tells a stop), or the first error, which ends the call at
    /// the event that caused it.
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
            let mut cx = Context::new(&mut self.core, to);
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

    /// Delivers the next event, whenever it is due. Returns `true` if one was delivered and
    /// `false` if none was pending (cancelled entries are skipped), or the error it caused.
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

    /// The current simulation time.
    pub fn now(&self) -> SimTime {
        self.core.now
    }

    /// The counters so far, with the current time.
    pub fn stats(&self) -> RunStats {
        RunStats { now: self.core.now, ..self.core.stats }
    }

    /// The fingerprint of everything delivered so far.
    pub fn fingerprint(&self) -> Fingerprint {
        self.fingerprint
    }

    /// The master seed the simulation was assembled under.
    pub fn seed(&self) -> u64 {
        self.core.seed
    }

    /// The declared name of a model, or `None` for an id that was never declared.
    pub fn name(&self, id: ModelId) -> Option<&str> {
        self.names.get(id.index()).map(String::as_str)
    }

    /// The model with this id, or `None` if no model has it or the model is not a `T`.
    pub fn model<T: Model<E>>(&self, id: ModelId) -> Option<&T> {
        let m: &dyn Any = self.models.get(id.index())?.as_ref();
        m.downcast_ref::<T>()
    }

    /// The model with this id, mutably, or `None` if no model has it or the model is not a `T`.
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
        self.core.slab_bytes()
    }

    /// Entries in the queue, cancelled ones included (they are skipped when popped).
    pub fn queue_entries(&self) -> usize {
        self.core.queue.len()
    }
}
