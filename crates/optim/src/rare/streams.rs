//! The random streams of the rare-event methods: every draw comes from a
//! [`SampleStream`] keyed by (a seed derived from the run's seed, a purpose tag and a stage,
//! an index), so what a chain, a level or a bootstrap resample draws depends on those numbers
//! alone — never on the thread that draws it or on the order of the work.

use crate::distribution::{normal_quantile, SampleStream};

/// SplitMix64's finaliser: a bijective, well-mixing map of 64-bit words.
fn finalise(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// One 64-bit key from several words (SplitMix64 chained over them).
pub(crate) fn mix(words: &[u64]) -> u64 {
    words.iter().fold(0x9e37_79b9_7f4a_7c15, |acc, w| {
        finalise(acc.wrapping_add(0x9e37_79b9_7f4a_7c15) ^ w)
    })
}

/// A small sequential generator (SplitMix64) for the scrambling matrices and permutations,
/// whose numbers are fixed by its key.
#[derive(Debug, Clone)]
pub(crate) struct SplitMix(u64);

impl SplitMix {
    /// The generator keyed by `key`.
    pub(crate) fn new(key: u64) -> Self {
        Self(key)
    }

    /// The next 64-bit word.
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        finalise(self.0)
    }
}

/// What a stream is for: a tag in its key, so two purposes never share numbers.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Purpose {
    /// The samples of a subset simulation's first level.
    SubsetLevel0 = 1,
    /// The Markov chains of a subset-simulation level.
    SubsetChain = 2,
    /// A cross-entropy stage of importance sampling.
    ImportanceStage = 3,
    /// The final importance samples.
    ImportanceFinal = 4,
    /// The A and B matrices of a Saltelli design.
    Saltelli = 5,
    /// A bootstrap resample.
    Bootstrap = 6,
    /// The jitter of a Latin hypercube.
    Latin = 7,
}

/// The stream of item `index` of stage `stage` for `purpose` under `seed`.
pub(crate) fn stream(seed: u64, purpose: Purpose, stage: u64, index: u64) -> SampleStream {
    SampleStream::new(mix(&[seed, purpose as u64, stage]), index)
}

/// `d` independent standard normal numbers: Φ⁻¹ of the stream's next uniforms.
pub(crate) fn normals(stream: &mut SampleStream, d: usize) -> Vec<f64> {
    (0..d).map(|_| normal_quantile(stream.uniform())).collect()
}
