//! The wall clock, for the `wall_s`, `realtime_factor` and benchmark figures only, and the
//! thread's CPU time, for benchmarks.
//!
//! This is the one place the workspace reads a clock (clippy bans `Instant::now` elsewhere);
//! nothing measured here enters a simulation, an event or a fingerprint.

use std::time::Instant;

/// A started stopwatch.
#[derive(Clone, Copy, Debug)]
pub struct Stopwatch(Instant);

impl Stopwatch {
    /// Starts measuring now.
    #[allow(clippy::disallowed_methods)] // wall-clock figures for reports only
    pub fn start() -> Stopwatch {
        Stopwatch(Instant::now())
    }

    /// Seconds since the start.
    pub fn seconds(self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

/// CPU time the calling thread has run, ns: the first field of Linux's
/// `/proc/thread-self/schedstat`; None where that cannot be read. On a shared machine a run's
/// wall time also counts the time others held the core, its CPU time does not.
pub fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}
