//! Robust viscoelastic designs by the scenario approach (Campi & Garatti): [`Uncertainty`]
//! (the dispersed parameters, ε, β, the check), the drawn [`Scenario`]s, [`robust_min_thrust`]
//! and [`robust_design`], and what their results guarantee ([`Guarantee`]) and observed
//! ([`PosterioriCheck`]). See `docs/robust.md`, "Viscoelastic tether: the scenario approach".

// Uncertainty: the dispersed parameters, ε, β, the check's size; the drawn scenarios.
mod settings;
// The a-priori guarantee of the scenario count.
mod guarantee;
// The a-posteriori check on fresh samples.
mod check;
// The robust thrust threshold of a law.
mod threshold;
// The robust feedforward design.
mod design;
// The robust feedback design.
mod feedback;

pub use check::{FailedSample, PosterioriCheck, LISTED_FAILURES};
pub use design::{design_decision_variables, robust_design, RobustDesign};
pub use feedback::{rerun_feedback_check, robust_feedback_design, RobustFeedbackDesign};
pub use guarantee::Guarantee;
pub use settings::{Uncertainty, MAX_CHECK_SAMPLES, MAX_SCENARIOS};
pub use threshold::{robust_min_thrust, RobustThreshold};
