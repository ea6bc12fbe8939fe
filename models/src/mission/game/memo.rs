//! The solver's table: an open-addressing hash map from 128-bit state keys to values, in
//! shards that grow one at a time.
//!
//! A key's fixed hash (splitmix64's finaliser of its two words: no random state) picks one of
//! [`SHARDS`] shards by its top bits and a home slot in the shard by its low bits. A shard is a
//! power-of-two array of 24-byte slots (key in two words, value) with linear probing, grown by
//! doubling when three quarters full: every shard holds an entry in 32 to 64 bytes (once past
//! its first capacity), and the table, its probe order and its growth are the same in every
//! run. Shards keep the doubling's peak small: one shard at a time holds its old and new
//! arrays, not the whole table (a single array held 1.5 times its final size at its last
//! doubling). Nothing is ever removed. A slot is empty when its value's bits are
//! [`EMPTY_BITS`], a NaN that no value is (the solver's values are maxima of finite Qs).

/// One slot: the key's low and high words and the value.
#[derive(Clone, Copy, Debug)]
struct Slot {
    lo: u64,
    hi: u64,
    value: f64,
}

/// The bits of an empty slot's value: a NaN (every bit set), never a value the table holds.
const EMPTY_BITS: u64 = u64::MAX;

const EMPTY: Slot = Slot { lo: 0, hi: 0, value: f64::from_bits(EMPTY_BITS) };

/// Bits of the hash that pick the shard.
const SHARD_BITS: u32 = 8;

/// Shards of a table.
const SHARDS: usize = 1 << SHARD_BITS;

/// Slots of a new shard.
const FIRST_CAPACITY: usize = 1 << 3;

/// One shard: its slots and the entries it holds.
#[derive(Clone)]
struct Shard {
    slots: Vec<Slot>,
    len: usize,
}

/// The table.
#[derive(Clone)]
pub(super) struct Memo {
    shards: Vec<Shard>,
    len: usize,
}

impl Default for Memo {
    fn default() -> Memo {
        let shard = Shard { slots: vec![EMPTY; FIRST_CAPACITY], len: 0 };
        Memo { shards: vec![shard; SHARDS], len: 0 }
    }
}

impl std::fmt::Debug for Memo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let slots: usize = self.shards.iter().map(|s| s.slots.len()).sum();
        write!(f, "Memo {{ len: {}, shards: {}, slots: {slots} }}", self.len, self.shards.len())
    }
}

/// The hash of a key: splitmix64's finaliser of the two words, every key bit reaching every
/// hash bit.
fn hash(key: u128) -> u64 {
    let mix = |mut z: u64| {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    mix(key as u64 ^ mix(((key >> 64) as u64).wrapping_add(0x9e37_79b9_7f4a_7c15)))
}

/// The shard of a hash (its top bits).
fn shard_of(h: u64) -> usize {
    (h >> (u64::BITS - SHARD_BITS)) as usize
}

impl Shard {
    /// The slot where the search for a key of hash `h` starts (the low bits of the hash).
    fn home(&self, h: u64) -> usize {
        (h as usize) & (self.slots.len() - 1)
    }

    fn get(&self, h: u64, lo: u64, hi: u64) -> Option<f64> {
        let mut i = self.home(h);
        loop {
            let s = &self.slots[i];
            if s.value.to_bits() == EMPTY_BITS {
                return None;
            }
            if s.lo == lo && s.hi == hi {
                return Some(s.value);
            }
            i = (i + 1) & (self.slots.len() - 1);
        }
    }

    fn place(&mut self, slot: Slot) {
        let key = u128::from(slot.hi) << 64 | u128::from(slot.lo);
        let mut i = self.home(hash(key));
        while self.slots[i].value.to_bits() != EMPTY_BITS {
            assert!(
                (self.slots[i].lo, self.slots[i].hi) != (slot.lo, slot.hi),
                "state key inserted twice into the solver's table"
            );
            i = (i + 1) & (self.slots.len() - 1);
        }
        self.slots[i] = slot;
    }

    fn insert(&mut self, slot: Slot) {
        if (self.len + 1) * 4 > self.slots.len() * 3 {
            let doubled = vec![EMPTY; self.slots.len() * 2];
            let old = std::mem::replace(&mut self.slots, doubled);
            for s in old.into_iter().filter(|s| s.value.to_bits() != EMPTY_BITS) {
                self.place(s);
            }
        }
        self.place(slot);
        self.len += 1;
    }
}

impl Memo {
    /// States held.
    pub(super) fn len(&self) -> usize {
        self.len
    }

    /// Bytes allocated (the shards' slot capacities and the shard list).
    pub(super) fn bytes(&self) -> usize {
        let slots: usize = self.shards.iter().map(|s| s.slots.capacity()).sum();
        slots * size_of::<Slot>() + self.shards.capacity() * size_of::<Shard>()
    }

    /// Reads the home slot of every key, in a loop with no branch on what it reads: the loads
    /// are independent, so the processor overlaps their cache misses, and the lookups that
    /// follow find the slots in cache.
    pub(super) fn touch(&self, keys: impl Iterator<Item = u128>) {
        let mut seen = 0u64;
        for key in keys {
            let h = hash(key);
            let shard = &self.shards[shard_of(h)];
            seen ^= shard.slots[shard.home(h)].hi;
        }
        std::hint::black_box(seen);
    }

    /// The value of `key`, if held.
    pub(super) fn get(&self, key: u128) -> Option<f64> {
        let h = hash(key);
        self.shards[shard_of(h)].get(h, key as u64, (key >> 64) as u64)
    }

    /// Holds `value` for `key`, which must not be held yet; `value` must not be a NaN.
    pub(super) fn insert(&mut self, key: u128, value: f64) {
        assert!(!value.is_nan(), "the solver's value of state key {key:#x} is a NaN");
        let h = hash(key);
        self.shards[shard_of(h)].insert(Slot { lo: key as u64, hi: (key >> 64) as u64, value });
        self.len += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_inserted_key_reads_back_across_growth_and_no_other_is_found() {
        let mut m = Memo::default();
        // Keys over all 128 bits, the top ones included.
        let key = |i: u128| i.wrapping_mul(0x1234_5678_9abc_def1_0fed_cba9_8765_4321);
        for i in 0..50_000u128 {
            assert_eq!(m.get(key(i)), None);
            m.insert(key(i), i as f64);
        }
        assert_eq!(m.len(), 50_000);
        assert!(m.bytes() >= 50_000 * 24 * 4 / 3, "{} bytes", m.bytes());
        assert!(m.bytes() <= 50_000 * 64 + SHARDS * size_of::<Shard>(), "{} bytes", m.bytes());
        for i in 0..50_000u128 {
            assert_eq!(m.get(key(i)), Some(i as f64));
        }
        assert_eq!(m.get(key(50_000)), None);
        assert_eq!(m.get(u128::MAX), None);
    }
}
