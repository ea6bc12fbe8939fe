//! PHOLD on nexosim 1.0, in two forms, printing `key=value` lines for tools/peers/run.sh.
//!
//! - `global`: the best case. Every LP's input is registered as an `EventId`; a handler schedules
//!   the next event directly on the target LP through the global `Scheduler`.
//! - `ports`: the idiomatic form. A handler self-schedules a `fire` input after the delay; `fire`
//!   sends the target's index on an output port to a router model, whose per-LP outputs are
//!   connected to the LPs' inputs.
//!
//! Both draw from the engine's `Stream` (`phold/lp/{i}`) through `models::phold::next_hop`, the
//! same draws as `idcfd bench phold`. nexosim refuses a deadline that is not in the future, so a
//! zero increment (rounding of Exp(1) to ns, probability ~1e-9) becomes 1 ns. The simulation runs
//! on one worker thread, as ours does; it runs for `events / (lps × init)` simulated seconds,
//! which delivers about `events` events, and the rate is the count actually handled over wall time.
//!
//! ```text
//!  global:  LP_i ──Scheduler.schedule_event(dt, EventId_j)──▶ LP_j.receive
//!  ports:   LP_i.receive ─schedule(dt)─▶ LP_i.fire ─out─▶ Router.route ─outs[j]─▶ LP_j.receive
//! ```

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use engine::Stream;
use models::phold::{PholdParams, increment_ns, lp_name, next_hop};
use nexosim::model::{BuildContext, Context, Model, ProtoModel, schedulable};
use nexosim::ports::{EventSource, Output};
use nexosim::simulation::{EventId, Mailbox, Scheduler, SimInit};
use nexosim::time::MonotonicTime;
use serde::{Deserialize, Serialize};

/// State shared by every LP of the global form.
struct Shared {
    params: PholdParams,
    scheduler: OnceLock<Scheduler>,
    ids: OnceLock<Vec<EventId<()>>>,
    handled: AtomicU64,
}

/// What an LP needs beyond its serialisable state.
pub struct LpEnv {
    stream: Stream,
    shared: Arc<Shared>,
}

fn delay(ns: u64) -> Duration {
    Duration::from_nanos(ns.max(1))
}

/// A logical process scheduled through the global scheduler.
#[derive(Serialize, Deserialize)]
pub struct GlobalLp {
    index: u32,
}

#[Model(type Env = LpEnv)]
impl GlobalLp {
    #[nexosim(init)]
    async fn init(&mut self, cx: &Context<Self>, env: &mut LpEnv) {
        for _ in 0..env.shared.params.init_events {
            let dt = increment_ns(&mut env.stream, env.shared.params.mean_increment_ns);
            cx.schedule_event(delay(dt), schedulable!(Self::receive), ()).unwrap();
        }
    }

    #[nexosim(schedulable)]
    pub async fn receive(&mut self, _: (), _cx: &Context<Self>, env: &mut LpEnv) {
        env.shared.handled.fetch_add(1, Ordering::Relaxed);
        let (target, dt) = next_hop(&mut env.stream, self.index, &env.shared.params);
        let ids = env.shared.ids.get().expect("ids set before the run");
        let scheduler = env.shared.scheduler.get().expect("scheduler set before the run");
        scheduler.schedule_event(delay(dt), &ids[target as usize], ()).unwrap();
    }
}

struct ProtoGlobalLp {
    index: u32,
    env: Option<LpEnv>,
}

impl ProtoModel for ProtoGlobalLp {
    type Model = GlobalLp;
    fn build(mut self, _: &mut BuildContext<Self>) -> (GlobalLp, LpEnv) {
        (GlobalLp { index: self.index }, self.env.take().unwrap())
    }
}

/// A logical process that talks through ports.
#[derive(Serialize, Deserialize)]
pub struct PortLp {
    index: u32,
    out: Output<u32>,
}

#[Model(type Env = LpEnv)]
impl PortLp {
    #[nexosim(init)]
    async fn init(&mut self, cx: &Context<Self>, env: &mut LpEnv) {
        for _ in 0..env.shared.params.init_events {
            let dt = increment_ns(&mut env.stream, env.shared.params.mean_increment_ns);
            cx.schedule_event(delay(dt), schedulable!(Self::fire), self.index).unwrap();
        }
    }

    pub async fn receive(&mut self, _: (), cx: &Context<Self>, env: &mut LpEnv) {
        env.shared.handled.fetch_add(1, Ordering::Relaxed);
        let (target, dt) = next_hop(&mut env.stream, self.index, &env.shared.params);
        cx.schedule_event(delay(dt), schedulable!(Self::fire), target).unwrap();
    }

    #[nexosim(schedulable)]
    async fn fire(&mut self, target: u32) {
        self.out.send(target).await;
    }
}

struct ProtoPortLp {
    index: u32,
    out: Output<u32>,
    env: Option<LpEnv>,
}

