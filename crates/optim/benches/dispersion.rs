//! Criterion benchmark of the Monte Carlo dispersion engine.
fn main() {}
