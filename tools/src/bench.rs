//! `idcfd bench phold`: the engine against a bare `BinaryHeap` loop, in one process; also
//! `idcfd bench airship` (engine against a plain loop), `idcfd bench check` (validation) and
//! `idcfd bench trace` (a run with its trace against the same run without) and `idcfd bench game`
//! (the game's DP, in [`game`]).
//!
//! Both sides run the same PHOLD: the same LP streams (`phold/lp/{i}` under the seed), the same
//! sampler calls in the same order ([`models::phold::next_hop`]), the same tie order (time, then
//! scheduling sequence). So they do identical work and end in the same state, which is checked
//! after every repetition: the ratio measures the kernel alone (queue, slab, dispatch through
//! `dyn Model`, `Context`, the fingerprint hash of every event).
//!
//! The engine side runs PHOLD on its one-event type ([`Hold`]): the bare heap carries no payload,
//! so this compares kernels. The same PHOLD on the co-simulation's full event enum [`Ev`]
//! (16 bytes a payload) is run too and its ratio printed on the detail line.
//!
//! Method: both sides are set up untimed (the initial `lps × init` events scheduled), then
//! `events` events are timed. Repetitions alternate engine and heap, and the figures printed are
//! medians over repetitions; `ratio` is the median of the per-repetition ratios, which is robust
//! to a noisy shared machine.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io::Write;

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use engine::{NoRecorder, SimInit, SimTime, Stream};
use models::assemble::airship_cores;
use models::phold::{Hold, PholdEvent, PholdLp, PholdParams, increment_ns, lp_name, next_hop};
use models::plant::PlantCore;
use models::{Built, Ev, Scenario, World};

use crate::clock::{Stopwatch, thread_cpu_ns};

mod game;

/// `idcfd bench ...`.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// PHOLD on the engine and on a bare binary heap, side by side.
    Phold(PholdArgs),
    /// An N-airship string on the engine and in a plain loop, side by side.
    Airship(AirshipArgs),
    /// `idcfd check` of an N-airship string (parsing and validation, no run).
    Check(CheckBenchArgs),
    /// A run with its trace against the same run without, paired, and the trace's size.
    Trace(TraceBenchArgs),
    /// The game's exact DP on case A and on a larger generated route graph.
    Game(game::GameBenchArgs),
}

/// Arguments of `idcfd bench trace`.
#[derive(Debug, Args, Clone)]
pub struct TraceBenchArgs {
    /// Scenario file (RON); without it, the built-in case B.
    pub scenario: Option<std::path::PathBuf>,
    /// Master seed; overrides the scenario's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Repetitions (each runs untraced, then traced); medians are reported.
    #[arg(long, default_value_t = 5)]
    pub reps: u32,
    /// Where the trace is written (kept after the benchmark).
    #[arg(long, default_value = "bench_trace.mcap")]
    pub out: std::path::PathBuf,
    /// The trace's `/tf` rate, Hz (as `idcfd run --trace-rate-hz`).
    #[arg(long)]
    pub trace_rate_hz: Option<f64>,
    /// The trace's event log, `full` or `digest` (as `idcfd run --trace-events`).
    #[arg(long, default_value = "digest", value_parser = crate::run::parse_event_detail)]
    pub trace_events: crate::trace::EventDetail,
}

/// Arguments of `idcfd bench check`.
#[derive(Debug, Args, Clone)]
pub struct CheckBenchArgs {
    /// Airships in the string (each follows the previous one).
    #[arg(long, default_value_t = 2000)]
    pub vehicles: u32,
    /// Repetitions; the median is reported.
    #[arg(long, default_value_t = 1)]
    pub reps: u32,
}

