//! Pythagorean-hodograph trajectories (docs/model-reference.md §4): the PH quintic, paths through poses,
//! flyability, and the constant-speed time law.

pub mod complex;
pub mod path;
pub mod quintic;
pub mod threat;

pub use complex::C64;
pub use path::{PhError, PhPath, PhReference, Tangents, rounded_square};
pub use quintic::{PhQuintic, Pose, hermite, hermite_solutions, select};
pub use threat::{AvoidError, Avoidance, Threat, ThreatEvent, avoid_path, avoid_segment, clearance};
