//! Scrambled Sobol points: Joe & Kuo's direction numbers (`new-joe-kuo-6.21201`, the first 32
//! dimensions) with Matoušek's random linear scrambling and a random digital shift. Point i is
//! computed from i alone (the XOR of the scrambled direction numbers of the bits of its Gray
//! code), so any subset of the points — a shard — is drawn without the others, and the points
//! do not depend on the thread that draws them. Linear scrambling keeps the (t, m, s)-net
//! property of the unscrambled points: the first 2^m points put exactly one point in each of
//! the 2^m intervals [k 2^-m, (k + 1) 2^-m) of every coordinate.

use super::streams::{mix, SplitMix};

/// Most dimensions of a [`SobolPlan`]: the registry's 11 parameters twice over (the A and B
/// matrices of a Saltelli design) fit.
pub const MAX_SOBOL_DIMS: usize = 32;

/// Bits of the unscrambled points (direction numbers are 32-bit): 2³² points at most.
const BITS: usize = 32;

/// Joe & Kuo's (s, a, m₁ … m_s) for dimensions 2 to 32: the degree s of the primitive
/// polynomial, its middle coefficients a, and the initial direction integers m.
const JOE_KUO: [(u32, u32, &[u32]); MAX_SOBOL_DIMS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 19, 59]),
    (7, 37, &[1, 1, 3, 9, 25, 29, 41]),
    (7, 41, &[1, 3, 5, 13, 23, 1, 55]),
    (7, 42, &[1, 3, 7, 3, 13, 59, 17]),
];

