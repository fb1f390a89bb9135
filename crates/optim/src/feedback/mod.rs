//! The feedback design (docs/feedback.md, "Designing the gains"): the gains (k_T, k_L) of a
//! `tension_feedback` law, and the thrust when it is free, chosen by CMA-ES ([`crate::dfo`]) to
//! minimise the largest peak tension (or the largest work of the tension) over capture
//! scenarios, subject in every scenario × form to the requirements of the `optimise` section
//! (no collision before docking, docking, docking speed, slack after the settling time,
//! docking window). A candidate's requirement slacks are aggregated into one violation and
//! candidates are ranked feasibility-first (or by a penalty), so a passing design is preferred
//! to any failing one.

// The decision vector: its box, and the law and thrust it stands for.
mod space;
// The search and its answer.
mod search;

pub(crate) use search::design_over;
pub use search::{feedback_design, FeedbackDesign, FeedbackSearch};
pub use space::feedback_decision_variables;
