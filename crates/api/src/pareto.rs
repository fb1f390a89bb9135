//! The `pareto` operation: the front of certified peak tension against work (thrust), point by
//! point in parallel.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use tether_optim::{Observer, OptimiseSettings, ParetoShard, Shard, Solution, Status};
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

/// One shard of a front (`pareto_shard`): the response's fields with this shard's points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParetoShardResponse {
    /// The config's name.
    pub config: String,
    /// The system.
    pub system: SystemParams,
    /// The settings (objective ignored: each point minimises the peak at its thrust).
    pub optimise: OptimiseSettings,
    /// Work per newton of thrust, W/F = (m2/m)·L0 (J/N).
    pub work_per_newton_j: f64,
    /// Which points of the front, and their solutions.
    pub part: ParetoShard,
}

/// Runs `pareto` with `points` points on a config named `name` (its `optimise.thrust_n` must
/// be a range).
pub fn pareto(
    name: &str,
    cfg: &Config,
    points: usize,
    observer: &dyn Observer,
) -> Result<ParetoResponse> {
    let whole = shard_of(name, cfg, points, Shard::WHOLE, observer)?;
    pareto_merge(&[whole])
}

/// Shard K/N of `pareto`: the points with index i ≡ K (mod N) of the front
/// (docs/service.md, "Shards"). [`pareto_merge`] of shards `0..N` is exactly [`pareto`].
pub fn pareto_shard(
    name: &str,
    cfg: &Config,
    points: usize,
    shard: Shard,
    observer: &dyn Observer,
) -> Result<ParetoShardResponse> {
    // A shard document is finite as a response is (its paths are the shard's own).
    shard_of(name, cfg, points, shard, observer).and_then(crate::finite::checked)
}

/// [`pareto_shard`] before its finiteness check: [`pareto`] checks the merged front instead,
/// so that a non-finite number is named at its point (`points[i]`).
fn shard_of(
    name: &str,
    cfg: &Config,
    points: usize,
    shard: Shard,
    observer: &dyn Observer,
) -> Result<ParetoShardResponse> {
    cfg.refuse_law_plan("pareto")?;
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
    let part = tether_optim::pareto_shard(&problem, points, shard, observer).map_err(|e| {
        // The point count and the shard are the call's own arguments, named without an input.
        crate::input::placed(e, |i| match i {
            None => tether_sim::FieldPath::root(),
            other => crate::input::config_place(other, false),
        })
    })?;
    let s = &problem.system;
    Ok(ParetoShardResponse {
        config: name.to_string(),
        system: cfg.system,
        optimise: problem.settings,
        work_per_newton_j: s.debris_mass_kg / s.total_mass() * s.initial_length_m,
        part,
    })
}

/// The front of shards `0..N` of one `pareto` run, given in any order: every shard once, all
/// of the same config, system and settings.
pub fn pareto_merge(shards: &[ParetoShardResponse]) -> Result<ParetoResponse> {
    let Some(first) = shards.first() else {
        return Err(ApiError::invalid("shards", "there are no shards to merge"));
    };
    for (k, s) in shards.iter().enumerate() {
        let same = s.config == first.config
            && s.system == first.system
            && s.optimise == first.optimise
            && s.work_per_newton_j.to_bits() == first.work_per_newton_j.to_bits();
        if !same {
            return Err(ApiError::invalid(
                tether_sim::FieldPath::root().key("shards").index(k),
                format!(
                    "shard {} is of another front than shard {} (its config, system or \
                     settings differ)",
                    s.part.shard, first.part.shard
                ),
            ));
        }
    }
    let parts: Vec<ParetoShard> = shards.iter().map(|s| s.part.clone()).collect();
    let points = tether_optim::merge_pareto(&parts).map_err(ApiError::from)?;
    crate::finite::checked(ParetoResponse {
        config: first.config.clone(),
        system: first.system,
        optimise: first.optimise.clone(),
        work_per_newton_j: first.work_per_newton_j,
        points,
    })
}
