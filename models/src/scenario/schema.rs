//! The RON schema of a scenario file: plain data, exactly as written by the user.
//!
//! Every struct and enum has `deny_unknown_fields`; enums are externally tagged. Field names
//! carry units. Defaults, where a field may be omitted, are named on the field.

use serde::Deserialize;

/// The top level of a scenario file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name shown in summaries and traces.
    pub name: String,
    /// Master seed (default 1); `idcfd run --seed` overrides it.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Simulated time span, s (> 0).
    pub duration_s: f64,
    /// What is simulated.
    pub world: WorldSpec,
}

fn default_seed() -> u64 {
    1
}

/// What a scenario simulates.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum WorldSpec {
    /// The PHOLD benchmark: `lps` logical processes exchanging hold events.
    Phold {
        /// Logical processes, ≥ 1.
        lps: u32,
        /// Events each LP starts with, ≥ 1.
        init_events: u32,
        /// Probability in [0, 1] that a new event goes to a random LP.
        remote_prob: f64,
        /// Mean exponential time increment, s (> 0).
        mean_increment_s: f64,
    },
}
