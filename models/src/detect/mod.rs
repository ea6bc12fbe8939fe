//! Cooperative fault detection (paper Section II-B): the abrupt detector DAFD (eqs. (4)–(7)),
//! the nonabrupt detector DNFD (eqs. (8)–(15)) and their thresholds.
//!
//! Every piece is plain math on samples; the onboard computer ([`crate::onboard`]) runs them in
//! the DETECT lane and acts on their verdicts in CONTROL. [`api`] is the detector interface the
//! shipped detectors (`proximity`, `dafd_detector`, `dnfd_detector`) and a user's implement.

pub mod api;
pub mod change;
pub mod config;
pub mod dafd;
pub mod dafd_detector;
pub mod dnfd;
pub mod dnfd_detector;
pub mod monitor;
pub mod proximity;
pub mod runtime;
pub mod slots;
pub mod threshold;
pub mod view;
