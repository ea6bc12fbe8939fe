//! Mission decisions (paper Section II-C): the blue–red stochastic game, its exact DP lookup
//! table, the one-step rollout over a recursive Bayesian filter, and the mission model that
//! plays them in the engine (lane DECISION).
//!
//! Dependencies run one way: `bayes` ← `game` ← `world` ← `model`; `config` (the RON schema)
//! names the game's enums. Nothing here imports `crate::scenario`: the scenario layer parses
//! `config`, validates it and builds a [`world::MissionWorld`].

pub mod bayes;
pub mod config;
pub mod game;
pub mod model;
pub mod world;
