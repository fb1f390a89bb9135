//! `tether-optim`: certified optimal tether length laws and thrust for the rigid tether of
//! Aslanov & Pikalov §II — sampled LPs solved by Clarabel, an exchange of the exact violators,
//! a rigorous certificate, the physical lower bound, Pareto fronts and a verifier — and, for the
//! viscoelastic tether, capture scenarios: evaluation, thrust threshold and feedforward design.
//!
//! Every error names its field relative to the input of the call that reported it
//! ([`OptimError::field`]); a caller that nested that input in a larger document extends the
//! path with [`OptimError::within`].
//!
//! ```
//! use tether_optim::{solve, Problem, Status};
//! let s = solve(&Problem::table1())?; // cosine, 12 terms, F free in [0, 500] N, T_min 1 N
//! assert_eq!(s.status, Status::Optimal);
//! let law = s.optimal().expect("certified");
//! assert!(law.gap_to_bound_percent < 5.0 && law.certificate.certified);
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

mod basis;
mod bound;
mod certificate;
mod design;
mod error;
mod exact;
mod feedback;
mod lp;
mod pareto;
mod polish;
mod problem;
mod progress;
mod scenario;
mod series;
mod solution;
mod solve;
mod sparse;
mod threshold;
mod validate;
mod verify;

pub use bound::{
    least_thrust_any_law, odd_cosine_peak_limit, peak_lower_bound_fixed, peak_lower_bound_range,
    PeakBound,
};
pub use certificate::{BoundCheck, Certificate, Side, MAX_CERT_INTERVALS};
pub use design::{design, Design, DesignIteration};
pub use error::{Input, OptimError, Result};
pub use exact::TIGHTENING_REL;
pub use feedback::{feedback_decision_variables, feedback_design, FeedbackDesign, FeedbackSearch};
pub use pareto::{merge_pareto, pareto, pareto_shard, ParetoShard, START_FRACTION};
pub use problem::{
    Family, Objective, OptimiseSettings, Problem, ThrustRange, ThrustSpec, MAX_FORCE_N,
    MAX_LP_SIZE, MAX_REEL_ACCEL_MPS2, MAX_REEL_SPEED_MPS, MAX_SAMPLES, MAX_TERMS,
};
pub use progress::{Observer, Silent, Tracker};
pub use scenario::{
    evaluate, first_violation, reel_extrema, DesignSettings, ElasticObjective, ElasticProblem,
    ElasticSettings, FeedbackDesignSettings, FeedbackObjective, Forms, ReelExtrema, Requirement,
    Scenario, ScenarioOutcome, Violation, MAX_DESIGN_ITERATIONS, MAX_DESIGN_STARTS,
    MAX_EXTRA_HARMONICS, MAX_FEEDBACK_SCENARIOS, MAX_THRESHOLD_CANDIDATES, MIN_THRUST_TOLERANCE_N,
    OUTPUT_STEP_S, REEL_LIMIT_REL_TOL,
};
pub use solution::{Optimal, Solution, Status};
pub use solve::{solve, solve_on_grid, MAX_EXCHANGE_ROUNDS, MAX_TIGHTENING_ROUNDS};
pub use threshold::{min_thrust, NonMonotone, TestedThrust, Threshold};
pub use verify::{verify, Check, CheckKind, Requirements, Verification};

// Monte Carlo dispersion: distributions and random streams, statistics, the engine.
pub mod dispersion;
pub mod distribution;
// Rare failures: sampling plans, subset simulation, importance sampling, FORM, Sobol indices.
pub mod rare;
pub mod stats;
pub use dispersion::{
    check_record, merge, merge_shards, replay, run_dispersion, scatter, summarize,
    DispersionSettings, DispersionSummary, Shard, ShardResult,
};

// Derivative-free minimisation over a box (CMA-ES), for the feedback designs.
pub mod dfo;

// Robust designs: a mass box (rigid, certified) and the scenario approach (viscoelastic).
pub mod robust;
pub use robust::{
    robust_design, robust_min_thrust, solve_robust, MassBox, RobustDesign, RobustSolution,
    RobustThreshold, Uncertainty,
};
