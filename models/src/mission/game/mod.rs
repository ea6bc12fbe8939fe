//! The blue–red stochastic game of paper Section II-C, eq. (16), in the reading of docs/model-reference.md
//! §2.2–2.3 (decision A18).
//!
//! - **Route graph**: a directed acyclic graph of waypoints from a base to one target per
//!   formation; threat zones lie on edges (at most one per edge).
//! - **Red configurations**: every assignment of `units` ground units, `decoys` decoys and empty
//!   zones to the K zones, enumerated in lexicographic order of the content vector (zone 0 most
//!   significant, Empty < Decoy < Unit). Red knows its configuration; blue does not, except
//!   under perfect information.
//! - **Blue state** x: the groups (formation, node, healthy vehicles N, moved this round) and
//!   the shots left in each zone. Groups move one edge per turn, in list order, round by round;
//!   a decision epoch is a group's arrival at a node.
//! - **Blue action** of the moving group: the next edge; or, with N ≥ 2 and splits allowed, a
//!   split into a head of N − t and a tail of t vehicles on two different edges; each moving part
//!   may fire one munition at the zone of its edge first (U₂ of eq. (16)): with probability
//!   `p_suppress` the zone is cleared (its shots drop to 0; blue sees whether it was cleared, not
//!   what was there).
//! - **Red action** per crossing of a zone holding a unit with shots left: engage or hold. An
//!   engagement spends one shot (the cost that makes the choice matter: with free, unlimited
//!   shots red would always engage and eq. (16) would collapse to one player) and kills
//!   L ~ Binomial(N, p_kill) of the crossing group (Markov attrition).
//! - **Cost**: J of eq. (16) with the count N_{k−1} − N_k of losses (docs/model-reference.md §2.2), so that
//!   the munitions delivered are `−J = m_p · Σ survivors − Σ U₂`. Blue maximises what is
//!   delivered, red minimises it, red answering after seeing blue's move (the min–max order of
//!   eq. (16)).
//!
//! [`Solver`] is the exact dynamic programme of the configurations (one table for every unit
//! placement, keyed by the state and the units that can still engage from it);
//! [`Player`] holds the offline table of the most dangerous configuration and plays episodes
//! under the four policies of `idcfd game`.

mod def;
mod memo;
mod players;
mod red;
mod rules;
mod solver;

pub use def::{
    Action, FormationDef, Game, GameDef, GameError, Group, MAX_FORMATION_SIZE, MAX_FORMATIONS, MAX_NODES,
    MAX_SHOTS, MAX_VEHICLES, MAX_ZONES, Move, State, ZoneDef,
};
pub use players::{Detection, Info, Outcome, Player, Policy, Resolution, UnknownName};
pub use red::{Content, RedMoves};
pub use solver::Solver;
