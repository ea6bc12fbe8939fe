//! Same binary, scenario and seed give the same fingerprint; another seed gives another.

use engine::{Fingerprint, NoRecorder};
use models::phold::PholdParams;
use models::{Built, Scenario};

fn phold_small() -> Scenario {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/phold_small.ron"))
        .unwrap();
    Scenario::parse(&text, "phold_small.ron").unwrap()
}

fn fingerprint(scenario: &Scenario, seed: u64) -> (Fingerprint, u64) {
    let mut built = Built::new(scenario, seed).unwrap();
    let end = built.end();
    let stats = built.sim.run_until(end, &mut NoRecorder).unwrap();
    (built.sim.fingerprint(), stats.delivered)
}

#[test]
fn same_seed_twice_gives_the_same_fingerprint_and_another_seed_another() {
    let s = phold_small();
    let (a, events) = fingerprint(&s, 1);
    let (b, _) = fingerprint(&s, 1);
    let (c, _) = fingerprint(&s, 2);
    assert!(events > 10_000, "the scenario must do real work, did {events} events");
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn phold_small_fingerprint_is_pinned() {
    // A change here means every run changed: the kernel order, an encoding or a sampler.
    let (f, events) = fingerprint(&phold_small(), 1);
    crate::golden!("phold_small_fingerprint", format!("seed 1: events={events} fingerprint={f}"));
}

#[test]
fn bench_bare_heap_does_the_same_work_as_the_engine() {
    // The benchmark's ratio is only meaningful if both sides handle the same events.
    let p = PholdParams { lps: 50, init_events: 8, remote_prob: 0.9, mean_increment_ns: 1e9 };
    let (engine, engine_counts, _) = tools::bench::phold_engine(&p, 20_000, 7).unwrap();
    let (heap, heap_counts) = tools::bench::phold_heap(&p, 20_000, 7);
    assert_eq!(engine.end_ns, heap.end_ns);
    assert_eq!(engine_counts, heap_counts);
    assert_eq!(engine_counts.iter().sum::<u64>(), 20_000);
}