/// Arguments of `idcfd bench airship`.
#[derive(Debug, Args, Clone)]
pub struct AirshipArgs {
    /// Airships in the string.
    #[arg(long, default_value_t = 9)]
    pub vehicles: u32,
    /// Integration step h, ms (T_s is 100 ms).
    #[arg(long, default_value_t = 10.0)]
    pub step_ms: f64,
    /// Simulated seconds.
    #[arg(long, default_value_t = 60.0)]
    pub seconds: f64,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Repetitions (each runs engine and plain loop once); medians are reported.
    #[arg(long, default_value_t = 5)]
    pub reps: u32,
}

/// Arguments of `idcfd bench phold`.
#[derive(Debug, Args, Clone)]
pub struct PholdArgs {
    /// Logical processes.
    #[arg(long, default_value_t = 1000)]
    pub lps: u32,
    /// Initial events per LP (pending events = lps × init).
    #[arg(long, default_value_t = 10)]
    pub init: u32,
    /// Probability of sending to a random LP.
    #[arg(long, default_value_t = 0.9)]
    pub remote: f64,
    /// Events timed per repetition.
    #[arg(long, default_value_t = 2_000_000)]
    pub events: u64,
    /// Master seed.
    #[arg(long, default_value_t = 42)]
    pub seed: u64,
    /// Repetitions (each runs engine and heap once); medians are reported.
    #[arg(long, default_value_t = 5)]
    pub reps: u32,
}

/// What one side of one repetition measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideResult {
    /// Events per wall-clock second.
    pub ev_per_s: f64,
    /// Time of the last event handled.
    pub end_ns: u64,
    /// Bytes held by the queue at the end, per pending event.
    pub bytes_per_pending: f64,
}

/// Runs `bench` subcommands.
pub fn bench(cmd: &BenchCommand, out: &mut dyn Write, err: &mut dyn Write) -> Result<()> {
    match cmd {
        BenchCommand::Phold(a) => phold(a, out, err),
        BenchCommand::Airship(a) => airship(a, out, err),
        BenchCommand::Check(a) => check(a, out, err),
        BenchCommand::Trace(a) => trace(a, out, err),
        BenchCommand::Game(a) => game::game(a, out, err),
    }
}

fn params(a: &PholdArgs) -> Result<PholdParams> {
    if a.lps == 0 || a.init == 0 || a.events == 0 || a.reps == 0 {
        bail!("--lps, --init, --events and --reps must be at least 1");
    }
    if !(0.0..=1.0).contains(&a.remote) {
        bail!("--remote must be in [0, 1], got {}", a.remote);
    }
    Ok(PholdParams { lps: a.lps, init_events: a.init, remote_prob: a.remote, mean_increment_ns: 1e9 })
}

/// PHOLD on the engine with the event type `E`: set up untimed, then `events` events timed.
/// Returns the side's figures, the per-LP counts and the slab bytes per pending event.
pub fn phold_engine_with<E: PholdEvent>(
    p: &PholdParams,
    events: u64,
    seed: u64,
) -> Result<(SideResult, Vec<u64>, f64)> {
    let mut init = SimInit::<E>::new(seed);
    let lps = (0..p.lps).map(|i| init.declare(lp_name(i))).collect::<Result<Vec<_>, _>>()?;
    for (i, id) in lps.iter().enumerate() {
        init.install(*id, PholdLp::new(i as u32, lps[0], *p))?;
    }
    let mut sim = init.init(SimTime::ZERO)?;
    let watch = Stopwatch::start();
    let stats = sim.run(SimTime::MAX, events, &mut NoRecorder)?;
    let secs = watch.seconds();
    if stats.delivered != events {
        bail!("engine PHOLD delivered {} events, expected {events}", stats.delivered);
    }
    let pending = stats.pending.max(1) as f64;
    let side = SideResult {
        ev_per_s: events as f64 / secs,
        end_ns: stats.now.as_ns(),
        bytes_per_pending: sim.queue_bytes() as f64 / pending,
    };
    let counts = lps.iter().filter_map(|id| sim.model::<PholdLp>(*id).map(PholdLp::handled)).collect();
    Ok((side, counts, sim.slab_bytes() as f64 / pending))
}

