//! Errors of a scenario file: one [`ScenarioError`] per problem, with its kind, field path and
//! position, and the limits that bound what a file may ask for.

use std::fmt;

/// Largest scenario file accepted, in bytes: room for a string of
/// [`VEHICLES_MAX`](super::airships::VEHICLES_MAX) airships (about 67 bytes a vehicle, so a
/// 100 000-vehicle string is 6.7 MB), and still a bound on what one read may allocate.
pub const FILE_BYTES_MAX: usize = 16 << 20;

/// Deepest nesting the parser follows before it gives up with an error.
pub const NESTING_MAX: usize = 64;

/// Most errors reported for one file.
pub const ERRORS_MAX: usize = 50;

/// What kind of problem a [`ScenarioError`] is, for callers that must tell them apart without
/// reading the message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ErrorKind {
    /// The text is not a scenario: RON syntax, an unknown field or variant, a value of the wrong
    /// type (positioned by `line_col`).
    Syntax,
    /// The file is larger than [`FILE_BYTES_MAX`].
    TooLarge,
    /// A number outside its allowed range: not finite, not positive, not a probability, a
    /// duration the nanosecond clock cannot hold.
    OutOfRange,
    /// Anything else validation rejects: ids that do not exist, graphs that do not close,
    /// settings that contradict each other.
    Invalid,
}

/// One problem in a scenario file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError {
    /// What kind of problem it is.
    pub kind: ErrorKind,
    /// Field path, such as `world.Phold.remote_prob`; for syntax errors, the field the parser
    /// stopped in, read from the text (empty at the top level).
    pub path: String,
    /// 1-based line and column, where the parser knows them.
    pub line_col: Option<(usize, usize)>,
    /// What is wrong, naming the ids involved.
    pub message: String,
}

/// Every problem found in one scenario file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioErrors {
    /// The file name the errors refer to.
    pub file: String,
    /// The problems, in file order for syntax errors, in schema order for validation errors.
    pub errors: Vec<ScenarioError>,
}

impl fmt::Display for ScenarioErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.errors.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            match (e.line_col, e.path.is_empty()) {
                (Some((l, c)), true) => write!(f, "{}:{l}:{c}: {}", self.file, e.message)?,
                (Some((l, c)), false) => {
                    write!(f, "{}:{l}:{c}: {}: {}", self.file, e.path, e.message)?;
                }
                (None, _) => write!(f, "{}: {}: {}", self.file, e.path, e.message)?,
            }
        }
        Ok(())
    }
}

impl std::error::Error for ScenarioErrors {}
