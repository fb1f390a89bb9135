//! The `pareto` operation: the front of certified peak tension against work (thrust), point by
//! point in parallel.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use tether_optim::{Observer, OptimiseSettings, Solution, Status};
use tether_sim::SystemParams;

use crate::config::{Config, Optimise};
use crate::error::{ApiError, Result};
use crate::limits::MAX_PARETO_POINTS;
use crate::solve::rigid_problem;

/// The response of `pareto`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ParetoResponse {
    /// The config's name.
    pub config: String,
    /// The system.
    pub system: SystemParams,
    /// The settings (objective ignored: each point minimises the peak at its thrust).
    pub optimise: OptimiseSettings,
    /// Work per newton of thrust, W/F = (m2/m)·L0 (J/N): a point's work is this times its
    /// thrust.
    pub work_per_newton_j: f64,
    /// The points, thrust ascending.
    pub points: Vec<Solution>,
}

impl ParetoResponse {
    /// The front's overall status: optimal when every point is, infeasible when one is, else
    /// not converged.
    pub fn status(&self) -> Status {
        if self.points.iter().all(|s| s.status == Status::Optimal) {
            Status::Optimal
        } else if self.points.iter().any(|s| s.status == Status::Infeasible) {
            Status::Infeasible
        } else {
            Status::NotConverged
        }
    }
}

/// Runs `pareto` with `points` points on a config named `name` (its `optimise.thrust_n` must
/// be a range).
pub fn pareto(
    name: &str,
    cfg: &Config,
    points: usize,
    observer: &dyn Observer,
) -> Result<ParetoResponse> {
    if !(2..=MAX_PARETO_POINTS).contains(&points) {
        return Err(ApiError::invalid(
            "points",
            format!("must be in 2..={MAX_PARETO_POINTS}, got {points}"),
        ));
    }
    let settings = match &cfg.optimise {
        None => OptimiseSettings::default(),
        Some(Optimise::Rigid(s)) => s.clone(),
        Some(Optimise::Viscoelastic(_)) => {
            return Err(ApiError::invalid(
                "optimise.model",
                "pareto fronts are computed for the rigid tether; got \"viscoelastic\"",
            ))
        }
    };
    let problem = rigid_problem(cfg, &settings)?;
    let front = tether_optim::pareto(&problem, points, observer).map_err(|e| {
        // The point count is the call's own argument (`points`), named without an input.
        crate::input::placed(e, |i| match i {
            None => tether_sim::FieldPath::root(),
            other => crate::input::config_place(other, false),
        })
    })?;
    let s = &problem.system;
    crate::finite::checked(ParetoResponse {
        config: name.to_string(),
        system: cfg.system,
        optimise: problem.settings,
        work_per_newton_j: s.debris_mass_kg / s.total_mass() * s.initial_length_m,
        points: front,
    })
}
