//! The pending-event queue: a radix heap on integer time plus a small heap for the current instant.
//!
//! Invariants:
//! - every entry's time is `>= last` (the kernel never schedules into the past), and an entry
//!   whose time differs from `last` sits in the bucket of [`bucket_of`]`(time, last)`;
//! - entries whose time equals `last` sit in `current`, ordered by their order key
//!   `(lane << 56) | seq`, which is unique, so ties never depend on the heap;
//! - bit `b` of `nonempty` is set exactly when bucket `b` holds an entry.
//!
//! Why a radix heap: the kernel's keys are monotone integers, so a push is O(1) (one `Vec::push`
//! into one of the buckets) and each entry moves down at most `64 / DIGIT_BITS` times,
//! sequentially, before it is popped. At a million pending events a binary heap misses cache
//! on almost every level of every sift; the radix heap touches memory in streams. A queue entry is 12 bytes (time, slab slot);
//! the lane, sequence number, target and payload live out of line in the kernel's slab and are
//! read only when an entry reaches the current instant.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// One pending entry: its time and the slab slot that holds the rest. Packed to 12 bytes
/// (fields are only ever read by value).
#[derive(Clone, Copy, Debug)]
#[repr(C, packed(4))]
struct Entry {
    time_ns: u64,
    slot: u32,
}

/// Bits per radix digit. Entries move down at most `64 / DIGIT_BITS` times; wider digits mean
/// fewer moves and more (smaller) buckets. Chosen by measurement (docs/benchmarks.md).
const DIGIT_BITS: u32 = 4;
/// Digit positions in a 64-bit time.
const POSITIONS: usize = (64 / DIGIT_BITS) as usize;
/// Values of one digit.
const DIGIT_VALUES: usize = 1 << DIGIT_BITS;
/// Number of buckets: one per (position, digit value).
const BUCKETS: usize = POSITIONS * DIGIT_VALUES;
/// Words of the nonempty-bucket bitmap.
const BITMAP_WORDS: usize = BUCKETS.div_ceil(64);

/// Capacity (entries) a drained bucket keeps for its next fill. Larger buffers are freed, so
/// an empty bucket never holds its high-water mark: every bucket's capacity stays within twice
/// its length (vector doubling) or this floor.
const BUCKET_KEEP: usize = 16;

/// Monotone priority queue of `(time, order)` keys with payload slots.
#[derive(Debug)]
pub(crate) struct RadixQueue {
    last_ns: u64,
    nonempty: [u64; BITMAP_WORDS],
    buckets: Vec<Vec<Entry>>,
    current: BinaryHeap<Reverse<(u64, u32)>>,
    len: usize,
}

/// The bucket of `time_ns` relative to `last_ns` (`time_ns > last_ns`): the position of the
/// highest digit where they differ, and `time_ns`'s value of that digit. Buckets in index
/// order hold ever larger times, so the first nonempty bucket holds the minimum.
#[inline]
fn bucket_of(time_ns: u64, last_ns: u64) -> usize {
    let diff = time_ns ^ last_ns;
    debug_assert!(diff != 0);
    let pos = (63 - diff.leading_zeros()) / DIGIT_BITS;
    let digit = (time_ns >> (pos * DIGIT_BITS)) as usize & (DIGIT_VALUES - 1);
    pos as usize * DIGIT_VALUES + digit
}

impl RadixQueue {
    pub(crate) fn new(start_ns: u64) -> RadixQueue {
        RadixQueue {
            last_ns: start_ns,
            nonempty: [0; BITMAP_WORDS],
            buckets: (0..BUCKETS).map(|_| Vec::new()).collect(),
            current: BinaryHeap::new(),
            len: 0,
        }
    }

    /// Number of entries, cancelled ones included (the kernel skips those on pop).
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    #[inline]
    fn put(&mut self, b: usize, e: Entry) {
        self.buckets[b].push(e);
        self.nonempty[b / 64] |= 1 << (b % 64);
    }

    /// Adds an entry. `time_ns` must not be earlier than the current instant: the last time
    /// moved into `current`, which a `pop_due` stopped by its limit may already have advanced.
    #[inline]
    pub(crate) fn push(&mut self, time_ns: u64, order: u64, slot: u32) {
        assert!(
            time_ns >= self.last_ns,
            "radix queue: push at {time_ns} ns before the current instant {} ns",
            self.last_ns
        );
        if time_ns == self.last_ns {
            self.current.push(Reverse((order, slot)));
        } else {
            self.put(bucket_of(time_ns, self.last_ns), Entry { time_ns, slot });
        }
        self.len += 1;
    }

    /// Removes and returns the earliest entry `(time_ns, slot)` if its time is `<= limit_ns`.
    /// `order_of(slot)` gives the order key of an entry as it enters the current instant.
    #[inline]
    pub(crate) fn pop_due(&mut self, limit_ns: u64, order_of: impl FnMut(u32) -> u64) -> Option<(u64, u32)> {
        if self.current.is_empty() && !self.refill(order_of) {
            return None;
        }
        if self.last_ns > limit_ns {
            return None;
        }
        let Reverse((_, slot)) = self.current.pop()?;
        self.len -= 1;
        Some((self.last_ns, slot))
    }

