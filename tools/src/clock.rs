//! The wall clock, for the `wall_s`, `realtime_factor` and benchmark figures only.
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
