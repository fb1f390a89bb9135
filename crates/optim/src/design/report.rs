//! What a design reports: the answer and the history of its iterations.

use crate::scenario::ScenarioOutcome;
use crate::solution::Status;
use serde::{Deserialize, Serialize};
use tether_sim::LawSpec;

/// One search iteration, for the result's history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct DesignIteration {
    /// Which start (0: the best seed).
    pub start: usize,
    /// Iteration (1-based, within its start).
    pub iteration: usize,
    /// Whether a step was accepted.
    pub accepted: bool,
    /// The current design passes every scenario × form.
    pub passes: bool,
    /// Largest peak tension over scenarios × forms at the current design (N).
    pub peak_tension_n: f64,
    /// Mean peak over scenarios × forms (N).
    pub mean_peak_tension_n: f64,
    /// Scaled violation (0 when passing).
    pub violation: f64,
    /// Thrust (N).
    pub thrust_n: f64,
    /// Trust radius after the iteration, relative to its initial value.
    pub trust_radius: f64,
    /// Improvement of J the LP predicted at the accepted (or last tried) step (N).
    pub predicted_n: f64,
}

/// The answer of [`design`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Design {
    /// `optimal` (converged, passes), `not_converged` (passes, stopped by the iteration limit)
    /// or `infeasible` (no simulated design passed).
    pub status: Status,
    /// Why, or a note.
    pub message: Option<String>,
    /// The law (an `elastic_feedforward` spec `simulate` accepts); `null` if infeasible.
    pub law: Option<LawSpec>,
    /// Its thrust (N); `null` if infeasible.
    pub thrust_n: Option<f64>,
    /// Largest peak tension over scenarios × forms (N).
    pub peak_tension_n: Option<f64>,
    /// Where it occurs, `scenario/form`.
    pub peak_scenario: Option<String>,
    /// Mean peak over scenarios × forms (N).
    pub mean_peak_tension_n: Option<f64>,
    /// Outcomes of the returned design (of the closest candidate when infeasible).
    pub scenarios: Vec<ScenarioOutcome>,
    /// When infeasible: the candidate with the least violation, and its thrust.
    pub closest_law: Option<LawSpec>,
    /// Its thrust (N).
    pub closest_thrust_n: Option<f64>,
    /// The seed the search started from.
    pub seed: String,
    /// Trust-region iterations, over all starts.
    pub iterations: usize,
    /// Simulations run (scenario × form runs).
    pub simulations: usize,
    /// LPs solved by Clarabel.
    pub lp_solves: usize,
    /// One entry per iteration.
    pub history: Vec<DesignIteration>,
}