impl ProtoModel for ProtoPortLp {
    type Model = PortLp;
    fn build(mut self, _: &mut BuildContext<Self>) -> (PortLp, LpEnv) {
        (PortLp { index: self.index, out: self.out }, self.env.take().unwrap())
    }
}

/// Forwards an event to the LP it names.
#[derive(Serialize, Deserialize)]
pub struct Router {
    outs: Vec<Output<()>>,
}

#[Model]
impl Router {
    pub async fn route(&mut self, target: u32) {
        self.outs[target as usize].send(()).await;
    }
}

fn shared(params: PholdParams) -> Arc<Shared> {
    Arc::new(Shared { params, scheduler: OnceLock::new(), ids: OnceLock::new(), handled: AtomicU64::new(0) })
}

fn env(seed: u64, i: u32, shared: &Arc<Shared>) -> LpEnv {
    LpEnv { stream: Stream::new(seed, &lp_name(i)), shared: shared.clone() }
}

/// Runs the global form; returns (events handled, wall seconds of the run).
fn run_global(p: PholdParams, seed: u64, sim_s: f64) -> (u64, f64) {
    let sh = shared(p);
    let mut bench = SimInit::with_num_threads(1);
    let mut ids = Vec::new();
    let mut protos = Vec::new();
    for i in 0..p.lps {
        let mbox = Mailbox::new();
        ids.push(EventSource::new().connect(GlobalLp::receive, &mbox.address()).register(&mut bench));
        protos.push((ProtoGlobalLp { index: i, env: Some(env(seed, i, &sh)) }, mbox));
    }
    for (i, (proto, mbox)) in protos.into_iter().enumerate() {
        bench = bench.add_model(proto, mbox, &format!("lp{i}"));
    }
    let t0 = MonotonicTime::EPOCH;
    let mut sim = bench.init(t0).unwrap();
    let _ = sh.scheduler.set(sim.scheduler());
    let _ = sh.ids.set(ids);
    // Wall-clock timing of the benchmark itself: outside the simulation (this is a peer
    // benchmark, built outside the idcfd workspace and its determinism lints).
    let start = Instant::now();
    sim.step_until(t0 + Duration::from_secs_f64(sim_s)).unwrap();
    (sh.handled.load(Ordering::Relaxed), start.elapsed().as_secs_f64())
}

/// Runs the ports form; returns (events handled, wall seconds of the run).
fn run_ports(p: PholdParams, seed: u64, sim_s: f64) -> (u64, f64) {
    let sh = shared(p);
    let mut bench = SimInit::with_num_threads(1);
    let router_mbox: Mailbox<Router> = Mailbox::new();
    let mboxes: Vec<Mailbox<PortLp>> = (0..p.lps).map(|_| Mailbox::new()).collect();
    let mut router = Router { outs: Vec::new() };
    for mbox in &mboxes {
        let mut out = Output::default();
        out.connect(PortLp::receive, mbox.address());
        router.outs.push(out);
    }
    let router_addr = router_mbox.address();
    bench = bench.add_model(router, router_mbox, "router");
    for (i, mbox) in mboxes.into_iter().enumerate() {
        let mut out = Output::default();
        out.connect(Router::route, router_addr.clone());
        let proto = ProtoPortLp { index: i as u32, out, env: Some(env(seed, i as u32, &sh)) };
        bench = bench.add_model(proto, mbox, &format!("lp{i}"));
    }
    let t0 = MonotonicTime::EPOCH;
    let mut sim = bench.init(t0).unwrap();
    // Wall-clock timing of the benchmark itself: outside the simulation (this is a peer
    // benchmark, built outside the idcfd workspace and its determinism lints).
    let start = Instant::now();
    sim.step_until(t0 + Duration::from_secs_f64(sim_s)).unwrap();
    (sh.handled.load(Ordering::Relaxed), start.elapsed().as_secs_f64())
}

fn arg(args: &[String], key: &str, default: &str) -> String {
    args.windows(2).find(|w| w[0] == key).map_or(default.to_owned(), |w| w[1].clone())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let lps: u32 = arg(&args, "--lps", "1000").parse().unwrap();
    let init: u32 = arg(&args, "--init", "10").parse().unwrap();
    let remote: f64 = arg(&args, "--remote", "0.9").parse().unwrap();
    let events: u64 = arg(&args, "--events", "1000000").parse().unwrap();
    let seed: u64 = arg(&args, "--seed", "42").parse().unwrap();
    let form = arg(&args, "--form", "global");
    let p = PholdParams { lps, init_events: init, remote_prob: remote, mean_increment_ns: 1e9 };
    let sim_s = events as f64 / f64::from(lps * init);
    let (handled, wall) = match form.as_str() {
        "global" => run_global(p, seed, sim_s),
        "ports" => run_ports(p, seed, sim_s),
        other => panic!("unknown --form {other}"),
    };
    println!(
        "nexosim form={form} lps={lps} init={init} remote={remote} events={handled} ev_per_s={:.0}",
        handled as f64 / wall
    );
}
