//! The solver's table: an open-addressing hash map from packed state keys to values.
//!
//! Linear probing over a power-of-two array of 24-byte slots (key in two words, value), grown by
//! doubling when three quarters full, so it holds a state in 32 to 64 bytes. The hash is a fixed
//! mix of the key (splitmix64's finaliser) (no random state): the table, its probe order and its growth
//! are the same in every run. Nothing is ever removed. A key has at most 127 bits (the
//! solver's: a packed state and its live units), so a slot whose high word is all ones is empty.

/// One slot: the key's low and high words and the value.
#[derive(Clone, Copy, Debug)]
struct Slot {
    lo: u64,
    hi: u64,
    value: f64,
}

const EMPTY: Slot = Slot { lo: 0, hi: u64::MAX, value: 0.0 };

/// Slots of a new table.
const FIRST_CAPACITY: usize = 1 << 10;

/// The table.
#[derive(Clone)]
pub(super) struct Memo {
    slots: Vec<Slot>,
    len: usize,
}

impl Default for Memo {
    fn default() -> Memo {
        Memo { slots: vec![EMPTY; FIRST_CAPACITY], len: 0 }
    }
}

impl std::fmt::Debug for Memo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Memo {{ len: {}, slots: {} }}", self.len, self.slots.len())
    }
}

/// The home slot of a key in a table of `slots` slots (a power of two): splitmix64's finaliser
/// of the two words, every key bit reaching every slot bit.
fn home(lo: u64, hi: u64, slots: usize) -> usize {
    let mix = |mut z: u64| {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    (mix(lo ^ mix(hi.wrapping_add(0x9e37_79b9_7f4a_7c15))) as usize) & (slots - 1)
}

impl Memo {
    /// States held.
    pub(super) fn len(&self) -> usize {
        self.len
    }

    /// Bytes allocated (the slots' capacity).
    pub(super) fn bytes(&self) -> usize {
        self.slots.capacity() * size_of::<Slot>()
    }

    /// Reads the home slot of every key, in a loop with no branch on what it reads: the loads
    /// are independent, so the processor overlaps their cache misses, and the lookups that
    /// follow find the slots in cache.
    pub(super) fn touch(&self, keys: impl Iterator<Item = u128>) {
        let mut seen = 0u64;
        for key in keys {
            seen ^= self.slots[home(key as u64, (key >> 64) as u64, self.slots.len())].hi;
        }
        std::hint::black_box(seen);
    }

    /// The value of `key`, if held.
    pub(super) fn get(&self, key: u128) -> Option<f64> {
        let (lo, hi) = (key as u64, (key >> 64) as u64);
        let mut i = home(lo, hi, self.slots.len());
        loop {
            let s = &self.slots[i];
            if s.hi == u64::MAX {
                return None;
            }
            if s.lo == lo && s.hi == hi {
                return Some(s.value);
            }
            i = (i + 1) & (self.slots.len() - 1);
        }
    }

    /// Holds `value` for `key`, which must not be held yet.
    pub(super) fn insert(&mut self, key: u128, value: f64) {
        assert!(key >> 64 != u128::from(u64::MAX), "state key {key:#x} is the empty mark");
        if (self.len + 1) * 4 > self.slots.len() * 3 {
            self.grow();
        }
        let (lo, hi) = (key as u64, (key >> 64) as u64);
        self.place(Slot { lo, hi, value });
        self.len += 1;
    }

    fn place(&mut self, slot: Slot) {
        let mut i = home(slot.lo, slot.hi, self.slots.len());
        while self.slots[i].hi != u64::MAX {
            assert!(
                (self.slots[i].lo, self.slots[i].hi) != (slot.lo, slot.hi),
                "state key inserted twice into the solver's table"
            );
            i = (i + 1) & (self.slots.len() - 1);
        }
        self.slots[i] = slot;
    }

    fn grow(&mut self) {
        let doubled = vec![EMPTY; self.slots.len() * 2];
        let old = std::mem::replace(&mut self.slots, doubled);
        for s in old.into_iter().filter(|s| s.hi != u64::MAX) {
            self.place(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_inserted_key_reads_back_across_growth_and_no_other_is_found() {
        let mut m = Memo::default();
        let key = |i: u128| i.wrapping_mul(0x1234_5678_9abc_def1) & (u128::MAX >> 9);
        for i in 0..5000u128 {
            assert_eq!(m.get(key(i)), None);
            m.insert(key(i), i as f64);
        }
        assert_eq!(m.len(), 5000);
        assert!(m.bytes() >= 5000 * 24 * 4 / 3, "{} bytes", m.bytes());
        for i in 0..5000u128 {
            assert_eq!(m.get(key(i)), Some(i as f64));
        }
        assert_eq!(m.get(key(5000)), None);
    }
}
