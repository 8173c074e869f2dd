//! A small deterministic generator (xorshift) shared by the random-instance tests, so their
//! instances are the same on every run.
#![allow(dead_code)]

/// xorshift64 state (nonzero).
pub struct Rng(pub u64);

impl Rng {
    /// A generator from a seed (any value; mixed and made nonzero).
    pub fn seeded(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    /// A uniform integer in [lo, hi], as f64.
    pub fn int(&mut self, lo: i32, hi: i32) -> f64 {
        (lo as f64 + ((hi - lo + 1) as f64 * self.next()).floor()).min(hi as f64)
    }
}
