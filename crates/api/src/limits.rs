//! The bounds every request is checked against before any work starts: sizes that drive cost
//! (coefficients, scenarios, points, trajectory samples, document bytes) and the physically
//! meaningful range of each system parameter. `docs/limits.md` lists them all in one table.

use tether_sim::{Model, SimSettings, SystemParams};

use crate::error::{ApiError, Result};

/// Largest request document (bytes). A config is a few kilobytes; the largest legitimate
/// input, a result with its scenario outcomes, is well under 1 MiB.
pub const MAX_DOCUMENT_BYTES: usize = 4 << 20;

/// Most coefficients a law may have: the optimiser's own limit, so every law it returns can be
/// simulated and verified (exact extrema cost O(n³) in the number of terms).
pub const MAX_LAW_COEFFICIENTS: usize = tether_optim::MAX_TERMS;

/// Most capture scenarios an `optimise` section may list: each is simulated under each tension
/// form at every candidate thrust or design iteration.
pub const MAX_SCENARIOS: usize = 64;

/// Most points of a Pareto front (each is a certified solve of a few milliseconds).
pub const MAX_PARETO_POINTS: usize = 1000;

/// Most samples of an output trajectory, duration / `simulation.output_step_s` (each sample is
/// about 150 bytes of JSON).
pub const MAX_TRAJECTORY_SAMPLES: f64 = 1e6;

/// Physically meaningful ranges of the system's parameters: (field, least, largest, why).
/// Outside them the models' numbers overflow or the run takes unbounded time.
pub const SYSTEM_RANGES: [(&str, f64, f64, &str); 7] = [
    (
        "tug_mass_kg",
        1e-3,
        1e7,
        "from a gram to ten thousand tonnes",
    ),
    (
        "debris_mass_kg",
        1e-3,
        1e7,
        "from a gram to ten thousand tonnes",
    ),
    ("thrust_n", -1e7, 1e7, "|F| up to ten meganewtons"),
    (
        "initial_length_m",
        1e-3,
        1e6,
        "from a millimetre to a thousand kilometres",
    ),
    ("duration_s", 1e-3, 1e6, "up to about eleven days"),
    (
        "tether.stiffness_n",
        0.0,
        1e10,
        "EA up to 1e10 N (a steel cable of 0.05 m²)",
    ),
    ("tether.damping_ns", 0.0, 1e10, "C up to 1e10 N·s"),
];

fn value_of(p: &SystemParams, field: &str) -> f64 {
    match field {
        "tug_mass_kg" => p.tug_mass_kg,
        "debris_mass_kg" => p.debris_mass_kg,
        "thrust_n" => p.thrust_n,
        "initial_length_m" => p.initial_length_m,
        "duration_s" => p.duration_s,
        "tether.stiffness_n" => p.tether.stiffness_n,
        _ => p.tether.damping_ns,
    }
}

/// Validates a system: the library's own checks (finite, positive), then [`SYSTEM_RANGES`].
/// Paths are relative to the system (`tether.stiffness_n`).
pub fn check_system(p: &SystemParams) -> Result<()> {
    p.validate()?;
    for (field, lo, hi, why) in SYSTEM_RANGES {
        let v = value_of(p, field);
        if !(lo..=hi).contains(&v) {
            return Err(ApiError::invalid(
                field,
                format!("must be in [{lo:e}, {hi:e}] ({why}), got {v:e}"),
            ));
        }
    }
    Ok(())
}

/// Checks a list's length against `max`, naming `field`.
pub fn check_len(field: &str, len: usize, max: usize, why: &str) -> Result<()> {
    if len > max {
        Err(ApiError::invalid(
            field,
            format!("has {len} entries, more than the limit of {max} ({why})"),
        ))
    } else {
        Ok(())
    }
}

/// Checks the size of a run's output trajectory (paths relative to the settings).
pub fn check_trajectory(settings: &SimSettings, duration_s: f64) -> Result<()> {
    let samples = duration_s / settings.output_step_s;
    if samples > MAX_TRAJECTORY_SAMPLES {
        return Err(ApiError::invalid(
            "output_step_s",
            format!(
                "gives {samples:.3e} trajectory samples over {duration_s} s, more than the limit \
                 of {MAX_TRAJECTORY_SAMPLES:e}: use output_step_s >= {:e} s",
                duration_s / MAX_TRAJECTORY_SAMPLES
            ),
        ));
    }
    if settings.model == Model::Viscoelastic && settings.docking_radius_m <= 0.0 {
        return Err(ApiError::invalid(
            "docking_radius_m",
            format!("must be > 0, got {}", settings.docking_radius_m),
        ));
    }
    Ok(())
}
