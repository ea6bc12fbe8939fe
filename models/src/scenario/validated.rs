//! The validated scenario: typed parameters for every model, built once from the file.

use engine::SimDuration;

use super::airships::AirshipWorld;
use crate::phold::PholdParams;

/// What a scenario simulates.
#[derive(Clone, Debug, PartialEq)]
pub enum World {
    /// The PHOLD benchmark.
    Phold(PholdParams),
    /// Airship formations.
    Airships(Box<AirshipWorld>),
}

/// A validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Scenario name, for summaries and traces.
    pub name: String,
    /// Master seed used unless the command line gives another.
    pub seed: u64,
    /// Simulated time span.
    pub duration: SimDuration,
    /// What is simulated.
    pub world: World,
}
