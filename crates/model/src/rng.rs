//! The project's one seeded, portable pseudo-random generator (xoshiro256++ seeded by SplitMix64,
//! from `rand_xoshiro`) with a uniform and a Box-Muller normal sampler. Every random quantity of
//! softplan comes from one of these (the IK seeds here, the simulator's plant perturbations and
//! measurement noise, the tests' random states), so a run is bit-identical for the same seed on
//! the same platform.

use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{RngCore, SeedableRng};

/// xoshiro256++ (Blackman & Vigna, from the `rand_xoshiro` crate), seeded from a `u64` by
/// SplitMix64, with a stream selector and a Box-Muller normal sampler on top.
///
/// Streams: `Rng::new(seed, stream)` seeds `Xoshiro256PlusPlus::seed_from_u64(seed ^ stream *
/// 0xD1B5_4A32_D192_ED03)`. The streams in use:
///
/// | stream | user |
/// | --- | --- |
/// | `0` | [`crate::inverse_kinematics`]: the pseudo-random seeds, from `IkSettings::seed` |
/// | `0x5eed_0001` | the simulator's plant parameter perturbations (`softplan_sim::PlantSettings`) |
/// | `0x0015_e000_0002` | the simulator's joint-angle measurement noise |
/// | `0x0015_e000_0003` | the simulator's pressure-sensor noise |
///
/// so changing a noise level does not change the sampled plant. These are the streams of the
/// hand-written generator this replaced, bit for bit (a test holds the first outputs), so
/// recorded runs stay reproducible.
#[derive(Clone, Debug)]
pub struct Rng {
    inner: Xoshiro256PlusPlus,
    spare_normal: Option<f64>,
}

impl Rng {
    /// A generator for `seed`; `stream` selects an independent sequence for the same seed (so that,
    /// e.g., changing the noise level does not change the sampled plant parameters).
    pub fn new(seed: u64, stream: u64) -> Self {
        Rng {
            inner: Xoshiro256PlusPlus::seed_from_u64(
                seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03),
            ),
            spare_normal: None,
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// Uniform in `[0, 1)` (53 random bits).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box-Muller; the second value of each pair is kept for the next call).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare_normal = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The streams are those of the generator recorded runs were made with (first outputs
    /// computed from the reference xoshiro256++ / SplitMix64 definitions).
    #[test]
    fn streams_are_the_recorded_ones() {
        let mut a = Rng::new(7, 0);
        let got: Vec<u64> = (0..4).map(|_| a.next_u64()).collect();
        assert_eq!(
            got,
            [
                1021219803524665661,
                3174977118032272916,
                13236943193235544178,
                7880630202246103356
            ]
        );
        let mut b = Rng::new(42, 0x5eed_0001);
        let got: Vec<u64> = (0..4).map(|_| b.next_u64()).collect();
        assert_eq!(
            got,
            [
                11827147819975422702,
                1753723055122299732,
                3542824337533853394,
                767018289057687650
            ]
        );
    }

    #[test]
    fn same_seed_same_sequence_and_streams_differ() {
        let mut a = Rng::new(7, 0);
        let mut b = Rng::new(7, 0);
        let mut c = Rng::new(7, 1);
        let xa: Vec<u64> = (0..10).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..10).map(|_| b.next_u64()).collect();
        let xc: Vec<u64> = (0..10).map(|_| c.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
    }

    #[test]
    fn normal_has_unit_variance() {
        let mut r = Rng::new(3, 0);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = r.normal();
            s += z;
            s2 += z * z;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.02, "{var}");
    }
}
