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

fn case_b() -> Scenario {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/case_b.ron")).unwrap();
    Scenario::parse(&text, "case_b.ron").unwrap()
}

/// case_b to 300 s (take-off, both faults, both detections, both re-attachments).
fn case_b_fingerprint(s: &Scenario, seed: u64, reverse_ties: bool) -> String {
    let mut built = Built::with_options(s, seed, reverse_ties).unwrap();
    built.sim.run_until(engine::SimTime::from_secs_f64(300.0).unwrap(), &mut NoRecorder).unwrap();
    built.sim.fingerprint().to_string()
}

/// Fingerprints of seeds 1..=100, on two threads (each run is single-threaded).
fn case_b_fingerprints() -> Vec<String> {
    let s = case_b();
    let seeds: Vec<u64> = (1..=100).collect();
    let halves: Vec<Vec<(u64, String)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = seeds
            .chunks(50)
            .map(|chunk| {
                let s = &s;
                scope.spawn(move || chunk.iter().map(|&k| (k, case_b_fingerprint(s, k, false))).collect())
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut all: Vec<(u64, String)> = halves.into_iter().flatten().collect();
    all.sort();
    all.into_iter().map(|(_, f)| f).collect()
}

/// Run as a child process by the test below: prints the 100 fingerprints.
#[test]
fn child_prints_case_b_fingerprints() {
    if std::env::var_os("IDCFD_DETERMINISM_CHILD").is_some() {
        #[allow(clippy::print_stdout)] // the parent test reads it
        {
            println!("FINGERPRINTS {}", case_b_fingerprints().join(","));
        }
    }
}

#[test]
fn case_b_100_seeds_twice_in_process_and_twice_in_separate_processes_agree() {
    let a = case_b_fingerprints();
    let b = case_b_fingerprints();
    assert_eq!(a, b, "in-process runs differ");
    let mut distinct = a.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), 100, "every seed is a different run");
    let exe = std::env::current_exe().unwrap();
    for _ in 0..2 {
        let out = std::process::Command::new(&exe)
            .args([
                "--exact",
                "determinism::child_prints_case_b_fingerprints",
                "--nocapture",
                "--test-threads",
                "1",
            ])
            .env("IDCFD_DETERMINISM_CHILD", "1")
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        // libtest prints the test's name on the same line, before its output.
        let line = text
            .lines()
            .find_map(|l| l.split_once("FINGERPRINTS ").map(|(_, f)| f))
            .unwrap_or_else(|| panic!("{text}"));
        let child: Vec<String> = line.split(',').map(str::to_owned).collect();
        assert_eq!(child, a, "a separate process gave other fingerprints");
    }
}

#[test]
fn the_check_can_fail_reversing_same_instant_ties_changes_the_fingerprint() {
    let s = case_b();
    let plain = case_b_fingerprint(&s, 1, false);
    let reversed = case_b_fingerprint(&s, 1, true);
    assert_ne!(plain, reversed, "reversing FIFO among equal (time, lane) must show in the fingerprint");
    // The switch is itself deterministic.
    assert_eq!(reversed, case_b_fingerprint(&s, 1, true));
}
