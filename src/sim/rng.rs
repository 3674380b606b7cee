//! A small, seeded, reproducible random number generator (xoshiro256** seeded by SplitMix64,
//! normal deviates by Box–Muller). Kept in-crate so simulated data never changes with a
//! dependency's version.

/// Seeded pseudo-random generator; the same seed gives the same stream on every platform.
#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Rng {
    /// A generator seeded from `seed`.
    pub fn new(seed: u64) -> Self {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        Rng {
            s: [next(), next(), next(), next()],
            spare: None,
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// A uniform deviate in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal deviate.
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * self.uniform()).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// A uniform deviate in \[0, 1\] that takes the place of one normal deviate in the stream:
    /// Φ(z), the standard normal distribution function at the next normal deviate z (the one
    /// [`Rng::normal`] would return), so that every draw after it is the one after a
    /// [`Rng::normal`] (a stream that draws one quantity either way keeps all its others).
    /// Φ is the Chebyshev fit of erfc of Numerical Recipes (relative error below 1.2e-7).
    pub fn uniform_for_normal(&mut self) -> f64 {
        0.5 * erfc(-self.normal() / std::f64::consts::SQRT_2)
    }
}

/// The complementary error function (Numerical Recipes' `erfcc`, relative error below
/// 1.2e-7 everywhere).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_deviates_have_unit_variance() {
        let mut rng = Rng::new(7);
        let n = 200_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = rng.normal();
            s1 += z;
            s2 += z * z;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
    }

    #[test]
    fn the_uniform_for_a_normal_is_uniform_and_keeps_the_stream() {
        assert!((erfc(0.0) - 1.0).abs() < 1e-7);
        assert!((erfc(1.0) - 0.157_299_207_050_285_1).abs() < 1e-7 * 0.16);
        assert!((erfc(-2.0) - 1.995_322_265_018_952_7).abs() < 1e-7);
        let mut rng = Rng::new(11);
        let n = 200_000;
        let mut bins = [0usize; 10];
        for _ in 0..n {
            let u = rng.uniform_for_normal();
            assert!((0.0..=1.0).contains(&u), "{u}");
            bins[((u * 10.0) as usize).min(9)] += 1;
        }
        // Each decile within 4 sigma of n/10 (binomial sigma ≈ 134).
        for b in bins {
            assert!((b as f64 - 20_000.0).abs() < 540.0, "{bins:?}");
        }
        // The draws after it are those after a normal deviate, whether a spare is held or not.
        for skip in 0..2 {
            let (mut a, mut b) = (Rng::new(5), Rng::new(5));
            for _ in 0..skip {
                a.normal();
                b.normal();
            }
            a.normal();
            b.uniform_for_normal();
            assert_eq!(a.normal().to_bits(), b.normal().to_bits());
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }

    #[test]
    fn same_seed_same_stream() {
        let mut a = Rng::new(42);
        let mut b = Rng::new(42);
        for _ in 0..10 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        assert_ne!(Rng::new(1).next_u64(), Rng::new(2).next_u64());
    }
}
