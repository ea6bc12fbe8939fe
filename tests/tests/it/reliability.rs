//! Fuzzing under `cargo test` (proptest, fixed seeds) of the two parsers a user feeds files to,
//! and the trace damage sweep (docs/reliability.md).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use proptest::prelude::*;

use crate::idcfd;

fn case_b_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/case_b.ron")).unwrap()
}

/// string9 to 40 s with a trace: a small trace (several chunks) for the damage tests.
fn small_trace() -> Vec<u8> {
    static ONCE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let dir: PathBuf = std::env::temp_dir().join(format!("idcfd-rel-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("small.mcap");
        let s = format!("{}/../scenarios/case_b.ron", env!("CARGO_MANIFEST_DIR"));
        let (code, _, err) = idcfd(&["run", &s, "--until", "40", "--trace", p.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        std::fs::read(&p).unwrap()
    })
    .clone()
}

/// Tokens a fuzzed scenario is spliced with: RON syntax, numbers at the edges, ids, names.
const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "//",
    "/*",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-0.0",
    "0",
    "-1",
    "18446744073709551616",
    "4294967295",
    "Some(",
    "None",
    "true",
    "Airships(",
    "Phold(",
    "faults: [",
    "(vehicle: 2, motor: 1, kind: Float, onset_s: 1.0)",
    "detection: (",
    "dnfd: (n1: 0)",
    "units: 4,",
    "p_kill: 1.0",
    "splits: false,",
    "(\"T3\", \"base\"), ",
    "losses: Markov,",
    "\u{0}",
    "é",
    "🛩",
];

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, usize),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1usize..64).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(a, t)| Edit::Insert(a, t)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for e in edits {
        let n = s.len().max(1);
        match *e {
            Edit::Delete(a, k) => {
                let a = a % n;
                let b = (a + k).min(s.len());
                s.drain(a.min(s.len())..b);
            }
            Edit::Insert(a, t) => {
                let a = a % (s.len() + 1);
                for (i, c) in TOKENS[t].chars().enumerate() {
                    s.insert(a + i, c);
                }
            }
            Edit::Truncate(a) => s.truncate(a % n),
        }
    }
    s.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 1500,
        rng_seed: proptest::test_runner::RngSeed::Fixed(91),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Scenario parsing and validation never panic on an edited case_b: a scenario or an error
    /// whose message names the file.
    #[test]
    fn fuzz_scenario_parsing_never_panics(edits in proptest::collection::vec(edit(), 1..6)) {
        let text = apply(&case_b_text(), &edits);
        let r = catch_unwind(|| models::Scenario::parse(&text, "fuzz.ron").map_err(|e| e.to_string()));
        prop_assert!(r.is_ok(), "parse panicked");
        if let Ok(Err(msg)) = r {
            prop_assert!(msg.contains("fuzz.ron"), "{}", msg);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 200,
        rng_seed: proptest::test_runner::RngSeed::Fixed(93),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// An edited case A (the mission section included) parses to a scenario or an error naming
    /// the file; a scenario that validates builds (the game solved) and runs its first second
    /// without a panic.
    #[test]
    fn fuzz_mission_scenarios_never_panic(edits in proptest::collection::vec(edit(), 1..4)) {
        let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/case_a.ron")).unwrap();
        let text = apply(&base, &edits);
        let r = catch_unwind(|| match models::Scenario::parse(&text, "fuzz.ron") {
            Err(e) => Err(e.to_string()),
            Ok(s) => {
                let mut b = models::Built::new(&s, s.seed).map_err(|e| format!("fuzz.ron: {e}"))?;
                let t = engine::SimTime::ZERO + engine::SimDuration::from_ms(1000).unwrap();
                b.sim.run_until(t.min(b.end()), &mut engine::NoRecorder).map_err(|e| format!("fuzz.ron: {e}"))?;
                Ok(())
            }
        });
        prop_assert!(r.is_ok(), "parse, build or run panicked");
        if let Ok(Err(msg)) = r {
            prop_assert!(msg.contains("fuzz.ron"), "{}", msg);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 400,
        rng_seed: proptest::test_runner::RngSeed::Fixed(92),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Trace reading never panics on a damaged trace (bytes flipped, cut, spliced), and what it
    /// reads is a prefix of the true event log.
    #[test]
    fn fuzz_trace_reading_never_panics(
        flips in proptest::collection::vec((any::<usize>(), 1u8..=255), 0..8),
        cut in proptest::option::of(any::<usize>()),
        splice in proptest::option::of((any::<usize>(), any::<usize>(), 1usize..4096)),
    ) {
        let good = small_trace();
        let mut b = good.clone();
        for (at, x) in &flips {
            let n = b.len();
            b[at % n] ^= x;
        }
        if let Some((from, to, len)) = splice {
            let (from, to) = (from % b.len(), to % b.len());
            let piece: Vec<u8> = b[from..(from + len).min(b.len())].to_vec();
            b.splice(to..to, piece);
        }
        if let Some(c) = cut {
            let n = b.len();
            b.truncate(c % n);
        }
        let r = catch_unwind(AssertUnwindSafe(|| tools::trace::read_trace(&b, true)));
        prop_assert!(r.is_ok(), "read_trace panicked");
        if let Ok(t) = r {
            let whole = tools::trace::read_trace(&good, false);
            let n = t.events.len().min(whole.events.len());
            // Flipped bytes inside a chunk fail its CRC, so no read event can be altered.
            prop_assert!(t.events[..n] == whole.events[..n]);
            prop_assert!(b == good || t.damage.is_some(), "damage went unnoticed");
        }
    }
}

/// 200 cuts and 200 single-bit flips of a trace: each read stops with a typed error, never
/// panics, and keeps every event before the damage.
#[test]
fn trace_damage_sweep_200_cuts_and_200_bit_flips() {
    let good = small_trace();
    let whole = tools::trace::read_trace(&good, false);
    assert!(whole.damage.is_none(), "{:?}", whole.damage);
    assert!(whole.events.len() > 10_000);
    let mut last = 0usize;
    let (mut cut_errors, mut flip_errors) = (0, 0);
    for k in 0..200usize {
        let at = k * good.len() / 200;
        let t = catch_unwind(|| tools::trace::read_trace(&good[..at], false)).expect("no panic on a cut");
        assert!(t.damage.is_some(), "a cut at {at} of {} went unnoticed", good.len());
        cut_errors += 1;
        assert!(
            t.events[..] == whole.events[..t.events.len()],
            "cut at {at}: the events read are not a prefix"
        );
        assert!(t.events.len() >= last, "cut at {at}: a longer prefix read fewer events");
        last = t.events.len();
    }
    let mut rng = engine::Stream::new(7, "damage-sweep");
    for _ in 0..200 {
        let at = rng.below(good.len() as u64) as usize;
        let bit = rng.below(8) as u8;
        let mut b = good.clone();
        b[at] ^= 1 << bit;
        let t = catch_unwind(|| tools::trace::read_trace(&b, false)).expect("no panic on a bit flip");
        assert!(t.damage.is_some(), "a flip of bit {bit} at byte {at} went unnoticed");
        flip_errors += 1;
        assert!(t.events[..] == whole.events[..t.events.len()], "flip at {at}: an altered event was read");
    }
    assert_eq!((cut_errors, flip_errors), (200, 200));
}

/// Regression (found by `tools/fuzz.sh`): an attachment record too short for its own fields made
/// mcap's parser slice out of bounds; it is now a typed error.
#[test]
fn a_short_attachment_record_is_damage_not_a_panic() {
    let mut b = b"\x89MCAP0\r\n".to_vec();
    // Header record: profile "", library "".
    b.push(0x01);
    b.extend_from_slice(&8u64.to_le_bytes());
    b.extend_from_slice(&[0; 8]);
    // Attachment: log and create time, name "a", media type "", a data length of 0, then 2 of
    // the CRC's 4 bytes.
    let mut body = Vec::new();
    body.extend_from_slice(&[0; 16]);
    body.extend_from_slice(&1u32.to_le_bytes());
    body.push(b'a');
    body.extend_from_slice(&0u32.to_le_bytes());
    body.extend_from_slice(&0u64.to_le_bytes());
    body.extend_from_slice(&[0; 2]);
    b.push(0x09);
    b.extend_from_slice(&(body.len() as u64).to_le_bytes());
    b.extend_from_slice(&body);
    let t = catch_unwind(|| tools::trace::read_trace(&b, false)).expect("no panic");
    assert_eq!(t.damage.as_deref(), Some("an attachment record shorter than its own fields"));
}
