//! `models`: every idcfd subsystem as an event-handling model, the scenario schema, and the
//! assembly of a scenario into a [`engine::Simulation`].
//!
//! Main types: [`Ev`] (the closed event enum, with [`lanes`]), [`Scenario`] (a validated
//! scenario file, errors as [`ScenarioErrors`]), [`Built`] (a wired simulation) and
//! [`RunSummary`]. Pure math lives in plain functions next to the model that uses it.
//! No I/O: no files, no clock, no threads, no global random numbers.

pub mod airship;
pub mod assemble;
pub mod contact;
pub mod detect;
pub mod event;
pub mod faults;
pub mod formation;
pub mod geom;
pub mod mission;
pub mod network;
pub mod onboard;
pub mod ordered;
pub mod ph;
pub mod phold;
pub mod plant;
pub mod reference;
pub mod scenario;
pub mod sensors;
pub mod summary;

pub use assemble::Built;
pub use event::{Ev, lanes};
pub use scenario::{Scenario, ScenarioError, ScenarioErrors, World};
pub use summary::RunSummary;
