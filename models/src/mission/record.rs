//! What the mission model records of its groups: each group's track, every decision and why it
//! was taken, every engagement. Times in s; nodes and zones are indices into the game's.

use crate::ph::Pose;

/// One group's track.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Formation (index into the mission's).
    pub formation: usize,
    /// The members the mission believes usable (what the game state counts), chain order.
    pub members: Vec<u32>,
    /// The node its current leg ends at (the base before the first epoch).
    pub node: usize,
    /// Nodes visited, from the base.
    pub route: Vec<usize>,
    /// Where and how the current leg ends.
    pub end: Pose,
    /// When it reached its target, s.
    pub reached_target_s: Option<f64>,
}

/// One decision, for the summary.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// When, s.
    pub time_s: f64,
    /// Formation id.
    pub formation: u32,
    /// The node it is taken at.
    pub node: usize,
    /// The next nodes: one, or two after a split (head first).
    pub next: Vec<usize>,
    /// Vehicles in each part.
    pub sizes: Vec<u8>,
    /// Munitions fired.
    pub fired: u32,
    /// Why it was taken.
    pub reason: DecisionReason,
}

/// Why a decision was taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecisionReason {
    /// A decision epoch: the group's leg ended at its node.
    Arrival,
    /// Re-derived after an alarm took a vehicle out of the group (the group's next choice,
    /// applied on arrival where it is computed again with what was learnt).
    Loss,
    /// An action imposed through `MissionCore::overrides`.
    Override,
}

impl DecisionReason {
    /// Its name in summaries: `"arrival"`, `"loss"` or `"override"`.
    pub fn name(self) -> &'static str {
        match self {
            DecisionReason::Arrival => "arrival",
            DecisionReason::Loss => "loss",
            DecisionReason::Override => "override",
        }
    }
}

/// One engagement by a ground unit (attrition MDP only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Engagement {
    /// When the group passes the zone, s.
    pub time_s: f64,
    /// The zone (index in the game).
    pub zone: usize,
    /// The formation engaged (index into the mission's).
    pub formation: usize,
    /// Vehicles hit.
    pub hit: u8,
}
