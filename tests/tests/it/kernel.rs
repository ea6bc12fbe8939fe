//! The kernel's ordering contract, cancellation, and its errors, through a test event type.

use engine::{
    Context, Delivery, Event, EventKey, Lane, Model, ModelId, NoRecorder, Recorder, RunError, SchedError,
    SimDuration, SimInit, SimTime,
};
use proptest::prelude::*;

/// A test event: an id (the scheduling model's own counter) and a lane.
#[derive(Clone, Debug, PartialEq)]
struct Ping {
    id: u32,
    lane: u8,
}

impl Event for Ping {
    fn lane(&self) -> Lane {
        Lane(self.lane)
    }
    fn kind(&self) -> &'static str {
        "Ping"
    }
    fn encode(&self, out: &mut Vec<u8>) {
        out.push(0);
        out.extend_from_slice(&self.id.to_le_bytes());
        out.push(self.lane);
    }
}

/// One step of a random plan: when an event is handled, schedule `fanout` new ones, each at
/// `now + delay` in some lane (a lane below the current one only at a later time), and maybe
/// cancel an earlier key.
#[derive(Clone, Debug)]
struct Step {
    delays_ns: Vec<(u64, u8)>,
    cancel: Option<usize>,
}

/// Follows a plan; records what it scheduled and what it cancelled.
struct Chaos {
    plan: Vec<Step>,
    cursor: usize,
    next_id: u32,
    keys: Vec<(EventKey, u32)>,
    scheduled: Vec<u32>,
    cancelled: Vec<u32>,
}

impl Chaos {
    fn act(&mut self, cx: &mut Context<'_, Ping>, current_lane: Option<u8>) {
        let Some(step) = self.plan.get(self.cursor).cloned() else { return };
        self.cursor += 1;
        for (delay, lane) in step.delays_ns {
            // The present is (time, lane): at zero delay, stay in the current lane or above.
            let lane = match current_lane {
                Some(cur) if delay == 0 => lane.max(cur),
                Some(_) | None => lane,
            };
            let id = self.next_id;
            self.next_id += 1;
            let me = cx.me();
            let key = cx.schedule_in(SimDuration::from_ns(delay), me, Ping { id, lane });
            self.keys.push((key, id));
            self.scheduled.push(id);
        }
        if let Some(i) = step.cancel
            && !self.keys.is_empty()
        {
            let (key, id) = self.keys[i % self.keys.len()];
            if cx.cancel(key) {
                self.cancelled.push(id);
                assert!(!cx.cancel(key), "a key cancels at most once");
            }
        }
    }
}

impl Model<Ping> for Chaos {
    fn init(&mut self, cx: &mut Context<'_, Ping>) {
        self.act(cx, None);
    }
    fn handle(&mut self, event: Ping, cx: &mut Context<'_, Ping>) {
        self.act(cx, Some(event.lane));
    }
}

#[derive(Default)]
struct Log(Vec<(u64, u8, u64, u32)>);

impl Recorder<Ping> for Log {
    fn record(&mut self, d: &Delivery<'_, Ping>) {
        self.0.push((d.at.as_ns(), d.lane.0, d.seq, d.event.id));
    }
}

