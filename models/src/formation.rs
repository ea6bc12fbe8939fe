//! A vehicle's place in its formation, as guidance and the detectors see it: whom it follows
//! and with which offsets (eq. (2)), or which reference it leads along.
//!
//! Plain data built by the scenario layer and read by the onboard computer and its monitor;
//! vehicles are named by index (0-based, scenario order).

use crate::reference::Reference;

/// A vehicle this one follows, with the geometry of eq. (2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowEdge {
    /// Index of the followed vehicle.
    pub vehicle: u32,
    /// ρ*, m.
    pub range_m: f64,
    /// λ*, rad (line of sight from the heading).
    pub los_rad: f64,
}

/// What a vehicle's guidance does.
#[derive(Clone, Debug, PartialEq)]
pub enum Role {
    /// Tracks a reference with the leader law.
    Leader(Reference),
    /// Keeps its offsets to the vehicles it follows (eq. (2)).
    Follower(Vec<FollowEdge>),
}
