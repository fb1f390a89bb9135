//! Latin hypercube points, index-addressable: in every coordinate the n points of a design
//! occupy the n strata [k/n, (k + 1)/n) once each. Stratum of point i in coordinate d is
//! π_d(i) for a pseudo-random permutation π_d of 0..n (a keyed Feistel network over the next
//! power of four, cycle-walked into 0..n), and the position inside it is a uniform jitter
//! from the point's own stream — so a point is computed from (seed, replicate, n, i) alone,
//! and a shard draws its points without the others.

use super::streams::{mix, stream, Purpose};

/// One Latin hypercube design of `n` points in `dims` dimensions: replicate `r` of `seed`.
#[derive(Debug, Clone)]
pub struct LatinPlan {
    n: u64,
    dims: usize,
    seed: u64,
    /// Half the bits of the Feistel domain 2^(2 half) ≥ n.
    half: u32,
    /// Round keys, four per dimension.
    keys: Vec<[u64; 4]>,
}

impl LatinPlan {
    /// Replicate `replicate` of the designs of `seed` with `n` ≥ 1 points in `dims`
    /// dimensions.
    pub fn new(n: u64, dims: usize, seed: u64, replicate: u64) -> Self {
        let n = n.max(1);
        let bits = 64 - (n - 1).leading_zeros();
        let half = bits.div_ceil(2).max(1);
        let base = mix(&[seed, 0x0001_a71d, replicate]);
        let keys = (0..dims as u64)
            .map(|d| [0, 1, 2, 3].map(|r| mix(&[base, d, r])))
            .collect();
        Self {
            n,
            dims,
            seed: base,
            half,
            keys,
        }
    }

    /// The Feistel permutation of 0..4^half for dimension `d`.
    fn feistel(&self, d: usize, x: u64) -> u64 {
        let mask = (1u64 << self.half) - 1;
        let (mut l, mut r) = (x >> self.half, x & mask);
        for k in self.keys[d] {
            let f = mix(&[k, r]) & mask;
            (l, r) = (r, l ^ f);
        }
        (l << self.half) | r
    }

    /// The stratum of point `i` (< n) in dimension `d`: a permutation of 0..n (cycle-walking
    /// the Feistel permutation, which maps 0..4^half onto itself, until it lands below n).
    fn stratum(&self, d: usize, i: u64) -> u64 {
        let mut x = self.feistel(d, i);
        while x >= self.n {
            x = self.feistel(d, x);
        }
        x
    }

    /// Point `index` (< n; larger wraps), each coordinate in the open interval (0, 1).
    pub fn point(&self, index: u64) -> Vec<f64> {
        let i = index % self.n;
        let mut jitter = stream(self.seed, Purpose::Latin, 0, i);
        (0..self.dims)
            .map(|d| {
                let u = jitter.uniform();
                ((self.stratum(d, i) as f64 + u) / self.n as f64).min(crate::distribution::U_MAX)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_coordinate_holds_one_point_per_stratum() {
        for n in [1u64, 2, 3, 10, 17, 64, 1000] {
            let plan = LatinPlan::new(n, 4, 9, 0);
            for d in 0..4 {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let x = plan.point(i)[d];
                    assert!(x > 0.0 && x < 1.0);
                    let k = (x * n as f64) as usize;
                    assert!(!seen[k], "n {n}: stratum {k} twice in dimension {d}");
                    seen[k] = true;
                }
            }
        }
    }

    #[test]
    fn replicates_and_dimensions_permute_differently() {
        let (a, b) = (LatinPlan::new(100, 2, 1, 0), LatinPlan::new(100, 2, 1, 1));
        let strata =
            |p: &LatinPlan, d: usize| -> Vec<u64> { (0..100).map(|i| p.stratum(d, i)).collect() };
        assert_ne!(strata(&a, 0), strata(&b, 0));
        assert_ne!(strata(&a, 0), strata(&a, 1));
    }
}
