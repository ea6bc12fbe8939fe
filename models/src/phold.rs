//! PHOLD (Fujimoto 1990): the standard synthetic benchmark of event kernels.
//!
//! N logical processes (LPs) start with E events each at Exp(mean) times. Handling an event
//! sends one new event, with probability `remote_prob` to an LP drawn uniformly (itself
//! included), else to itself, at `now + Exp(mean)`. The draws come from the handling LP's own
//! stream, named `phold/lp/{i}`, through [`next_hop`], so that a plain loop calling the same
//! function on the same streams reproduces the engine's run event for event.

use engine::{Context, Event, Lane, Model, ModelId, SimDuration, Stream};

use crate::event::{Ev, lanes};

/// An event type PHOLD can run on: it has a hold event.
pub trait PholdEvent: Event {
    /// The hold event.
    fn hold() -> Self;
    /// Whether this is the hold event.
    fn is_hold(&self) -> bool;
}

impl PholdEvent for Ev {
    fn hold() -> Ev {
        Ev::Phold
    }
    fn is_hold(&self) -> bool {
        matches!(self, Ev::Phold)
    }
}

/// The one-event type of PHOLD alone: what `idcfd bench phold` runs, so that its ratio to the
/// bare heap (which carries no payload) measures the kernel, not the size of the co-simulation's
/// event enum. The detail line of the benchmark also reports PHOLD on the full [`Ev`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hold;

impl Event for Hold {
    fn lane(&self) -> Lane {
        lanes::BENCH
    }
    fn kind(&self) -> &'static str {
        "Phold"
    }
    fn encode(&self, out: &mut Vec<u8>) {
        // The same bytes as `Ev::Phold`, so both runs share one fingerprint.
        out.push(0);
    }
}

impl PholdEvent for Hold {
    fn hold() -> Hold {
        Hold
    }
    fn is_hold(&self) -> bool {
        true
    }
}

/// PHOLD parameters, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PholdParams {
    /// Number of logical processes, ≥ 1.
    pub lps: u32,
    /// Events each LP starts with.
    pub init_events: u32,
    /// Probability that a new event goes to a uniformly drawn LP rather than to itself.
    pub remote_prob: f64,
    /// Mean of the exponential time increment, in ns (> 0).
    pub mean_increment_ns: f64,
}

/// The stream name of LP `i`: also its model name.
pub fn lp_name(i: u32) -> String {
    format!("phold/lp/{i}")
}

/// An exponential increment of mean `mean_ns`, rounded to whole nanoseconds.
#[inline]
pub fn increment_ns(stream: &mut Stream, mean_ns: f64) -> u64 {
    // Exp(1) has a finite f64 support here (below ~ 37), so the product is far inside u64.
    libm::round(stream.exponential(1.0) * mean_ns) as u64
}

/// The next hop of an event handled by LP `me`: the target LP index and the delay in ns.
#[inline]
pub fn next_hop(stream: &mut Stream, me: u32, p: &PholdParams) -> (u32, u64) {
    let target = if stream.bernoulli(p.remote_prob) { stream.below(u64::from(p.lps)) as u32 } else { me };
    (target, increment_ns(stream, p.mean_increment_ns))
}

/// One logical process. LP ids are contiguous from `first`.
#[derive(Debug)]
pub struct PholdLp {
    index: u32,
    first: ModelId,
    params: PholdParams,
    handled: u64,
}

impl PholdLp {
    /// LP number `index` of a PHOLD whose LP ids start at `first`.
    pub fn new(index: u32, first: ModelId, params: PholdParams) -> PholdLp {
        PholdLp { index, first, params, handled: 0 }
    }

    /// Events this LP has handled.
    pub fn handled(&self) -> u64 {
        self.handled
    }
}

impl<E: PholdEvent> Model<E> for PholdLp {
    fn init(&mut self, cx: &mut Context<'_, E>) {
        let me = cx.me();
        for _ in 0..self.params.init_events {
            let dt = increment_ns(cx.rng(), self.params.mean_increment_ns);
            cx.schedule_in(SimDuration::from_ns(dt), me, E::hold());
        }
    }

    fn handle(&mut self, event: E, cx: &mut Context<'_, E>) {
        assert!(event.is_hold(), "PHOLD LP {}: unexpected event {event:?}", self.index);
        self.handled += 1;
        let (target, dt) = next_hop(cx.rng(), self.index, &self.params);
        let to = ModelId(self.first.0 + target);
        cx.schedule_in(SimDuration::from_ns(dt), to, E::hold());
    }
}
