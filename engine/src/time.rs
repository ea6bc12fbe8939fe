//! Simulation time: integer nanoseconds since scenario start.
//!
//! Invariants: time never goes backwards within a run; all arithmetic is checked, and the
//! panicking operators (`+`, `-`, `*`) are for values the caller has already validated (periods
//! checked at scenario load). Floats appear only at the edges (`from_secs_f64`, `as_secs_f64`).

use std::fmt;
use std::ops::{Add, Mul, Sub};

/// Nanoseconds per second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// An instant: nanoseconds since the scenario start (t = 0).
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Debug)]
pub struct SimTime(u64);

/// A span of simulation time, in nanoseconds.
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Debug)]
pub struct SimDuration(u64);

/// Why a float could not become a time or a duration.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum TimeError {
    /// NaN or infinite.
    NotFinite(f64),
    /// Below zero.
    Negative(f64),
    /// More nanoseconds than a `u64` holds (about 584 years).
    Overflow(f64),
}

impl fmt::Display for TimeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TimeError::NotFinite(x) => write!(f, "time must be finite, got {x}"),
            TimeError::Negative(x) => write!(f, "time must not be negative, got {x} s"),
            TimeError::Overflow(x) => write!(f, "time {x} s does not fit in u64 nanoseconds"),
        }
    }
}

impl std::error::Error for TimeError {}

/// Rounds seconds to the nearest nanosecond, rejecting what `u64` ns cannot hold.
fn secs_f64_to_ns(secs: f64) -> Result<u64, TimeError> {
    if !secs.is_finite() {
        return Err(TimeError::NotFinite(secs));
    }
    if secs < 0.0 {
        return Err(TimeError::Negative(secs));
    }
    let ns = (secs * NS_PER_S as f64).round();
    // `u64::MAX as f64` rounds up to exactly 2^64; anything at or above it does not fit.
    if ns >= u64::MAX as f64 {
        return Err(TimeError::Overflow(secs));
    }
    Ok(ns as u64)
}

/// Writes `ns` as seconds with up to nine decimals, trailing zeros trimmed: `1.5 s`, `0 s`.
fn fmt_ns_as_secs(ns: u64, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    let whole = ns / NS_PER_S;
    let frac = ns % NS_PER_S;
    if frac == 0 {
        write!(f, "{whole} s")
    } else {
        let digits = format!("{frac:09}");
        write!(f, "{whole}.{} s", digits.trim_end_matches('0'))
    }
}

impl SimTime {
    /// The scenario start.
    pub const ZERO: SimTime = SimTime(0);
    /// The largest representable instant; used as "never".
    pub const MAX: SimTime = SimTime(u64::MAX);

    /// The instant `ns` nanoseconds after the start.
    pub const fn from_ns(ns: u64) -> SimTime {
        SimTime(ns)
    }

    /// Nanoseconds since the start.
    pub const fn as_ns(self) -> u64 {
        self.0
    }

    /// The instant `secs` seconds after the start, rounded to the nearest nanosecond.
    pub fn from_secs_f64(secs: f64) -> Result<SimTime, TimeError> {
        secs_f64_to_ns(secs).map(SimTime)
    }

    /// Seconds since the start, for reports and physics (never for ordering).
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 / NS_PER_S as f64
    }

    /// `self + d`, or `None` on overflow.
    pub const fn checked_add(self, d: SimDuration) -> Option<SimTime> {
        match self.0.checked_add(d.0) {
            Some(ns) => Some(SimTime(ns)),
            None => None,
        }
    }

    /// The span from `earlier` to `self`, or `None` if `earlier` is later.
    pub const fn checked_since(self, earlier: SimTime) -> Option<SimDuration> {
        match self.0.checked_sub(earlier.0) {
            Some(ns) => Some(SimDuration(ns)),
            None => None,
        }
    }
}

impl SimDuration {
    /// No time at all.
    pub const ZERO: SimDuration = SimDuration(0);

    /// `ns` nanoseconds.
    pub const fn from_ns(ns: u64) -> SimDuration {
        SimDuration(ns)
    }

    /// `us` microseconds, or `None` on overflow.
    pub const fn from_us(us: u64) -> Option<SimDuration> {
        match us.checked_mul(1_000) {
            Some(ns) => Some(SimDuration(ns)),
            None => None,
        }
    }

    /// `ms` milliseconds, or `None` on overflow.
    pub const fn from_ms(ms: u64) -> Option<SimDuration> {
        match ms.checked_mul(1_000_000) {
            Some(ns) => Some(SimDuration(ns)),
            None => None,
        }
    }

    /// `s` whole seconds, or `None` on overflow.
    pub const fn from_secs(s: u64) -> Option<SimDuration> {
        match s.checked_mul(NS_PER_S) {
            Some(ns) => Some(SimDuration(ns)),
            None => None,
        }
    }

