//! The seeded random source: xoshiro256++ (`rand_xoshiro`) seeded through SplitMix64, one
//! independent stream per purpose, and standard normal deviates (`rand_distr`'s ziggurat).

use rand_core::{RngCore, SeedableRng};
use rand_distr_nostd::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A seeded stream of random numbers. The same seed and stream give the same sequence on every
/// platform (xoshiro256++ is specified bit for bit; the ziggurat uses only exact operations
/// and `libm`'s `exp`/`ln` in its rare tail).
#[derive(Clone, Debug)]
pub struct Rng(Xoshiro256PlusPlus);

impl Rng {
    /// The stream `stream` of the run with seed `seed` (streams of one seed are independent:
    /// each is seeded from a different SplitMix64 input).
    pub fn new(seed: u64, stream: u64) -> Self {
        let mix = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17);
        Self(Xoshiro256PlusPlus::seed_from_u64(mix))
    }
    /// A standard normal deviate, N(0, 1).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.0)
    }
    /// Three independent N(0, σ²) deviates.
    #[inline]
    pub fn normal3(&mut self, sigma: f64) -> [f64; 3] {
        [self.normal() * sigma, self.normal() * sigma, self.normal() * sigma]
    }
    /// A uniform deviate in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_different_streams_differ() {
        let (mut a, mut b, mut c) = (Rng::new(7, 1), Rng::new(7, 1), Rng::new(7, 2));
        let va: [f64; 4] = core::array::from_fn(|_| a.normal());
        let vb: [f64; 4] = core::array::from_fn(|_| b.normal());
        let vc: [f64; 4] = core::array::from_fn(|_| c.normal());
        assert_eq!(va, vb);
        assert_ne!(va, vc);
    }

    #[test]
    fn normal_has_unit_variance() {
        let mut r = Rng::new(1, 0);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let x = r.normal();
            s += x;
            s2 += x * x;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // Standard errors: 1/√n = 0.0022 for the mean, √(2/n) = 0.0032 for the variance.
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.015, "{mean} {var}");
    }
}