/// PHOLD on the engine with its one-event type (the kernel alone).
pub fn phold_engine(p: &PholdParams, events: u64, seed: u64) -> Result<(SideResult, Vec<u64>, f64)> {
    phold_engine_with::<Hold>(p, events, seed)
}

/// PHOLD on a bare `BinaryHeap<Reverse<(time, seq, lp)>>` with the engine's streams and samplers.
pub fn phold_heap(p: &PholdParams, events: u64, seed: u64) -> (SideResult, Vec<u64>) {
    let lps = p.lps as usize;
    let mut streams: Vec<Stream> = (0..p.lps).map(|i| Stream::new(seed, &lp_name(i))).collect();
    let mut heap: BinaryHeap<Reverse<(u64, u64, u32)>> =
        BinaryHeap::with_capacity(lps * p.init_events as usize);
    let mut seq = 0u64;
    for (lp, stream) in streams.iter_mut().enumerate() {
        for _ in 0..p.init_events {
            heap.push(Reverse((increment_ns(stream, p.mean_increment_ns), seq, lp as u32)));
            seq += 1;
        }
    }
    let mut handled = vec![0u64; lps];
    let mut end_ns = 0;
    let watch = Stopwatch::start();
    for _ in 0..events {
        let Some(Reverse((t, _, lp))) = heap.pop() else {
            break;
        };
        let (target, dt) = next_hop(&mut streams[lp as usize], lp, p);
        heap.push(Reverse((t + dt, seq, target)));
        seq += 1;
        handled[lp as usize] += 1;
        end_ns = t;
    }
    let secs = watch.seconds();
    let side = SideResult {
        ev_per_s: events as f64 / secs,
        end_ns,
        bytes_per_pending: (heap.capacity() * size_of::<Reverse<(u64, u64, u32)>>()) as f64
            / heap.len().max(1) as f64,
    };
    (side, handled)
}

/// The median of the repetitions' figures (`--reps` is at least 1).
fn median(xs: &[f64]) -> f64 {
    crate::stats::median(xs).unwrap_or(f64::NAN)
}

fn phold(a: &PholdArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<()> {
    let p = params(a)?;
    let (mut eng, mut heap, mut ratio, mut full_ratio) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut qbytes, mut slab, mut full_slab) = (0.0, 0.0, 0.0);
    let mut heap_bytes = 0.0;
    for rep in 0..a.reps {
        let (e, e_counts, slab_pp) = phold_engine(&p, a.events, a.seed)?;
        let (h, h_counts) = phold_heap(&p, a.events, a.seed);
        let (f, f_counts, f_slab) = phold_engine_with::<Ev>(&p, a.events, a.seed)?;
        if e.end_ns != h.end_ns || e_counts != h_counts || f_counts != h_counts {
            bail!(
                "engine and bare heap diverged: end {} ns vs {} ns; the benchmark would compare different work",
                e.end_ns,
                h.end_ns
            );
        }
        writeln!(
            err,
            "rep {rep}: engine {:.0} ev/s, heap {:.0} ev/s, ratio {:.3}; on the full Ev {:.0} ev/s, ratio {:.3}",
            e.ev_per_s,
            h.ev_per_s,
            e.ev_per_s / h.ev_per_s,
            f.ev_per_s,
            f.ev_per_s / h.ev_per_s
        )?;
        full_ratio.push(f.ev_per_s / h.ev_per_s);
        full_slab = f_slab;
        eng.push(e.ev_per_s);
        heap.push(h.ev_per_s);
        ratio.push(e.ev_per_s / h.ev_per_s);
        qbytes = e.bytes_per_pending;
        slab = slab_pp;
        heap_bytes = h.bytes_per_pending;
    }
    writeln!(
        out,
        "phold detail: same_work=yes reps={} queue_bytes_per_pending={qbytes:.1} slab_bytes_per_pending={slab:.1} heap_bytes_per_pending={heap_bytes:.1} full_ev_ratio={:.3} full_ev_slab_bytes_per_pending={full_slab:.1}",
        a.reps,
        median(&full_ratio)
    )?;
    writeln!(
        out,
        "phold lps={} init={} remote={} events={} engine_ev_per_s={:.0} heap_ev_per_s={:.0} ratio={:.3} bytes_per_pending={qbytes:.1}",
        a.lps,
        a.init,
        a.remote,
        a.events,
        median(&eng),
        median(&heap),
        median(&ratio)
    )?;
    Ok(())
}

