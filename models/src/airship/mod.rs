//! One airship: parameters, equations of motion, mixer, flight control, heading estimator.
//!
//! Pure functions and small filters; the event-handling models that use them are
//! [`crate::plant`] (the physical world) and [`crate::onboard`] (each vehicle's computer).

pub mod attitude;
pub mod control;
pub mod dispersion;
pub mod dynamics;
pub mod heading;
pub mod mixer;
pub mod params;
pub mod separation;
