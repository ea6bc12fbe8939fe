//! Per-model random streams and the samplers the models draw from.
//!
//! A stream is ChaCha8 keyed by the master seed and positioned on its own 64-bit stream number,
//! `stream_id(name)`, a fixed hash of a stable name such as `"airship/3/gps"`. Adding a model
//! never shifts another model's draws, and the draws of a named stream depend only on
//! `(master seed, name)`.
//!
//! Every sampler is written here on `libm`, so an upgrade of `rand`/`rand_distr` cannot change
//! results. The exact algorithms (a change to any of them is a change of every fingerprint and
//! shows in the sampler canary snapshot):
//! - key: the master seed expanded to 32 bytes by four SplitMix64 outputs, little-endian;
//! - `stream_id`: FNV-1a 64 of the name's UTF-8 bytes;
//! - `uniform`: the top 53 bits of one `u64` times 2⁻⁵³, in [0, 1);
//! - `below(n)`: Lemire's widening multiply with rejection, unbiased;
//! - `std_normal`: Box–Muller, cosine branch only, from two uniforms (u₁ mapped to (0, 1]);
//! - `exponential(rate)`: `-log1p(-u) / rate`;
//! - `bernoulli(p)`: `u < p`;
//! - `binomial(n, p)`: for `p > 1/2` it draws `n - B(n, 1-p)`; for mean `n p < 10`, inversion
//!   from zero (BINV, Kachitvichyanukul & Schmeiser 1988); otherwise inversion by a chop-down
//!   search alternating around the mode, the mode's mass from `lgamma`.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// FNV-1a 64-bit hash of a stream name: the stream number of `Stream::new(seed, name)`.
pub const fn stream_id(name: &str) -> u64 {
    let bytes = name.as_bytes();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    h
}

/// SplitMix64 step (Steele, Lea & Flood 2014): used only to expand the master seed into a key.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A deterministic random stream owned by one model (or one sensor of a model).
#[derive(Clone, Debug)]
pub struct Stream {
    rng: ChaCha8Rng,
}

/// 2⁻⁵³, the spacing of the uniform grid.
const UNIT_53: f64 = 1.0 / 9_007_199_254_740_992.0;

/// Mean `n p` below which the binomial sampler inverts from zero.
const BINOMIAL_INVERSION_MEAN: f64 = 10.0;

/// How often the binomial search may restart on rounding residue before it is a bug.
const BINOMIAL_RESTARTS_MAX: u32 = 64;

impl Stream {
    /// The stream named `name` under `master_seed`.
    pub fn new(master_seed: u64, name: &str) -> Stream {
        Stream::from_id(master_seed, stream_id(name))
    }

    /// The stream with number `id` under `master_seed`.
    pub fn from_id(master_seed: u64, id: u64) -> Stream {
        let mut state = master_seed;
        let mut key = [0u8; 32];
        for chunk in key.chunks_exact_mut(8) {
            chunk.copy_from_slice(&splitmix64(&mut state).to_le_bytes());
        }
        let mut rng = ChaCha8Rng::from_seed(key);
        rng.set_stream(id);
        Stream { rng }
    }