/// The scenario text of an N-airship string on a straight 100 km PH leg (no corners, so that the
/// figures do not depend on where the string is), without a network: the plain loop compares
/// the plant, sensors and controllers.
pub fn string_scenario(vehicles: u32, step_ms: f64, seconds: f64) -> String {
    let members: Vec<String> = (1..=vehicles).map(|i| i.to_string()).collect();
    let edges: Vec<String> = (2..=vehicles)
        .map(|i| format!("(follower: {i}, leader: {}, range_m: 3.0, los_deg: 0.0)", i - 1))
        .collect();
    format!(
        "(name: \"bench-string{vehicles}\", duration_s: {seconds:?}, world: Airships(\
         time: (step_ms: {step_ms:?}, sample_ms: 100.0), formations: [(id: 1, altitude_m: 5.0, leader: 1, \
         members: [{}], edges: [{}], reference: Ph(speed_mps: 0.8, start_s: 10.0, \
         waypoints: [(0.0, 0.0, 0.0), (100000.0, 0.0, 0.0)], tangent_scale: Some(1.0)))], network: (enabled: false)))",
        members.join(", "),
        edges.join(", ")
    )
}

/// What one side of an airship repetition measured.
#[derive(Debug, Clone)]
pub struct AirshipSide {
    /// Wall seconds of the timed run.
    pub wall_s: f64,
    /// The plant at the end, to check both sides did the same work.
    pub plant: PlantCore,
}

/// The string on the engine: events delivered and the end state.
pub fn airship_engine(scenario: &Scenario, seed: u64) -> Result<(AirshipSide, u64)> {
    let mut built = Built::new(scenario, seed)?;
    let end = built.end();
    let watch = Stopwatch::start();
    let stats = built.sim.run_until(end, &mut NoRecorder)?;
    let wall_s = watch.seconds();
    let plant = built.plant().expect("an airship world").clone();
    Ok((AirshipSide { wall_s, plant }, stats.delivered))
}

/// The same plant, sensors and controllers called in a plain loop, in the kernel's order: at
/// each step time the integration step and its envelope contacts, then at each sample time the samples of every vehicle,
/// every controller in vehicle order, and the commands.
pub fn airship_plain(scenario: &Scenario, seed: u64) -> Result<AirshipSide> {
    let World::Airships(w) = &scenario.world else { bail!("not an airship scenario") };
    let (mut plant, mut onboards) = airship_cores(w, seed);
    let (h, ts, end) = (w.step.as_ns(), w.sample.as_ns(), scenario.duration.as_ns());
    let h_s = w.step.as_secs_f64();
    let mut order: Vec<u32> = Vec::with_capacity(onboards.len());
    let mut commands: Vec<(u32, [f64; 4])> = Vec::with_capacity(onboards.len());
    let watch = Stopwatch::start();
    let mut t = 0u64;
    while t <= end {
        let now_s = SimTime::from_ns(t).as_secs_f64();
        if t > 0 {
            if plant.step(h_s, now_s).is_err() {
                bail!("non-finite state in the plain loop at {now_s} s");
            }
            for c in plant.contacts() {
                plant.collide(&c, now_s);
            }
        }
        if t.is_multiple_of(ts) {
            order.clear();
            commands.clear();
            for m in plant.sample(now_s) {
                order.push(m.vehicle);
                onboards[m.vehicle as usize].measured(m);
            }
            for &i in &order {
                if let Some(f) = onboards[i as usize].control(now_s) {
                    commands.push((i, f));
                }
            }
            for &(i, f) in &commands {
                plant.command(i, f);
            }
        }
        t += h;
    }
    Ok(AirshipSide { wall_s: watch.seconds(), plant })
}

