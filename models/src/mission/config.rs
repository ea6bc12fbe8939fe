//! The mission settings of a scenario (`world.Airships.mission`): the route graph, the threat
//! zones and red's hidden units, the game's probabilities (docs/model-reference.md §2.3 defaults), blue's
//! information and policy, and how losses happen (scripted, docs/model-reference.md A19, or drawn from the
//! attrition MDP).

use serde::{Deserialize, Serialize};

use super::belief::OnFaulty;
use super::game::{Content, Info, Policy, RedMoves};

/// The mission of an airship world: decisions over a route graph.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSpec {
    /// Waypoints of the route graph.
    pub nodes: Vec<NodeSpec>,
    /// Directed edges (from, to) by node name; the graph must be acyclic.
    pub edges: Vec<(String, String)>,
    /// Where every formation starts its route.
    pub base: String,
    /// One target per formation.
    pub targets: Vec<TargetSpec>,
    /// Threat zones, at most one per edge.
    pub zones: Vec<ZoneSpec>,
    /// Ground units hidden among the zones (default 2).
    #[serde(default = "two")]
    pub units: u32,
    /// Decoys hidden among the zones (default 1).
    #[serde(default = "one")]
    pub decoys: u32,
    /// Shots of each unit (default 1).
    #[serde(default = "one")]
    pub shots_per_unit: u32,
    /// m_p (default 2).
    #[serde(default = "two")]
    pub munitions_per_vehicle: u32,
    /// Kill probability per vehicle of an engagement, where a zone does not give its own
    /// (default 0.25).
    #[serde(default = "p_kill")]
    pub p_kill: f64,
    /// Probability that one munition clears a zone (default 0.5).
    #[serde(default = "half")]
    pub p_suppress: f64,
    /// Whether formations may split (default true).
    #[serde(default = "yes")]
    pub splits: bool,
    /// Classification likelihoods (default docs/model-reference.md §2.3).
    #[serde(default)]
    pub reports: ReportSpec,
    /// A group reports on the zones whose centre is this close to the node it reaches, m
    /// (default 60).
    #[serde(default = "report_range")]
    pub report_range_m: f64,
    /// What blue knows (default Perfect: case A).
    #[serde(default = "perfect")]
    pub info: Info,
    /// Blue's policy (default Rollout).
    #[serde(default = "rollout")]
    pub policy: Policy,
    /// What each zone holds; left out: drawn from the seed. When red moves: at t = 0.
    #[serde(default)]
    pub truth: Option<Vec<Content>>,
    /// How red's configuration moves between decision epochs (default Static: it never does).
    #[serde(default)]
    pub red_moves: RedMoves,
    /// How vehicles are lost.
    pub losses: LossesSpec,
    /// What becomes of a vehicle a DAFD or DNFD alarm names (default CountAsLost: the paper's
    /// N^v counts healthy vehicles only).
    #[serde(default = "count_as_lost")]
    pub on_faulty: OnFaulty,
    /// Speed of the leaders along their routes, m/s (default 0.8).
    #[serde(default = "speed")]
    pub speed_mps: f64,
    /// When the formations leave, s (default 15).
    #[serde(default = "start")]
    pub start_s: f64,
}

/// A waypoint.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    /// Its name (unique).
    pub name: String,
    /// Position (x, y), m.
    pub at_m: (f64, f64),
}

/// A formation's target.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Formation id.
    pub formation: u32,
    /// Node name.
    pub node: String,
}

/// A threat zone.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ZoneSpec {
    /// The edge (from, to) it lies on; its centre is the edge's midpoint.
    pub edge: (String, String),
    /// R_T, m (default 8).
    #[serde(default = "radius")]
    pub radius_m: f64,
    /// Kill probability of a unit here (default: the mission's `p_kill`).
    #[serde(default)]
    pub p_kill: Option<f64>,
}

/// Likelihood rows (P(report unit | content), P(report none | content)); each must sum to 1.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReportSpec {
    /// Given an empty zone (default (0.05, 0.95)).
    pub empty: (f64, f64),
    /// Given a decoy (default (0.3, 0.7)).
    pub decoy: (f64, f64),
    /// Given a unit (default (0.8, 0.2)).
    pub unit: (f64, f64),
}

impl Default for ReportSpec {
    fn default() -> ReportSpec {
        ReportSpec { empty: (0.05, 0.95), decoy: (0.3, 0.7), unit: (0.8, 0.2) }
    }
}

/// How vehicles are lost.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
pub enum LossesSpec {
    /// Hits at fixed times on fixed formations, the victim drawn uniformly among its healthy
    /// members (docs/model-reference.md A19); the game's own attrition is off.
    Scripted(Vec<HitSpec>),
    /// Losses drawn from the attrition MDP when a group crosses a zone whose unit engages.
    Markov,
}

/// A scripted hit.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HitSpec {
    /// When, s.
    pub at_s: f64,
    /// The formation hit.
    pub formation: u32,
}

fn one() -> u32 {
    1
}
fn two() -> u32 {
    2
}
fn p_kill() -> f64 {
    0.25
}
fn half() -> f64 {
    0.5
}
fn yes() -> bool {
    true
}
fn report_range() -> f64 {
    60.0
}
fn perfect() -> Info {
    Info::Perfect
}
fn count_as_lost() -> OnFaulty {
    OnFaulty::CountAsLost
}
fn rollout() -> Policy {
    Policy::Rollout
}
fn speed() -> f64 {
    0.8
}
fn start() -> f64 {
    15.0
}
fn radius() -> f64 {
    8.0
}
