//! The bounds every request is checked against before any work starts: sizes that drive cost
//! (coefficients, scenarios, points, trajectory samples, document bytes) and the physically
//! meaningful range of each parameter, which the registry (`tether_sim::Param`) declares.
//! `docs/limits.md` lists them all in one table.

use tether_sim::{InitialState, Model, Param, Section, SimSettings, SystemParams};

use crate::error::{ApiError, Result};
use tether_sim::number;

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

/// Most integration steps one viscoelastic run may be made to take by its step settings:
/// duration / `step_s` (RK4) or duration / `max_step_s` (Dormand–Prince). Above it a run
/// cannot end in reasonable time (the default is 5e4 RK4 steps for Table 1's 50 s).
pub const MAX_INTEGRATION_STEPS: f64 = 1e7;

/// Largest rigid LP, `optimise.samples` × `optimise.terms`: its rows times its columns drive
/// the cost of each exchange round.
pub const MAX_LP_SIZE: usize = 120_000;

/// Largest thrust an `optimise` section may fix or search up to (N): the range of
/// `system.thrust_n` (a wider bracket makes the threshold's bisection rounds overflow).
pub const MAX_THRUST_N: f64 = 1e7;

/// Validates a system: the library's own checks (finite, positive), then the physical range
/// of each of its registry parameters ([`tether_sim::Param::range`], listed in
/// docs/limits.md). Paths are relative to the system (`tether.stiffness_n`).
pub fn check_system(p: &SystemParams) -> Result<()> {
    p.validate()?;
    let init = InitialState::at_rest(p.initial_length_m);
    check_ranges(Section::System, p, &init)
}

/// Validates an initial state's values against their registry ranges (paths relative to the
/// state, `tug_velocity_mps`); the state's own checks are [`InitialState::validate`].
pub fn check_initial(initial: &InitialState) -> Result<()> {
    check_ranges(Section::InitialState, &SystemParams::table1(), initial)
}

fn check_ranges(section: Section, p: &SystemParams, init: &InitialState) -> Result<()> {
    for param in Param::of(section) {
        let v = param.get(p, init);
        let range = param.range();
        if !range.contains(v) {
            return Err(ApiError::invalid(
                param.path(),
                format!("{}, got {}", range.requirement(), number(v)),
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

/// Checks that a viscoelastic run's step settings let it end: the least number of steps they
/// force over `duration_s` is at most [`MAX_INTEGRATION_STEPS`] and at most `max_steps`
/// (paths relative to the settings). The rigid model takes no steps.
pub fn check_steps(settings: &SimSettings, duration_s: f64) -> Result<()> {
    if settings.model != Model::Viscoelastic {
        return Ok(());
    }
    let (field, step) = match settings.integrator {
        tether_sim::Integrator::Rk4 => ("step_s", settings.step_s),
        tether_sim::Integrator::Dopri5 => match settings.max_step_s {
            Some(m) => ("max_step_s", m),
            None => return Ok(()),
        },
    };
    let steps = duration_s / step;
    // `max_steps` is a u64; as f64 it is exact up to 2^53 and close enough beyond.
    let budget = MAX_INTEGRATION_STEPS.min(settings.max_steps as f64);
    if steps > budget {
        return Err(ApiError::invalid(
            field,
            format!(
                "{} s gives at least {} integration steps over {} s, more than the limit of {} \
                 (the least of {} and max_steps): use {field} >= {} s",
                number(step),
                number(steps.ceil()),
                number(duration_s),
                number(budget),
                number(MAX_INTEGRATION_STEPS),
                number(duration_s / budget)
            ),
        ));
    }
    Ok(())
}

/// Checks that a docking radius is below the initial length L0: a larger one docks the bodies
/// before the manoeuvre starts (path `docking_radius_m`, relative to the settings).
pub fn check_docking(docking_radius_m: f64, initial_length_m: f64) -> Result<()> {
    if docking_radius_m >= initial_length_m {
        return Err(ApiError::invalid(
            "docking_radius_m",
            format!(
                "must be below system.initial_length_m = {} m (the bodies would dock before \
                 the manoeuvre starts), got {}",
                number(initial_length_m),
                number(docking_radius_m)
            ),
        ));
    }
    Ok(())
}

/// Checks a rigid LP's size, `samples` × `terms` <= [`MAX_LP_SIZE`] (path `samples`,
/// relative to the settings).
pub fn check_lp_size(samples: usize, terms: usize) -> Result<()> {
    let size = samples.saturating_mul(terms);
    if size > MAX_LP_SIZE {
        return Err(ApiError::invalid(
            "samples",
            format!(
                "{samples} samples × {terms} terms = {size} is more than the limit of \
                 {MAX_LP_SIZE} (samples × terms: the LP's size drives each exchange round): use \
                 samples <= {} with {terms} terms",
                MAX_LP_SIZE / terms.max(1)
            ),
        ));
    }
    Ok(())
}

/// Every bound on a simulation's settings: the trajectory's size, the steps and the docking
/// radius (paths relative to the settings).
pub fn check_run(settings: &SimSettings, system: &SystemParams) -> Result<()> {
    check_trajectory(settings, system.duration_s)?;
    check_steps(settings, system.duration_s)?;
    check_docking(settings.docking_radius_m, system.initial_length_m)
}

/// Checks an `optimise.thrust_n` against [`MAX_THRUST_N`] (path `thrust_n` or `thrust_n.max`,
/// relative to the settings; their other bounds are the optimiser's).
pub fn check_thrust(spec: &tether_optim::ThrustSpec) -> Result<()> {
    let (field, v) = match spec {
        tether_optim::ThrustSpec::Fixed(f) => ("thrust_n", *f),
        tether_optim::ThrustSpec::Range(r) => ("thrust_n.max", r.max),
    };
    if v > MAX_THRUST_N {
        return Err(ApiError::invalid(
            field,
            format!(
                "must be <= {} N (the range of system.thrust_n), got {}",
                number(MAX_THRUST_N),
                number(v)
            ),
        ));
    }
    Ok(())
}