fn step_strategy() -> impl Strategy<Value = Step> {
    let delay = prop_oneof![Just(0u64), 0u64..5, 0u64..1_000, 0u64..1_000_000_000];
    (proptest::collection::vec((delay, 0u8..5), 0..4), proptest::option::of(0usize..64))
        .prop_map(|(delays_ns, cancel)| Step { delays_ns, cancel })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 300,
        rng_seed: proptest::test_runner::RngSeed::Fixed(2),
        ..ProptestConfig::default()
    })]

    /// Random schedules with cancellations are delivered in strictly increasing
    /// (time, lane, seq), FIFO among equal (time, lane), with every live event delivered once
    /// and no cancelled event delivered.
    #[test]
    fn delivery_follows_time_lane_seq_and_fifo(plan in proptest::collection::vec(step_strategy(), 1..300)) {
        let mut init = SimInit::new(1);
        let id = init.declare("chaos").unwrap();
        init.install(id, Chaos { plan, cursor: 0, next_id: 0, keys: vec![], scheduled: vec![], cancelled: vec![] }).unwrap();
        let mut sim = init.init(SimTime::ZERO).unwrap();
        let mut log = Log::default();
        sim.run_until(SimTime::MAX, &mut log).unwrap();
        for w in log.0.windows(2) {
            let (a, b) = ((w[0].0, w[0].1, w[0].2), (w[1].0, w[1].1, w[1].2));
            prop_assert!(a < b, "{a:?} delivered before {b:?}");
            if a.0 == b.0 && a.1 == b.1 {
                prop_assert!(w[0].3 < w[1].3, "FIFO broken among equal (time, lane)");
            }
        }
        let chaos = sim.model::<Chaos>(id).unwrap();
        let mut delivered: Vec<u32> = log.0.iter().map(|e| e.3).collect();
        delivered.sort_unstable();
        let mut expected: Vec<u32> = chaos.scheduled.iter().copied().filter(|i| !chaos.cancelled.contains(i)).collect();
        expected.sort_unstable();
        prop_assert_eq!(delivered, expected);
        let stats = sim.stats();
        prop_assert_eq!(stats.pending, 0);
        prop_assert_eq!(stats.cancelled, chaos.cancelled.len() as u64);
    }
}

/// Schedules one event at a fixed absolute time from its first handled event.
struct Scheduler {
    at_ns: u64,
    lane: u8,
    fired: bool,
}

impl Model<Ping> for Scheduler {
    fn init(&mut self, cx: &mut Context<'_, Ping>) {
        let me = cx.me();
        cx.schedule_in(SimDuration::from_ns(100), me, Ping { id: 0, lane: 3 });
    }
    fn handle(&mut self, _event: Ping, cx: &mut Context<'_, Ping>) {
        if !self.fired {
            self.fired = true;
            let me = cx.me();
            let _ = cx.schedule_at(SimTime::from_ns(self.at_ns), me, Ping { id: 1, lane: self.lane });
        }
    }
}

fn run_scheduler(at_ns: u64, lane: u8) -> Result<engine::RunStats, RunError> {
    let mut init = SimInit::new(1);
    let id = init.declare("scheduler").unwrap();
    init.install(id, Scheduler { at_ns, lane, fired: false }).unwrap();
    init.init(SimTime::ZERO).unwrap().run_until(SimTime::MAX, &mut NoRecorder)
}

#[test]
fn scheduling_into_the_past_names_the_event_and_both_times() {
    let err = run_scheduler(99, 3).unwrap_err();
    let RunError::Sched { model, error: SchedError::Past { now, at, event, .. }, .. } = &err else {
        panic!("expected a Past error, got {err:?}");
    };
    assert_eq!((model.as_str(), now.as_ns(), at.as_ns()), ("scheduler", 100, 99));
    assert!(event.contains("Ping { id: 1"), "{event}");
    let msg = err.to_string();
    assert!(
        msg.contains("t=0.000000099 s") && msg.contains("t=0.0000001 s") && msg.contains("scheduler"),
        "{msg}"
    );
}

#[test]
fn an_earlier_lane_at_the_current_instant_is_the_past_and_a_later_one_is_not() {
    let err = run_scheduler(100, 2).unwrap_err();
    assert!(
        matches!(
            err,
            RunError::Sched { error: SchedError::PastLane { lane: Lane(2), current: Lane(3), .. }, .. }
        ),
        "{err:?}"
    );
    assert_eq!(run_scheduler(100, 3).unwrap().delivered, 2);
    assert_eq!(run_scheduler(100, 4).unwrap().delivered, 2);
}

/// Sends itself an event at the current instant, forever.
struct Echo;

impl Model<Ping> for Echo {
    fn init(&mut self, cx: &mut Context<'_, Ping>) {
        let me = cx.me();
        cx.send(me, Ping { id: 0, lane: 0 });
    }
    fn handle(&mut self, event: Ping, cx: &mut Context<'_, Ping>) {
        let me = cx.me();
        cx.send(me, Ping { id: event.id + 1, lane: 0 });
    }
}

