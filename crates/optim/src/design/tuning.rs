//! The tuning constants of the design search (docs/elastic.md, "Optimised designs").

/// Weight λ of the mean peak in the objective J = max P + λ·mean P.
pub const MEAN_PEAK_WEIGHT: f64 = 0.1;
/// Least smallest-stretch (x1 − x2)/L the LP steps aim for: a margin against grazing contact.
pub const STRETCH_MARGIN: f64 = 0.05;
/// Fraction of the docking-speed and peak limits the LP steps aim for.
pub const LIMIT_FRACTION: f64 = 0.99;
/// Penalty μ on the scaled requirement slacks in the LP.
pub const PENALTY: f64 = 10.0;
/// Weight w of the objective in the restoration LP (before a passing design is found).
pub const RESTORATION_WEIGHT: f64 = 0.01;
/// Shaping times of the shaped seeds (s).
pub const SEED_SHAPING_S: [f64; 1] = [5.0];
/// Seed thrusts, as fractions of the thrust range.
pub const SEED_THRUST_FRACTIONS: [f64; 3] = [0.2, 0.3, 0.5];
/// Terms of the rigid optimiser's cosine law used as a seed reference.
pub const RIGID_SEED_TERMS: usize = 12;
/// Least shaping time the search may use (s).
pub const MIN_SHAPING_S: f64 = 0.5;
/// Bound on each harmonic parameter |θ_j|.
pub const MAX_HARMONIC_STEP: f64 = 1.0;
