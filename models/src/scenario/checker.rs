//! The validation collector: every problem of a file with its field path, up to
//! [`ERRORS_MAX`], and the checks of ranges that every section shares.

use engine::SimDuration;

use super::error::{ERRORS_MAX, ErrorKind, ScenarioError};

/// Collects errors by field path, up to [`ERRORS_MAX`].
#[derive(Debug, Default)]
pub(crate) struct Checker {
    errors: Vec<ScenarioError>,
}

impl Checker {
    /// Records a problem of kind [`ErrorKind::Invalid`] at `path`.
    pub(crate) fn fail(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.fail_as(ErrorKind::Invalid, path, message);
    }

    /// Records a number outside its allowed range at `path`.
    pub(crate) fn out_of_range(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.fail_as(ErrorKind::OutOfRange, path, message);
    }

    fn fail_as(&mut self, kind: ErrorKind, path: impl Into<String>, message: impl Into<String>) {
        if self.errors.len() < ERRORS_MAX {
            self.errors.push(ScenarioError {
                kind,
                path: path.into(),
                line_col: None,
                message: message.into(),
            });
        }
    }

    /// A finite value strictly above zero.
    pub(crate) fn positive(&mut self, path: &str, x: f64) {
        if !(x.is_finite() && x > 0.0) {
            self.out_of_range(path, format!("must be a finite number > 0, got {x}"));
        }
    }

    /// A finite value at or above zero.
    pub(crate) fn non_negative(&mut self, path: &str, x: f64) {
        if !(x.is_finite() && x >= 0.0) {
            self.out_of_range(path, format!("must be a finite number >= 0, got {x}"));
        }
    }

    /// A probability.
    pub(crate) fn probability(&mut self, path: &str, p: f64) {
        if !(0.0..=1.0).contains(&p) {
            self.out_of_range(path, format!("must be in [0, 1], got {p}"));
        }
    }

    /// A positive span of seconds that fits the nanosecond clock.
    pub(crate) fn duration_s(&mut self, path: &str, secs: f64) -> SimDuration {
        match SimDuration::from_secs_f64(secs) {
            Ok(d) if d > SimDuration::ZERO => d,
            Ok(_) => {
                self.out_of_range(path, format!("must be > 0 s, got {secs}"));
                SimDuration::ZERO
            }
            Err(e) => {
                self.out_of_range(path, e.to_string());
                SimDuration::ZERO
            }
        }
    }

    pub(crate) fn error_count(&self) -> usize {
        self.errors.len()
    }

    pub(crate) fn finish<T>(self, value: T) -> Result<T, Vec<ScenarioError>> {
        if self.errors.is_empty() { Ok(value) } else { Err(self.errors) }
    }
}
