//! `tether-optim`: certified optimal tether length laws and thrust for the rigid tether of
//! Aslanov & Pikalov §II — sampled LPs solved by Clarabel, an exchange of the exact violators,
//! a rigorous certificate, the physical lower bound, Pareto fronts and a verifier.
//!
//! ```
//! use tether_optim::{solve, Problem, Status};
//! let s = solve(&Problem::table1())?; // cosine, 12 terms, F free in [0, 500] N, T_min 1 N
//! assert_eq!(s.status, Status::Optimal);
//! assert!(s.gap_to_bound_percent.unwrap() < 5.0);
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

mod basis;
pub mod bound;
pub mod certificate;
pub mod error;
mod lp;
pub mod pareto;
pub mod problem;
mod progress;
pub mod series;
pub mod solution;
pub mod solve;
pub mod verify;

pub use bound::PeakBound;
pub use certificate::{BoundCheck, Certificate, Side};
pub use error::{OptimError, Result};
pub use pareto::pareto;
pub use problem::{Family, Objective, OptimiseSettings, Problem, ThrustRange, ThrustSpec};
pub use progress::{Observer, Silent, Tracker};
pub use solution::{Solution, Status};
pub use solve::{solve, solve_on_grid};
pub use verify::{verify, Check, Requirements, Verification};

// Viscoelastic capture scenarios (issue 4): evaluation, thrust threshold, feedforward design.
pub mod design;
pub mod scenario;
pub mod threshold;
pub use design::{design, Design};
pub use scenario::{
    evaluate, first_violation, ElasticObjective, ElasticSettings, Forms, Requirement, Scenario,
    ScenarioOutcome, Violation,
};
pub use threshold::{min_thrust, Threshold};

// Monte Carlo dispersion: distributions and random streams, statistics, the engine.
pub mod dispersion;
pub mod distribution;
pub mod stats;
pub use dispersion::{
    merge, merge_shards, replay, run_dispersion, scatter, summarize, DispersionSettings,
    DispersionSummary, Shard, ShardResult,
};

// Robust designs: a mass box (rigid, certified) and the scenario approach (viscoelastic).
pub mod robust;
pub use robust::{
    robust_design, robust_min_thrust, solve_robust, MassBox, RobustDesign, RobustSolution,
    RobustThreshold, Uncertainty,
};
