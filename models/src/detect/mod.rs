//! Cooperative fault detection (paper Section II-B): the abrupt detector DAFD (eqs. (4)–(7)),
//! the nonabrupt detector DNFD (eqs. (8)–(15)) and their thresholds.
//!
//! Every piece is plain math on samples; the onboard computer ([`crate::onboard`]) runs them in
//! the DETECT lane and acts on their verdicts in CONTROL.

pub mod change;
pub mod config;
pub mod dafd;
pub mod dnfd;
pub mod monitor;
pub mod runtime;
pub mod threshold;
pub mod view;