/// The 32 direction numbers of dimension `dim` (0-based), bit 31 the first binary digit.
fn directions(dim: usize) -> [u32; BITS] {
    let mut v = [0u32; BITS];
    if dim == 0 {
        // Van der Corput: v_j = 2^(31 − j).
        for (j, x) in v.iter_mut().enumerate() {
            *x = 1 << (BITS - 1 - j);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[dim - 1];
    let s = s as usize;
    for j in 0..s.min(BITS) {
        v[j] = m[j] << (BITS - 1 - j);
    }
    for j in s..BITS {
        let mut x = v[j - s] ^ (v[j - s] >> s);
        for k in 1..s {
            if (a >> (s - 1 - k)) & 1 == 1 {
                x ^= v[j - k];
            }
        }
        v[j] = x;
    }
    v
}

/// One randomisation of a Sobol point set in `dims` dimensions: the scrambled direction
/// numbers (64-bit: a 64 × 32 random lower-triangular matrix with unit diagonal times each
/// direction number, so the scrambled points carry 53 random-looking bits) and the digital
/// shift of every coordinate. Replicate `r` of `seed` is one of R independent scrambles; the
/// unscrambled set is [`SobolPlan::unscrambled`].
#[derive(Debug, Clone)]
pub struct SobolPlan {
    dirs: Vec<[u64; BITS]>,
    shift: Vec<u64>,
}

impl SobolPlan {
    /// Replicate `replicate` of the scrambles of `seed` in `dims` dimensions
    /// (1 ≤ dims ≤ [`MAX_SOBOL_DIMS`], checked by the caller's settings; larger is clamped).
    pub fn scrambled(dims: usize, seed: u64, replicate: u64) -> Self {
        let dims = dims.clamp(1, MAX_SOBOL_DIMS);
        let mut rng = SplitMix::new(mix(&[seed, 0x5_0b01, replicate]));
        let mut dirs = Vec::with_capacity(dims);
        let mut shift = Vec::with_capacity(dims);
        for d in 0..dims {
            // Column c of the scrambling matrix: the diagonal bit (63 − c) and random bits
            // below it (rows c + 1 … 63).
            let cols: Vec<u64> = (0..BITS)
                .map(|c| {
                    let diag = 1u64 << (63 - c);
                    diag | (rng.next() & (diag - 1))
                })
                .collect();
            let mut sd = [0u64; BITS];
            for (j, v) in directions(d).iter().enumerate() {
                sd[j] = (0..BITS)
                    .filter(|c| (v >> (BITS - 1 - c)) & 1 == 1)
                    .fold(0, |acc, c| acc ^ cols[c]);
            }
            dirs.push(sd);
            shift.push(rng.next());
        }
        Self { dirs, shift }
    }

    /// The plain Sobol points (no scrambling, no shift) in `dims` dimensions.
    pub fn unscrambled(dims: usize) -> Self {
        let dims = dims.clamp(1, MAX_SOBOL_DIMS);
        Self {
            dirs: (0..dims)
                .map(|d| directions(d).map(|v| u64::from(v) << 32))
                .collect(),
            shift: vec![0; dims],
        }
    }

    /// The number of dimensions.
    pub fn dims(&self) -> usize {
        self.dirs.len()
    }

    /// Point `index` (< 2³²; larger indices wrap), one coordinate per dimension, each in the
    /// open interval (0, 1): (k + ½) 2⁻⁵³ for the top 53 bits k of the scrambled coordinate.
    pub fn point(&self, index: u64) -> Vec<f64> {
        let gray = (index ^ (index >> 1)) & u64::from(u32::MAX);
        self.dirs
            .iter()
            .zip(&self.shift)
            .map(|(dirs, shift)| {
                let x = dirs
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| (gray >> j) & 1 == 1)
                    .fold(*shift, |acc, (_, v)| acc ^ v);
                ((x >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts of the first `n` points of `plan` in the cells of a 2^kx × 2^ky grid of
    /// dimensions (dx, dy).
    fn cells(plan: &SobolPlan, n: u64, (dx, kx): (usize, u32), (dy, ky): (usize, u32)) -> Vec<u32> {
        let (nx, ny) = (1usize << kx, 1usize << ky);
        let mut c = vec![0u32; nx * ny];
        for i in 0..n {
            let p = plan.point(i);
            let ix = (p[dx] * nx as f64) as usize;
            let iy = (p[dy] * ny as f64) as usize;
            c[ix * ny + iy] += 1;
        }
        c
    }

    #[test]
    fn first_points_are_the_known_sobol_points() {
        // The Gray-code ordered Sobol points of Joe & Kuo, dimensions 1 to 3 (the values
        // scipy.stats.qmc.Sobol(scramble=False) prints).
        let plan = SobolPlan::unscrambled(3);
        let want = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25],
            [0.25, 0.75, 0.75],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
            [0.625, 0.125, 0.875],
            [0.125, 0.625, 0.375],
        ];
        for (i, w) in want.iter().enumerate() {
            let p = plan.point(i as u64);
            for d in 0..3 {
                // The half-ulp offset of 2⁻⁵⁴ puts every point inside (0, 1).
                assert!(
                    (p[d] - w[d]).abs() < 1e-15,
                    "point {i} dim {d}: {} vs {}",
                    p[d],
                    w[d]
                );
            }
        }
    }

    #[test]
    fn every_coordinate_is_stratified_unscrambled_and_scrambled() {
        let n = 1u64 << 10;
        for plan in [
            SobolPlan::unscrambled(MAX_SOBOL_DIMS),
            SobolPlan::scrambled(MAX_SOBOL_DIMS, 7, 0),
            SobolPlan::scrambled(MAX_SOBOL_DIMS, 7, 1),
        ] {
            for d in 0..MAX_SOBOL_DIMS {
                let c = cells(&plan, n, (d, 10), (d, 0));
                assert!(c.iter().all(|&k| k == 1), "dimension {d}");
            }
        }
    }

    #[test]
    fn the_first_two_dimensions_are_a_zero_net() {
        // t = 0 for dimensions 1 and 2: 2^m points fill every elementary box of volume 2^-m,
        // for every split of m into the two coordinates.
        let m = 8;
        for plan in [SobolPlan::unscrambled(2), SobolPlan::scrambled(2, 3, 5)] {
            for kx in 0..=m {
                let c = cells(&plan, 1 << m, (0, kx), (1, m - kx));
                assert!(c.iter().all(|&k| k == 1), "split {kx}/{}", m - kx);
            }
        }
    }

    #[test]
    fn scrambles_differ_and_integrate_better_than_their_error_bound() {
        // ∫ Π (1 + (x_d − ½)) over [0,1]^5 = 1; scrambled Sobol with 2^12 points errs far
        // less than the plain Monte Carlo standard error √(Var / n) = √((13/12)^5 − 1)/64.
        let n = 1u64 << 12;
        let mc_se = ((13.0f64 / 12.0).powi(5) - 1.0).sqrt() / (n as f64).sqrt();
        let mut firsts = Vec::new();
        for r in 0..8 {
            let plan = SobolPlan::scrambled(5, 11, r);
            firsts.push(plan.point(0)[0]);
            let mean = (0..n)
                .map(|i| plan.point(i).iter().map(|x| 0.5 + x).product::<f64>())
                .sum::<f64>()
                / n as f64;
            assert!((mean - 1.0).abs() < 0.1 * mc_se, "replicate {r}: {mean}");
        }
        firsts.dedup();
        assert_eq!(firsts.len(), 8);
    }
}
