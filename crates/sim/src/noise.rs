//! Counter-based standard-normal noise: draw k of a stream is a pure function of (key, k), so
//! a run's sensor noise does not depend on the order draws are made in, on threads or on
//! shards. SplitMix64 (Steele, Lea & Flood 2014) mixes the counter; Box–Muller turns two
//! uniforms into a normal.

/// SplitMix64's finaliser: a bijective mix of 64 bits.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// SplitMix64's increment (the golden ratio in 64 bits).
const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// A uniform in (0, 1) from 64 bits: the top 53 bits, offset by half a unit so 0 never occurs.
#[inline]
fn open_unit(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// A stream of independent standard-normal draws, indexed by a counter.
///
/// ```
/// use tether_sim::NoiseStream;
/// let s = NoiseStream::new(7);
/// assert_eq!(s.normal(3), NoiseStream::new(7).normal(3)); // a pure function of (seed, k)
/// assert_ne!(s.normal(3), NoiseStream::new(8).normal(3));
/// // A dispersion sample's stream: keyed by (seed, sample index).
/// assert_ne!(NoiseStream::for_sample(7, 0).normal(0), NoiseStream::for_sample(7, 1).normal(0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoiseStream {
    key: u64,
}

impl NoiseStream {
    /// The stream of a run's `seed`.
    pub fn new(seed: u64) -> Self {
        Self { key: mix(seed) }
    }

    /// The stream of run `index` of a set of runs drawn from `seed`, distinct from every other
    /// index's and from [`Self::new`]`(seed)`'s. (A dispersion does not use it: it gives each
    /// sample the seed `tether_optim::distribution::noise_seed(seed, index)` in the law's spec.)
    pub fn for_sample(seed: u64, index: u64) -> Self {
        Self {
            key: mix(mix(seed) ^ mix(index.wrapping_add(1).wrapping_mul(GAMMA))),
        }
    }

    /// Draw `k`: a standard normal (Box–Muller on two uniforms made from (key, k)).
    pub fn normal(&self, k: u64) -> f64 {
        let base = self.key ^ k.wrapping_mul(GAMMA).rotate_left(17);
        let u1 = open_unit(mix(base.wrapping_add(GAMMA)));
        let u2 = open_unit(mix(base.wrapping_add(GAMMA.wrapping_mul(2))));
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The draws have the moments of a standard normal: mean 0, variance 1, kurtosis 3, within
    /// a few standard errors of 200,000 draws (se of the mean 0.0022, of the variance 0.0032).
    #[test]
    fn draws_are_standard_normal() {
        let s = NoiseStream::new(42);
        let n = 200_000u64;
        let (mut m1, mut m2, mut m4) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let z = s.normal(k);
            m1 += z;
            m2 += z * z;
            m4 += z * z * z * z;
        }
        let nf = n as f64;
        let (mean, var, kurt) = (m1 / nf, m2 / nf, m4 / nf);
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
        assert!((kurt - 3.0).abs() < 0.06, "fourth moment {kurt}");
    }

    /// Consecutive draws are uncorrelated (lag-1 correlation within 4 standard errors).
    #[test]
    fn consecutive_draws_are_uncorrelated() {
        let s = NoiseStream::for_sample(1, 2);
        let n = 100_000u64;
        let c: f64 = (0..n).map(|k| s.normal(k) * s.normal(k + 1)).sum::<f64>() / n as f64;
        assert!(c.abs() < 4.0 / (n as f64).sqrt(), "lag-1 correlation {c}");
    }
}