    /// The next raw 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// Uniform on [0, 1), on a grid of 2⁻⁵³.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * UNIT_53
    }

    /// Uniform on [lo, hi).
    pub fn uniform_range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform integer in 0..n (n > 0), unbiased.
    #[inline]
    pub fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0, "Stream::below(0)");
        // Lemire (2019): the high word of x * n, rejecting the few low words that would bias it.
        let threshold = n.wrapping_neg() % n;
        loop {
            let m = u128::from(self.next_u64()) * u128::from(n);
            if (m as u64) >= threshold {
                return (m >> 64) as u64;
            }
        }
    }

    /// Standard normal N(0, 1).
    pub fn std_normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]: log is finite
        let u2 = self.uniform();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2)
    }

    /// Normal N(mean, sd²).
    pub fn normal(&mut self, mean: f64, sd: f64) -> f64 {
        mean + sd * self.std_normal()
    }

    /// Exponential with the given rate (mean 1/rate).
    pub fn exponential(&mut self, rate: f64) -> f64 {
        -libm::log1p(-self.uniform()) / rate
    }

    /// True with probability `p`.
    #[inline]
    pub fn bernoulli(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// Binomial(n, p): the number of successes in `n` trials of probability `p`.
    pub fn binomial(&mut self, n: u64, p: f64) -> u64 {
        assert!((0.0..=1.0).contains(&p), "Stream::binomial: p = {p} outside [0, 1]");
        if n == 0 || p == 0.0 {
            return 0;
        }
        if p == 1.0 {
            return n;
        }
        if p > 0.5 {
            return n - self.binomial(n, 1.0 - p);
        }
        if n as f64 * p < BINOMIAL_INVERSION_MEAN {
            self.binomial_inversion(n, p)
        } else {
            self.binomial_chop_down(n, p)
        }
    }

    fn binomial_inversion(&mut self, n: u64, p: f64) -> u64 {
        let q = 1.0 - p;
        let s = p / q;
        let a = (n as f64 + 1.0) * s;
        let r0 = libm::pow(q, n as f64);
        for _ in 0..BINOMIAL_RESTARTS_MAX {
            let mut r = r0;
            let mut u = self.uniform();
            let mut x: u64 = 0;
            loop {
                if u < r {
                    return x;
                }
                u -= r;
                x += 1;
                if x > n {
                    break; // rounding residue: draw again
                }
                r *= a / x as f64 - s;
            }
        }
        panic!("Stream::binomial({n}, {p}): inversion did not converge");
    }

    fn binomial_chop_down(&mut self, n: u64, p: f64) -> u64 {
        let q = 1.0 - p;
        let nf = n as f64;
        let mode = libm::floor((nf + 1.0) * p).min(nf) as u64;
        let mf = mode as f64;
        let log_pm = libm::lgamma(nf + 1.0) - libm::lgamma(mf + 1.0) - libm::lgamma(nf - mf + 1.0)
            + mf * libm::log(p)
            + (nf - mf) * libm::log(q);
        let p_mode = libm::exp(log_pm);
        for _ in 0..BINOMIAL_RESTARTS_MAX {
            let mut u = self.uniform();
            if u < p_mode {
                return mode;
            }
            u -= p_mode;
            let (mut lo, mut p_lo) = (mode, p_mode);
            let (mut hi, mut p_hi) = (mode, p_mode);
            while lo > 0 || hi < n {
                if lo > 0 {
                    // P(x-1) = P(x) · x / (n - x + 1) · q / p
                    p_lo *= lo as f64 / (nf - lo as f64 + 1.0) * (q / p);
                    lo -= 1;
                    if u < p_lo {
                        return lo;
                    }
                    u -= p_lo;
                }
                if hi < n {
                    // P(x+1) = P(x) · (n - x) / (x + 1) · p / q
                    p_hi *= (nf - hi as f64) / (hi as f64 + 1.0) * (p / q);
                    hi += 1;
                    if u < p_hi {
                        return hi;
                    }
                    u -= p_hi;
                }
            }
        }
        panic!("Stream::binomial({n}, {p}): chop-down search did not converge");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stream_id_is_fnv1a() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(stream_id(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(stream_id("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(stream_id("foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn named_streams_are_independent_of_each_other_and_reproducible() {
        let mut a = Stream::new(7, "airship/3/gps");
        let mut b = Stream::new(7, "airship/3/gps");
        let mut c = Stream::new(7, "airship/4/gps");
        let xa: Vec<u64> = (0..4).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..4).map(|_| b.next_u64()).collect();
        let xc: Vec<u64> = (0..4).map(|_| c.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
        let mut d = Stream::new(8, "airship/3/gps");
        assert_ne!(xa[0], d.next_u64());
    }

    #[test]
    fn below_stays_in_range() {
        let mut s = Stream::new(1, "below");
        for n in [1u64, 2, 3, 7, 1000, u64::MAX] {
            for _ in 0..200 {
                assert!(s.below(n) < n);
            }
        }
    }

    #[test]
    fn binomial_edges() {
        let mut s = Stream::new(1, "binomial");
        assert_eq!(s.binomial(0, 0.3), 0);
        assert_eq!(s.binomial(10, 0.0), 0);
        assert_eq!(s.binomial(10, 1.0), 10);
        for _ in 0..1000 {
            assert!(s.binomial(9, 0.7) <= 9);
            assert!(s.binomial(1000, 0.4) <= 1000);
        }
    }
}