    /// `secs` seconds rounded to the nearest nanosecond.
    pub fn from_secs_f64(secs: f64) -> Result<SimDuration, TimeError> {
        secs_f64_to_ns(secs).map(SimDuration)
    }

    /// The span in nanoseconds.
    pub const fn as_ns(self) -> u64 {
        self.0
    }

    /// The span in seconds, for physics and reports.
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 / NS_PER_S as f64
    }

    /// `self + other`, or `None` on overflow.
    pub const fn checked_add(self, other: SimDuration) -> Option<SimDuration> {
        match self.0.checked_add(other.0) {
            Some(ns) => Some(SimDuration(ns)),
            None => None,
        }
    }

    /// `self * k`, or `None` on overflow.
    pub const fn checked_mul(self, k: u64) -> Option<SimDuration> {
        match self.0.checked_mul(k) {
            Some(ns) => Some(SimDuration(ns)),
            None => None,
        }
    }

    /// Whether `other` is a whole multiple of `self` (a period dividing another); false for zero.
    pub const fn divides(self, other: SimDuration) -> bool {
        self.0 != 0 && other.0.is_multiple_of(self.0)
    }
}

impl Add<SimDuration> for SimTime {
    type Output = SimTime;
    /// Panics on overflow: use [`SimTime::checked_add`] for unvalidated input.
    fn add(self, d: SimDuration) -> SimTime {
        match self.checked_add(d) {
            Some(t) => t,
            None => panic!("SimTime overflow: {self} + {d}"),
        }
    }
}

impl Sub<SimTime> for SimTime {
    type Output = SimDuration;
    /// Panics if `earlier` is later than `self`.
    fn sub(self, earlier: SimTime) -> SimDuration {
        match self.checked_since(earlier) {
            Some(d) => d,
            None => panic!("SimTime underflow: {self} - {earlier}"),
        }
    }
}

impl Add for SimDuration {
    type Output = SimDuration;
    /// Panics on overflow.
    fn add(self, other: SimDuration) -> SimDuration {
        match self.checked_add(other) {
            Some(d) => d,
            None => panic!("SimDuration overflow: {self} + {other}"),
        }
    }
}

impl Mul<u64> for SimDuration {
    type Output = SimDuration;
    /// Panics on overflow.
    fn mul(self, k: u64) -> SimDuration {
        match self.checked_mul(k) {
            Some(d) => d,
            None => panic!("SimDuration overflow: {self} * {k}"),
        }
    }
}

impl fmt::Display for SimTime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("t=")?;
        fmt_ns_as_secs(self.0, f)
    }
}

impl fmt::Display for SimDuration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt_ns_as_secs(self.0, f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_is_seconds_with_trimmed_decimals() {
        assert_eq!(SimTime::from_ns(1_500_000_000).to_string(), "t=1.5 s");
        assert_eq!(SimTime::ZERO.to_string(), "t=0 s");
        assert_eq!(SimDuration::from_ns(1).to_string(), "0.000000001 s");
        assert_eq!(SimDuration::from_ms(100).unwrap().to_string(), "0.1 s");
    }

    #[test]
    fn float_conversion_rounds_and_rejects_bad_values() {
        assert_eq!(SimDuration::from_secs_f64(0.1).unwrap().as_ns(), 100_000_000);
        assert_eq!(SimTime::from_secs_f64(2.5e-9).unwrap().as_ns(), 3);
        assert!(matches!(SimTime::from_secs_f64(f64::NAN), Err(TimeError::NotFinite(_))));
        assert!(matches!(SimTime::from_secs_f64(-1.0), Err(TimeError::Negative(_))));
        assert!(matches!(SimTime::from_secs_f64(1e12), Err(TimeError::Overflow(_))));
    }

    #[test]
    fn checked_arithmetic_reports_overflow() {
        assert_eq!(SimTime::MAX.checked_add(SimDuration::from_ns(1)), None);
        assert_eq!(SimTime::ZERO.checked_since(SimTime::from_ns(1)), None);
        assert_eq!(SimDuration::from_secs(u64::MAX), None);
        assert!(SimDuration::from_ms(10).unwrap().divides(SimDuration::from_ms(100).unwrap()));
        assert!(!SimDuration::from_ms(30).unwrap().divides(SimDuration::from_ms(100).unwrap()));
        assert!(!SimDuration::ZERO.divides(SimDuration::from_ms(100).unwrap()));
    }

    #[test]
    #[should_panic(expected = "SimTime overflow")]
    fn panicking_add_names_the_overflow() {
        let _ = SimTime::MAX + SimDuration::from_ns(1);
    }
}
