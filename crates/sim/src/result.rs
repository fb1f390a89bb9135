//! What a run produces: trajectory samples, events, the summary and the running tension
//! extremes, shared by the rigid and viscoelastic models.

use crate::events::{Event, EventKind};
use crate::params::TensionForm;
use crate::settings::{Integrator, Model};
use serde::{Deserialize, Serialize};

/// One trajectory sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Sample {
    /// t (s).
    pub time_s: f64,
    /// x1 (m).
    pub tug_position_m: f64,
    /// x2 (m).
    pub debris_position_m: f64,
    /// ẋ1 (m/s).
    pub tug_velocity_mps: f64,
    /// ẋ2 (m/s).
    pub debris_velocity_mps: f64,
    /// Commanded length L (m).
    pub length_m: f64,
    /// Tension T (N).
    pub tension_n: f64,
}

/// Where and how the bodies docked.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Docking {
    /// Docking time (s).
    pub time_s: f64,
    /// |ẋ1 − ẋ2| at docking (m/s).
    pub relative_speed_mps: f64,
    /// Separation at docking (m).
    pub separation_m: f64,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// The bodies docked.
    Docking,
    /// They collided (and the run was told to stop at collisions).
    Collision,
    /// The commanded length reached the floor before docking.
    LengthFloor,
}

/// The run's headline numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Summary {
    /// `rigid` or `viscoelastic`.
    pub model: Model,
    /// The integrator (`null` for the rigid closed form).
    pub integrator: Option<Integrator>,
    /// The tension form (`null` for the rigid model).
    pub tension_form: Option<TensionForm>,
    /// Largest tension over the run (N): exact for the rigid model; for the viscoelastic model
    /// the largest at step ends and events.
    pub peak_tension_n: f64,
    /// When it occurred (s).
    pub peak_tension_time_s: f64,
    /// Smallest tension over the run (N), found as the peak.
    pub min_tension_n: f64,
    /// When it occurred (s).
    pub min_tension_time_s: f64,
    /// Work done by the tether on the bodies, −∫ T ḋ dt (J), up to the end of the run.
    pub tether_work_j: f64,
    /// Work of the winch on the bodies and the tether's elastic energy, ∫ −EA L̇ (ε + ε²/2) dt
    /// while taut (J): with C = 0 and F = 0 it equals the change of kinetic plus elastic energy.
    /// `null` for the rigid model.
    pub winch_work_j: Option<f64>,
    /// Whether any collision occurred before the run ended.
    pub collided: bool,
    /// Time of the first collision (s), or `null`.
    pub first_collision_s: Option<f64>,
    /// Number of collisions seen.
    pub collisions: usize,
    /// Intervals [start, end] (s) during which the tether was slack (for the rigid model: where
    /// the law would need a negative tension).
    pub slack_intervals: Vec<[f64; 2]>,
    /// Docking time and speed, or `null` when the bodies did not dock.
    pub docking: Option<Docking>,
    /// Why the run ended.
    pub end_reason: EndReason,
    /// Time at which the run ended (s).
    pub end_time_s: f64,
    /// State at the end of the run.
    pub final_state: Sample,
    /// Accepted steps (0 for the rigid closed form).
    pub steps: u64,
    /// Rejected steps (Dormand–Prince).
    pub rejected_steps: u64,
}

/// Everything a run produces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SimResult {
    /// Headline numbers.
    pub summary: Summary,
    /// Events in time order.
    pub events: Vec<Event>,
    /// Samples at the output interval, plus the final state.
    pub trajectory: Vec<Sample>,
}



/// Running extremes of the tension.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Extremes {
    pub max: (f64, f64),
    pub min: (f64, f64),
}

impl Extremes {
    pub(crate) fn new(t: f64, v: f64) -> Self {
        Self {
            max: (v, t),
            min: (v, t),
        }
    }
    #[inline]
    pub(crate) fn add(&mut self, t: f64, v: f64) {
        if v > self.max.0 {
            self.max = (v, t);
        }
        if v < self.min.0 {
            self.min = (v, t);
        }
    }
}

/// Assembles a [`SimResult`] from a run's pieces (shared by the rigid and viscoelastic runs).
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish(
    model: Model,
    integrator: Option<Integrator>,
    tension_form: Option<TensionForm>,
    ext: Extremes,
    tether_work_j: f64,
    slack_intervals: Vec<[f64; 2]>,
    events: Vec<Event>,
    end_reason: EndReason,
    final_state: Sample,
    trajectory: Vec<Sample>,
    (steps, rejected_steps): (u64, u64),
) -> SimResult {
    let collisions: Vec<&Event> = events
        .iter()
        .filter(|e| e.kind == EventKind::Collision)
        .collect();
    let docking = events
        .iter()
        .find(|e| e.kind == EventKind::Docking)
        .map(|e| Docking {
            time_s: e.time_s,
            relative_speed_mps: e.relative_speed_mps,
            separation_m: e.separation_m,
        });
    SimResult {
        summary: Summary {
            model,
            integrator,
            tension_form,
            peak_tension_n: ext.max.0,
            peak_tension_time_s: ext.max.1,
            min_tension_n: ext.min.0,
            min_tension_time_s: ext.min.1,
            tether_work_j,
            winch_work_j: None,
            collided: !collisions.is_empty(),
            first_collision_s: collisions.first().map(|e| e.time_s),
            collisions: collisions.len(),
            slack_intervals,
            docking,
            end_reason,
            end_time_s: final_state.time_s,
            final_state,
            steps,
            rejected_steps,
        },
        events,
        trajectory,
    }
}