#[test]
fn a_zero_delay_loop_is_an_error_not_a_hang() {
    let mut init = SimInit::new(1).instant_events_max(10_000);
    let id = init.declare("echo").unwrap();
    init.install(id, Echo).unwrap();
    let mut sim = init.init(SimTime::ZERO).unwrap();
    let err = sim.run_until(SimTime::from_ns(1), &mut NoRecorder).unwrap_err();
    let RunError::InstantCap { cap, at, last_model, .. } = &err else { panic!("{err:?}") };
    assert_eq!((*cap, at.as_ns(), last_model.as_str()), (10_000, 0, "echo"));
    assert_eq!(sim.stats().delivered, 10_000, "the event over the cap is not delivered");
}

/// Sends to a model id that does not exist.
struct Stray;

impl Model<Ping> for Stray {
    fn init(&mut self, cx: &mut Context<'_, Ping>) {
        cx.send(ModelId(7), Ping { id: 0, lane: 0 });
    }
    fn handle(&mut self, _event: Ping, _cx: &mut Context<'_, Ping>) {}
}

#[test]
fn an_unknown_target_fails_init_with_the_model_named() {
    let mut init = SimInit::new(1);
    let id = init.declare("stray").unwrap();
    init.install(id, Stray).unwrap();
    let err = init.init(SimTime::ZERO).unwrap_err();
    assert!(err.to_string().contains("unknown model #7") && err.to_string().contains("stray"), "{err}");
}

#[test]
fn assembly_errors_are_values() {
    let mut init = SimInit::<Ping>::new(1);
    let a = init.declare("a").unwrap();
    assert_eq!(init.declare("a").unwrap_err(), engine::InitError::DuplicateName("a".into()));
    assert_eq!(init.install(ModelId(9), Echo).unwrap_err(), engine::InitError::UnknownId(ModelId(9)));
    init.install(a, Echo).unwrap();
    assert!(matches!(init.install(a, Echo), Err(engine::InitError::AlreadyInstalled(_))));
    let mut init = SimInit::<Ping>::new(1);
    init.declare("b").unwrap();
    assert_eq!(init.init(SimTime::ZERO).unwrap_err(), engine::InitError::NotInstalled("b".into()));
}

/// Stops the run at its second event.
struct Stopper(u32);

impl Model<Ping> for Stopper {
    fn init(&mut self, cx: &mut Context<'_, Ping>) {
        let me = cx.me();
        for i in 0..5 {
            cx.schedule_in(SimDuration::from_ns(10 * (i + 1)), me, Ping { id: i as u32, lane: 0 });
        }
    }
    fn handle(&mut self, _event: Ping, cx: &mut Context<'_, Ping>) {
        self.0 += 1;
        if self.0 == 2 {
            cx.stop();
        }
    }
}

#[test]
fn run_until_moves_now_to_the_end_and_stop_ends_the_call() {
    let mut init = SimInit::new(1);
    let id = init.declare("stopper").unwrap();
    init.install(id, Stopper(0)).unwrap();
    let mut sim = init.init(SimTime::ZERO).unwrap();
    let s = sim.run_until(SimTime::from_ns(1_000), &mut NoRecorder).unwrap();
    assert!(s.stopped);
    assert_eq!((s.delivered, s.now.as_ns(), s.pending), (2, 20, 3));
    let s = sim.run_until(SimTime::from_ns(35), &mut NoRecorder).unwrap();
    assert!(!s.stopped);
    assert_eq!((s.delivered, s.now.as_ns()), (3, 35));
    assert!(sim.step(&mut NoRecorder).unwrap());
    assert_eq!(sim.now().as_ns(), 40);
    sim.run_until(SimTime::MAX, &mut NoRecorder).unwrap();
    assert!(!sim.step(&mut NoRecorder).unwrap(), "an empty queue delivers nothing");
    assert_eq!(sim.stats().delivered, 5);
}