fn same_state(a: &PlantCore, b: &PlantCore) -> bool {
    a.vehicles.len() == b.vehicles.len()
        && a.vehicles.iter().zip(&b.vehicles).all(|(x, y)| {
            x.state.iter().zip(&y.state).all(|(p, q)| p.to_bits() == q.to_bits()) && x.status == y.status
        })
        && a.metrics == b.metrics
}

fn airship(a: &AirshipArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<()> {
    if a.vehicles == 0 || a.reps == 0 {
        bail!("--vehicles and --reps must be at least 1");
    }
    let text = string_scenario(a.vehicles, a.step_ms, a.seconds);
    let scenario = Scenario::parse(&text, "<bench airship>")?;
    let (mut eng, mut plain, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    let mut events = 0;
    for rep in 0..a.reps {
        let (e, ev) = airship_engine(&scenario, a.seed)?;
        let p = airship_plain(&scenario, a.seed)?;
        if !same_state(&e.plant, &p.plant) {
            bail!(
                "engine and plain loop ended in different states: the benchmark would compare different work"
            );
        }
        writeln!(
            err,
            "rep {rep}: engine {:.4} s, plain loop {:.4} s, ratio {:.3}",
            e.wall_s,
            p.wall_s,
            e.wall_s / p.wall_s
        )?;
        events = ev;
        eng.push(e.wall_s);
        plain.push(p.wall_s);
        ratio.push(e.wall_s / p.wall_s);
    }
    let wall = median(&eng);
    let per_vehicle_us = wall / (f64::from(a.vehicles) * a.seconds) * 1e6;
    writeln!(
        out,
        "airship detail: same_work=yes reps={} engine_wall_s={wall:.4} plain_wall_s={:.4} us_per_vehicle_sim_s={per_vehicle_us:.3}",
        a.reps,
        median(&plain)
    )?;
    writeln!(
        out,
        "airship vehicles={} step_ms={} sim_s={} events={events} ev_per_s={:.0} realtime_factor={:.1} overhead_ratio={:.3}",
        a.vehicles,
        a.step_ms,
        a.seconds,
        events as f64 / wall,
        a.seconds / wall,
        median(&ratio)
    )?;
    Ok(())
}

/// `idcfd bench check`: the scenario text of an N-airship string ([`string_scenario`], one
/// formation, each vehicle following the previous one) is built in memory, then parsed and
/// validated as `idcfd check` does, timed from text to typed `Scenario`.
fn check(a: &CheckBenchArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<()> {
    if a.vehicles == 0 || a.reps == 0 {
        bail!("--vehicles and --reps must be at least 1");
    }
    let text = string_scenario(a.vehicles, 10.0, 60.0);
    let mut wall = Vec::new();
    for rep in 0..a.reps {
        let watch = Stopwatch::start();
        let scenario = Scenario::parse(&text, "<bench check>")?;
        let secs = watch.seconds();
        let World::Airships(w) = &scenario.world else { bail!("the bench string is not an airship world") };
        if w.vehicles.len() != a.vehicles as usize {
            bail!("validated {} vehicles, expected {}", w.vehicles.len(), a.vehicles);
        }
        writeln!(err, "rep {rep}: {secs:.4} s")?;
        wall.push(secs);
    }
    let secs = median(&wall);
    writeln!(
        out,
        "check vehicles={} bytes={} reps={} seconds={secs:.4} us_per_vehicle={:.3}",
        a.vehicles,
        text.len(),
        a.reps,
        secs / f64::from(a.vehicles) * 1e6
    )?;
    Ok(())
}

/// `idcfd bench trace`: the scenario run to its end without a trace and with one, in turn,
/// `--reps` times; each pair's wall-time ratio (traced / untraced, from after `Built::new` to the
/// trace closed) and CPU-time ratio (the thread's, which does all the work: zstd runs on it
/// too), their medians, and the trace's bytes, compressed and not, and messages by topic. Both
/// runs of every pair must end in the same fingerprint.
fn trace(a: &TraceBenchArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<()> {
    if a.reps == 0 {
        bail!("--reps must be at least 1");
    }
    let (name, text, scenario) = crate::run::load_with_text(a.scenario.as_ref())?;
    let seed = a.seed.unwrap_or(scenario.seed);
    let options = crate::run::trace_options(a.trace_rate_hz, a.trace_events);
    let (mut plain, mut traced, mut ratio, mut cpu_ratio) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut events = 0;
    for rep in 0..a.reps {
        let mut b = Built::new(&scenario, seed)?;
        let end = b.end();
        let (watch, cpu) = (Stopwatch::start(), thread_cpu_ns());
        let _ = b.sim.run_until(end, &mut NoRecorder);
        let (p, p_cpu) = (watch.seconds(), thread_cpu_ns().zip(cpu).map(|(b, a)| b - a));
        let mut t = Built::new(&scenario, seed)?;
        let (watch, cpu) = (Stopwatch::start(), thread_cpu_ns());
        let _ = crate::trace::run_traced(&mut t, &text, end, &a.out, options)?;
        let (q, q_cpu) = (watch.seconds(), thread_cpu_ns().zip(cpu).map(|(b, a)| b - a));
        if b.sim.fingerprint() != t.sim.fingerprint() {
            bail!("the traced run ended in another fingerprint: the benchmark would compare different work");
        }
        events = t.sim.stats().delivered;
        let cpu = |ns: Option<u64>| ns.map_or("na".to_owned(), |ns| format!("{:.4}", ns as f64 * 1e-9));
        writeln!(
            err,
            "rep {rep}: untraced {p:.4} s (cpu {}), traced {q:.4} s (cpu {}), ratio {:.3}",
            cpu(p_cpu),
            cpu(q_cpu),
            q / p
        )?;
        plain.push(p);
        traced.push(q);
        ratio.push(q / p);
        if let (Some(p_cpu), Some(q_cpu)) = (p_cpu, q_cpu) {
            cpu_ratio.push(q_cpu as f64 / p_cpu.max(1) as f64);
        }
    }
    let bytes = std::fs::read(&a.out)?;
    let summary = mcap::Summary::read(&bytes)?.ok_or_else(|| anyhow::anyhow!("the trace has no summary"))?;
    let raw: u64 = summary.chunk_indexes.iter().map(|c| c.uncompressed_size).sum();
    let mut by_topic: std::collections::BTreeMap<String, u64> = std::collections::BTreeMap::new();
    if let Some(stats) = &summary.stats {
        for (id, n) in &stats.channel_message_counts {
            let topic = summary.channels.get(id).map_or("?".to_owned(), |c| c.topic.clone());
            let topic = if topic.starts_with("/airship/") {
                topic.rsplit('/').next().map_or(topic.clone(), |k| format!("/airship/*/{k}"))
            } else {
                topic
            };
            *by_topic.entry(topic).or_default() += n;
        }
    }
    let topics: Vec<String> = by_topic.iter().map(|(t, n)| format!("{t}={n}")).collect();
    writeln!(
        out,
        "trace detail: trace_events={} reps={} untraced_s={:.4} traced_s={:.4} uncompressed_bytes={raw} chunks={} messages: {}",
        a.trace_events.name(),
        a.reps,
        median(&plain),
        median(&traced),
        summary.chunk_indexes.len(),
        topics.join(" ")
    )?;
    writeln!(
        out,
        "trace scenario={name} seed={seed} events={events} ratio={:.3} cpu_ratio={} bytes={} same_fingerprint=yes",
        median(&ratio),
        if cpu_ratio.is_empty() { "na".to_owned() } else { format!("{:.3}", median(&cpu_ratio)) },
        bytes.len()
    )?;
    Ok(())
}
