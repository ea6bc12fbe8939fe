//! Exit codes (DESIGN.md, Errors and exit codes) and the error kinds that select them.
//!
//! `0` success · `1` anything else · `2` usage · `3` bad input file · `4` run aborted ·
//! `5` replay diverged. A panic (101) is always a bug.

use std::fmt;

/// Success.
pub const OK: i32 = 0;
/// An error not covered below.
pub const OTHER: i32 = 1;
/// Bad command line (clap's own code).
pub const USAGE: i32 = 2;
/// A scenario or trace that cannot be read or does not validate.
pub const BAD_INPUT: i32 = 3;
/// The run stopped with an error (non-finite state, event in the past, zero-delay loop).
pub const RUN_ABORTED: i32 = 4;
/// A replay or diff found a divergence.
pub const DIVERGED: i32 = 5;

/// An input file that could not be read or parsed: exit 3.
#[derive(Debug)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// A replay or diff found a divergent event: exit 5.
#[derive(Debug)]
pub struct Diverged(pub String);

impl fmt::Display for Diverged {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Diverged {}

/// The exit code for an error from a command.
pub fn code_of(e: &anyhow::Error) -> i32 {
    if e.downcast_ref::<Diverged>().is_some() {
        DIVERGED
    } else if e.downcast_ref::<BadInput>().is_some() || e.downcast_ref::<models::ScenarioErrors>().is_some() {
        BAD_INPUT
    } else if e.downcast_ref::<engine::RunError>().is_some() {
        RUN_ABORTED
    } else if let Some(init) = e.downcast_ref::<engine::InitError>() {
        match init {
            engine::InitError::Run(_) => RUN_ABORTED,
            engine::InitError::DuplicateName(_)
            | engine::InitError::StreamCollision { .. }
            | engine::InitError::UnknownId(_)
            | engine::InitError::AlreadyInstalled(_)
            | engine::InitError::NotInstalled(_) => OTHER,
        }
    } else {
        OTHER
    }
}
