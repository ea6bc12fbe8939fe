//! Insertion-ordered collections: what "in declaration order" means in code.
//!
//! [`IdSet`] and [`IdMap`] are `indexmap`'s set and map with a fixed hasher (SipHash with zero
//! keys, `std::hash::DefaultHasher`), so that nothing depends on the OS's random seed; their
//! iteration order is the order of insertion whatever the hasher. Use them where a position in
//! the declaration order is the meaning (vehicle ids → vehicle index); use `BTreeMap` where the
//! order should be the keys' own.

use std::hash::{BuildHasherDefault, DefaultHasher};

/// A set that remembers the order of insertion: `get_index_of(x)` is x's position.
pub type IdSet<T> = indexmap::IndexSet<T, BuildHasherDefault<DefaultHasher>>;

/// A map that remembers the order of insertion.
pub type IdMap<K, V> = indexmap::IndexMap<K, V, BuildHasherDefault<DefaultHasher>>;