    fn first_nonempty(&self) -> Option<usize> {
        self.nonempty
            .iter()
            .enumerate()
            .find(|(_, w)| **w != 0)
            .map(|(i, w)| i * 64 + w.trailing_zeros() as usize)
    }

    /// Moves the earliest bucket's minimum time into `current`. Returns false when empty.
    fn refill(&mut self, mut order_of: impl FnMut(u32) -> u64) -> bool {
        let Some(b) = self.first_nonempty() else {
            return false;
        };
        self.nonempty[b / 64] &= !(1 << (b % 64));
        let mut items = std::mem::take(&mut self.buckets[b]);
        let min_ns = items.iter().map(|e| e.time_ns).min().unwrap_or(self.last_ns);
        debug_assert!(min_ns > self.last_ns);
        self.last_ns = min_ns;
        for e in items.drain(..) {
            let t = e.time_ns;
            if t == min_ns {
                self.current.push(Reverse((order_of(e.slot), e.slot)));
            } else {
                // Entries only ever move to a lower bucket: the new `last` shares their digits
                // above this bucket's position.
                let nb = bucket_of(t, min_ns);
                debug_assert!(nb < b);
                self.put(nb, e);
            }
        }
        // Keep a small emptied vector for the next fill; give a large one back.
        if items.capacity() <= BUCKET_KEEP {
            self.buckets[b] = items;
        }
        true
    }

    /// Bytes the queue holds (allocated capacity of buckets and the current-instant heap).
    pub(crate) fn capacity_bytes(&self) -> usize {
        let entries: usize = self.buckets.iter().map(Vec::capacity).sum();
        entries * size_of::<Entry>()
            + self.current.capacity() * size_of::<Reverse<(u64, u32)>>()
            + self.buckets.capacity() * size_of::<Vec<Entry>>()
            + size_of::<Self>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn drain(q: &mut RadixQueue, orders: &[u64]) -> Vec<(u64, u64)> {
        let mut out = Vec::new();
        while let Some((t, slot)) = q.pop_due(u64::MAX, |s| orders[s as usize]) {
            out.push((t, orders[slot as usize]));
        }
        out
    }

    #[test]
    fn entry_is_twelve_bytes() {
        assert_eq!(size_of::<Entry>(), 12);
    }

    #[test]
    fn pops_in_time_then_order() {
        let mut q = RadixQueue::new(0);
        let keys = [(5u64, 3u64), (1, 9), (5, 1), (1 << 40, 0), (1, 2), (0, 7)];
        let orders: Vec<u64> = keys.iter().map(|k| k.1).collect();
        for (i, (t, o)) in keys.iter().enumerate() {
            q.push(*t, *o, i as u32);
        }
        let got = drain(&mut q, &orders);
        assert_eq!(got, vec![(0, 7), (1, 2), (1, 9), (5, 1), (5, 3), (1 << 40, 0)]);
        assert_eq!(q.len(), 0);
    }

    #[test]
    fn pop_due_respects_the_limit_and_keeps_the_entry() {
        let mut q = RadixQueue::new(0);
        q.push(10, 0, 0);
        assert_eq!(q.pop_due(9, |_| 0), None);
        assert_eq!(q.len(), 1);
        assert_eq!(q.pop_due(10, |_| 0), Some((10, 0)));
    }

    #[test]
    #[should_panic(expected = "before the current instant")]
    fn push_into_the_past_is_a_bug() {
        let mut q = RadixQueue::new(0);
        q.push(10, 0, 0);
        q.pop_due(u64::MAX, |_| 0);
        q.push(9, 1, 1);
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 512,
            rng_seed: proptest::test_runner::RngSeed::Fixed(2),
            ..ProptestConfig::default()
        })]

        /// Interleaved pushes (never before the current instant) and pops come out in
        /// non-decreasing (time, order) order, matching a sorted reference model.
        #[test]
        fn matches_a_sorted_model(ops in proptest::collection::vec((0u64..4, 0u64..1_000_000, any::<bool>()), 1..400)) {
            let mut q = RadixQueue::new(0);
            let mut model: Vec<(u64, u64)> = Vec::new();
            let mut orders = Vec::new();
            let mut now = 0u64;
            for (i, (scale, dt, pop)) in ops.into_iter().enumerate() {
                if pop {
                    let got = q.pop_due(u64::MAX, |s| orders[s as usize]);
                    model.sort_unstable();
                    let want = if model.is_empty() { None } else { Some(model.remove(0)) };
                    prop_assert_eq!(got.map(|(t, s)| (t, orders[s as usize])), want);
                    if let Some((t, _)) = want { now = t; }
                } else {
                    let t = now + (dt >> (scale * 6));
                    let order = i as u64;
                    orders.push(order);
                    q.push(t, order, (orders.len() - 1) as u32);
                    model.push((t, order));
                }
            }
        }
    }
}
