//! The one way randomness enters the simulation crate.
//!
//! crosswind-sim draws no random numbers itself (ARCHITECTURE.md,
//! invariants): models that need white noise (Dryden turbulence) take it
//! through [`GaussianSource`], which the campaign crate implements with the
//! trial's own ChaCha stream (one purpose per noise input). A source must be
//! `Clone` where a model has to replay its noise for every law of a trial
//! (common random numbers): the model keeps a pristine copy and restores it
//! on `reset`.

/// A stream of independent standard normal draws, N(0, 1).
pub trait GaussianSource {
    fn next_standard_normal(&mut self) -> f64;
}

impl<T: GaussianSource + ?Sized> GaussianSource for &mut T {
    fn next_standard_normal(&mut self) -> f64 {
        (**self).next_standard_normal()
    }
}

/// A small deterministic source for tests and examples: SplitMix64 bits and
/// the Box–Muller transform. Not a campaign stream (those are ChaCha8, in
/// crosswind-campaign); here only so the models can be tested without a
/// random-number crate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitMixGaussian {
    state: u64,
    spare: Option<f64>,
}

impl SplitMixGaussian {
    pub fn new(seed: u64) -> Self {
        Self { state: seed, spare: None }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    fn next_open01(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }
}

impl GaussianSource for SplitMixGaussian {
    fn next_standard_normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * self.next_open01().ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * self.next_open01()).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_source_is_standard_normal() {
        let mut g = SplitMixGaussian::new(1);
        let n = 400_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = g.next_standard_normal();
            s1 += z;
            s2 += z * z;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
    }
}
