//! Robust designs with a stated guarantee: the rigid law certified over a box of masses
//! ([`mass_box`]: exact, by the monotonicity of eq. (10) in each mass), and viscoelastic
//! thresholds and feedforward designs over scenarios drawn from a dispersion ([`sampled`]:
//! the scenario approach of Campi & Garatti, with an a-posteriori Clopper–Pearson check).
//! What each guarantee means and when it does not hold: `docs/robust.md`.

pub mod mass_box;
pub mod sampled;

pub use mass_box::{solve_robust, CornerCertificate, MassBox, RobustSolution};
pub use sampled::{
    design_decision_variables, rerun_feedback_check, robust_design, robust_feedback_design,
    robust_min_thrust, FailedSample, Guarantee, PosterioriCheck, RobustDesign,
    RobustFeedbackDesign, RobustThreshold, Uncertainty,
};
