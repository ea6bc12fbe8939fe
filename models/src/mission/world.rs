//! The validated mission the [`super::model::MissionCore`] is built from: the game, the route
//! graph's geometry, the formations in game order, blue's information and policy, and how
//! vehicles are lost. Positions in m, speeds in m/s, times in s unless typed.

use engine::SimDuration;

use super::belief::OnFaulty;
use super::game::{Game, Info, Policy};

/// A formation as the mission sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionFormation {
    /// Formation id.
    pub id: u32,
    /// Vehicle indices in chain order (leader first; each follows the one before).
    pub members: Vec<u32>,
    /// Target node.
    pub target: usize,
}

/// How losses happen, validated.
#[derive(Clone, Debug, PartialEq)]
pub enum Losses {
    /// (time, formation index) of each hit.
    Scripted(Vec<(SimDuration, usize)>),
    /// From the attrition MDP.
    Markov,
}

/// A validated mission.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionWorld {
    /// The game.
    pub game: Game,
    /// Node names and positions, m.
    pub nodes: Vec<(String, [f64; 2])>,
    /// Zone centres (the midpoint of their edge) and radii, m.
    pub zones: Vec<([f64; 2], f64)>,
    /// The formations, in game order.
    pub formations: Vec<MissionFormation>,
    /// What blue knows.
    pub info: Info,
    /// Blue's policy.
    pub policy: Policy,
    /// The true configuration (index into the game's), if the file fixes it.
    pub truth: Option<usize>,
    /// How losses happen.
    pub losses: Losses,
    /// What becomes of a vehicle a DAFD or DNFD alarm names.
    pub on_faulty: OnFaulty,
    /// Leader speed, m/s.
    pub speed_mps: f64,
    /// Departure time, s.
    pub start_s: f64,
}
