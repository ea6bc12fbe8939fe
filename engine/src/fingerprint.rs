//! The run fingerprint: a hash chain over the canonical bytes of every delivered event.
//!
//! The algorithm is documented on [`Fingerprint`], where the crate's readers see it; a change to
//! it is a change of every pinned fingerprint.

use std::fmt;

/// A fingerprint value, shown as 16 lower-case hex digits.
///
/// Algorithm (version 1), fixed so that a fingerprint can be recomputed from a trace:
/// - `f₀ = XXH3-64(b"idcfd fingerprint v1", seed 0)`;
/// - for the k-th delivered event, its record is the little-endian bytes of
///   `time_ns: u64 | lane: u8 | seq: u64 | target: u32`, followed by the event's own
///   [`Event::encode`](crate::Event::encode) bytes (its variant tag, then its payload with every
///   float as `to_bits()`);
/// - `f_k = XXH3-64(record_k, seed f_{k-1})`.
///
/// The chain makes every prefix of a run comparable: two runs agree up to event k exactly when
/// their `f_k` agree (up to a 2⁻⁶⁴ collision).
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Fingerprint(pub u64);

impl Fingerprint {
    /// The fingerprint of a run that has delivered no event.
    pub fn initial() -> Fingerprint {
        Fingerprint(xxhash_rust::xxh3::xxh3_64(b"idcfd fingerprint v1"))
    }

    /// The next link of the chain after the event whose canonical record is `record`.
    #[inline]
    pub fn chain(self, record: &[u8]) -> Fingerprint {
        Fingerprint(xxhash_rust::xxh3::xxh3_64_with_seed(record, self.0))
    }

    /// Parses 16 hex digits, as printed; `None` for any other text.
    pub fn from_hex(s: &str) -> Option<Fingerprint> {
        if s.len() != 16 {
            return None;
        }
        u64::from_str_radix(s, 16).ok().map(Fingerprint)
    }
}

impl fmt::Display for Fingerprint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

/// Appends the record header of one delivered event (layout on [`Fingerprint`]).
#[inline]
pub(crate) fn encode_header(out: &mut Vec<u8>, time_ns: u64, lane: u8, seq: u64, target: u32) {
    out.extend_from_slice(&time_ns.to_le_bytes());
    out.push(lane);
    out.extend_from_slice(&seq.to_le_bytes());
    out.extend_from_slice(&target.to_le_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trips() {
        let f = Fingerprint(0x0123_4567_89ab_cdef);
        assert_eq!(f.to_string(), "0123456789abcdef");
        assert_eq!(Fingerprint::from_hex(&f.to_string()), Some(f));
        assert_eq!(Fingerprint::from_hex("xyz"), None);
    }

    #[test]
    fn chain_depends_on_order() {
        let f0 = Fingerprint::initial();
        assert_ne!(f0.chain(b"a").chain(b"b"), f0.chain(b"b").chain(b"a"));
        assert_eq!(f0.chain(b"a"), Fingerprint::initial().chain(b"a"));
    }
}
