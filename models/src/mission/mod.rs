//! Mission decisions (paper Section II-C): the blue–red stochastic game, its exact DP lookup
//! table, the one-step rollout over a recursive Bayesian filter, and the mission model that
//! plays them in the engine (lane DECISION).

pub mod bayes;
pub mod config;
pub mod game;
pub mod model;
