//! Mission decisions (paper Section II-C): the blue–red stochastic game, its exact DP lookup
//! table, the one-step rollout over a recursive Bayesian filter, and the mission model that
//! plays them in the engine (lane DECISION).
//!
//! Dependencies run one way: `bayes` ← `game` ← `world` ← `model`; `belief` (what the mission
//! knows of its vehicles, from their alarms) ← `world`; `record` (tracks, decisions,
//! engagements) ← `model` ← `summary` (the mission part of a run summary); `config` (the RON schema) names the enums of `game` and `belief`.
//! Nothing here imports `crate::scenario`: the scenario layer parses
//! `config`, validates it and builds a [`world::MissionWorld`].

pub mod bayes;
pub mod belief;
pub mod config;
pub mod game;
pub mod model;
pub mod record;
pub mod summary;
pub mod world;
