//! The deterministic part of a run summary (DESIGN.md, the `--json` contract).
//!
//! Wall-clock figures are added by `tools` and never enter the fingerprint.

use serde::Serialize;

/// What a finished run reports, independent of the machine it ran on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Master seed.
    pub seed: u64,
    /// Simulated time reached, s.
    pub sim_time_s: f64,
    /// Events delivered.
    pub events: u64,
    /// Final fingerprint, 16 hex digits.
    pub fingerprint: String,
    /// What was simulated (`"phold"`, later `"airships"`).
    pub world: &'static str,
}
