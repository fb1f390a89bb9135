//! What a run produces: trajectory samples, events, the summary and the running tension
//! extremes, shared by the rigid and viscoelastic models.

use crate::events::{Event, EventKind};
use crate::params::TensionForm;
use crate::settings::{Integrator, Model};
use serde::{Deserialize, Serialize};

/// What a trajectory point is: a regular output sample, an event, a located tension extremum
/// or the end of the run.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum SampleKind {
    /// A sample at the output interval (`output_step_s`), or the run's start.
    #[default]
    Output,
    /// A collision.
    Collision,
    /// The tether went slack.
    Slack,
    /// The tether went taut.
    Taut,
    /// The bodies docked.
    Docking,
    /// The commanded length reached the floor.
    LengthFloor,
    /// The run's largest tension ([`Summary::peak_tension_n`]).
    PeakTension,
    /// The run's smallest tension ([`Summary::min_tension_n`]).
    MinTension,
    /// The end of a run that did not end at an event.
    End,
}

impl SampleKind {
    /// Whether this is a regular output sample (the kind left out of the JSON).
    pub fn is_output(&self) -> bool {
        *self == Self::Output
    }
}

impl From<EventKind> for SampleKind {
    fn from(kind: EventKind) -> Self {
        match kind {
            EventKind::Collision => Self::Collision,
            EventKind::Slack => Self::Slack,
            EventKind::Taut => Self::Taut,
            EventKind::Docking => Self::Docking,
            EventKind::LengthFloor => Self::LengthFloor,
        }
    }
}

/// One trajectory point: the state, the commanded length and the tension at one time.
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
    /// What the point is; left out of the JSON (and absent from the CSV columns) for a
    /// regular output sample.
    #[serde(default, skip_serializing_if = "SampleKind::is_output")]
    pub kind: SampleKind,
}

impl Sample {
    /// The numeric columns of a sample, in field order, named as its JSON keys: the CSV
    /// header and the Python columns are these (a test checks them against the JSON).
    pub const COLUMNS: [&'static str; 7] = [
        "time_s",
        "tug_position_m",
        "debris_position_m",
        "tug_velocity_mps",
        "debris_velocity_mps",
        "length_m",
        "tension_n",
    ];

    /// The values of [`Sample::COLUMNS`], in the same order.
    pub fn values(&self) -> [f64; 7] {
        [
            self.time_s,
            self.tug_position_m,
            self.debris_position_m,
            self.tug_velocity_mps,
            self.debris_velocity_mps,
            self.length_m,
            self.tension_n,
        ]
    }

    /// The same point marked as `kind`.
    #[must_use]
    pub fn marked(mut self, kind: SampleKind) -> Self {
        self.kind = kind;
        self
    }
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
    /// A closed-loop run reached its horizon (twice the reference's duration) without docking
    /// or reaching the floor.
    TimeLimit,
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
    /// the largest at step ends, events and output samples. The trajectory holds it as a point.
    pub peak_tension_n: f64,
    /// When it occurred (s).
    pub peak_tension_time_s: f64,
    /// Smallest tension over the run (N), found as the peak.
    pub min_tension_n: f64,
    /// When it occurred (s).
    pub min_tension_time_s: f64,
    /// Least separation x1 − x2 over the run (m): the least of the step ends, events and each
    /// minimum inside a step, located on the step's interpolant where ẋ1 − ẋ2 rises through
    /// zero (exact for the rigid model). For a run stopped at a collision it is how far past
    /// contact the separation goes (≤ 0): the bodies' trajectory is followed past contact to
    /// the separation's next minimum, so the margin to a collision is continuous across it.
    pub least_separation_m: f64,
    /// When it occurred (s).
    pub least_separation_time_s: f64,
    /// Least separation before the final approach (m): the least x1 − x2 from the start up to
    /// the run's last *slack minimum*, a minimum of the separation inside a step (located as
    /// for `least_separation_m`) while the tether is slack, where only the thrust acts and
    /// turns the closing bodies round; the initial separation when the run has none. A
    /// collision happens in slack (x1 − x2 < L there), so a run that collides has it ≤ 0; a
    /// run that docks after a slack dip has the dip, not the docking radius that ends its
    /// least separation (docs/model.md, "Clearance").
    pub clearance_m: f64,
    /// When it occurred (s).
    pub clearance_time_s: f64,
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
    /// In time order: samples at the output interval, every event, the run's peak and minimum
    /// tension (the [`Summary`] values, so plots and CSV show them however coarse the output
    /// interval), and the final state. Each point's [`Sample::kind`] says which it is.
    pub trajectory: Vec<Sample>,
    /// For a feedback law: the controller's record at each sample instant and the energy
    /// balance; absent (and left out of the JSON) for an open-loop law. In a feedback run the
    /// trajectory's `length_m` is the winch's actual free length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control: Option<ControlRecord>,
}

/// What the controller of a feedback law saw and did, and where the energy went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ControlRecord {
    /// One entry per controller sample instant, in time order.
    pub samples: Vec<ControlSample>,
    /// Largest |w| over the run (m/s), at step ends.
    pub max_payout_rate_mps: f64,
    /// Largest |ẇ| over the run (m/s²), at step ends.
    pub max_winch_accel_mps2: f64,
    /// The energy balance of the run.
    pub energy: EnergyBalance,
}

/// The controller at one sample instant t_k.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ControlSample {
    /// t_k (s).
    pub time_s: f64,
    /// The rate command u at t_k, before the winch's speed limit (m/s).
    pub command_mps: f64,
    /// The payout rate w = L̇ (m/s).
    pub payout_rate_mps: f64,
    /// The free length L (m).
    pub length_m: f64,
    /// The reference length L_ref (m).
    pub reference_length_m: f64,
    /// The true tension T (N).
    pub tension_n: f64,
    /// The measured tension T_m of this sample (N), before any delay.
    pub measured_tension_n: f64,
    /// The reference tension T_ref (N).
    pub reference_tension_n: f64,
    /// The measured range (m), when a range sensor is fitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured_range_m: Option<f64>,
}

/// Where the thrust's work went over a run (J): thrust work = ΔKE + ΔU + damping + winch +
/// clamp, up to the integrator's error (the residual). U = ½ (EA/L)(r − L)² while taut.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EnergyBalance {
    /// ∫ F ẋ1 dt.
    pub thrust_work_j: f64,
    /// Change of kinetic energy.
    pub kinetic_change_j: f64,
    /// Change of elastic energy U.
    pub elastic_change_j: f64,
    /// Energy dissipated by the tether's damping, ∫ C ε̇ ṙ dt while taut.
    pub damping_j: f64,
    /// Energy the winch took out, ∫ EA (ε + ε²/2) w dt while taut (−∫ ∂U/∂L · w dt).
    pub winch_absorbed_j: f64,
    /// Where `no_compression` clamps a pushing tension to zero: ∫ (T − EA ε − C ε̇) ṙ dt.
    pub clamp_j: f64,
    /// Thrust work minus the sum of the others.
    pub residual_j: f64,
}

/// Running extremes of the tension, with the state at each.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Extremes {
    /// The point of largest tension so far.
    pub peak: Sample,
    /// The point of smallest tension so far.
    pub min: Sample,
}

impl Extremes {
    /// Both extremes at one point.
    pub(crate) fn new(s: Sample) -> Self {
        Self {
            peak: s.marked(SampleKind::PeakTension),
            min: s.marked(SampleKind::MinTension),
        }
    }

    /// Takes tension `v` into account; `point` makes its sample, only when `v` is a new extreme.
    #[inline]
    pub(crate) fn add(&mut self, v: f64, point: impl FnOnce() -> Sample) {
        if v > self.peak.tension_n {
            self.peak = point().marked(SampleKind::PeakTension);
            self.peak.tension_n = v;
        } else if v < self.min.tension_n {
            self.min = point().marked(SampleKind::MinTension);
            self.min.tension_n = v;
        }
    }
}

/// What a run has recorded, assembled into a [`SimResult`] by [`Record::finish`] (shared by
/// the rigid and viscoelastic runs).
#[derive(Debug)]
pub(crate) struct Record {
    /// `rigid` or `viscoelastic`.
    pub model: Model,
    /// The integrator, if any.
    pub integrator: Option<Integrator>,
    /// The tension form, if any.
    pub tension_form: Option<TensionForm>,
    /// The tension extremes.
    pub extremes: Extremes,
    /// Events in time order.
    pub events: Vec<Event>,
    /// The state at each event, in the same order.
    pub event_points: Vec<Sample>,
    /// Regular output samples in time order.
    pub samples: Vec<Sample>,
    /// Slack intervals.
    pub slack_intervals: Vec<[f64; 2]>,
    /// Accepted and rejected steps.
    pub steps: (u64, u64),
    /// The least separation x1 − x2 and its time ([`Summary::least_separation_m`]).
    pub least_separation: (f64, f64),
    /// The clearance and its time ([`Summary::clearance_m`]).
    pub clearance: Clearance,
}

/// The least separation before the final approach ([`Summary::clearance_m`]), kept as a run
/// goes: each minimum of the separation located inside a step while slack extends its window
/// to that minimum.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clearance {
    /// The value (m) and its time (s).
    pub least: (f64, f64),
}

impl Clearance {
    /// At the start, separation `d0` at t = 0.
    pub(crate) fn start(d0: f64) -> Self {
        Self { least: (d0, 0.0) }
    }

    /// A minimum `(d, t)` of the separation inside a step; `before` is the least separation
    /// before that step (the separation falls from the step's start to the minimum, so the
    /// least up to it is the lesser of the two). Only a minimum while `slack` counts.
    #[inline]
    pub(crate) fn note_minimum(&mut self, slack: bool, before: (f64, f64), d: f64, t: f64) {
        if slack {
            self.least = if d < before.0 { (d, t) } else { before };
        }
    }
}

impl Record {
    /// The result of a run that ended for `end_reason` in `final_state`, with tether work
    /// `tether_work_j` and winch work `winch_work_j`.
    pub(crate) fn finish(
        self,
        end_reason: EndReason,
        final_state: Sample,
        tether_work_j: f64,
        winch_work_j: Option<f64>,
    ) -> SimResult {
        let Self {
            model,
            integrator,
            tension_form,
            extremes,
            events,
            event_points,
            mut samples,
            slack_intervals,
            steps: (steps, rejected_steps),
            least_separation,
            clearance,
        } = self;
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
        let (first_collision_s, n_collisions) =
            (collisions.first().map(|e| e.time_s), collisions.len());
        // Merge the marked points into the output samples; the sort is stable, so at equal
        // times a regular sample comes first, then events, then the extremes.
        samples.extend(event_points);
        samples.push(extremes.peak);
        samples.push(extremes.min);
        samples.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        if samples.last().is_none_or(|s| s.time_s < final_state.time_s) {
            samples.push(final_state.marked(SampleKind::End));
        }
        SimResult {
            summary: Summary {
                model,
                integrator,
                tension_form,
                peak_tension_n: extremes.peak.tension_n,
                peak_tension_time_s: extremes.peak.time_s,
                min_tension_n: extremes.min.tension_n,
                min_tension_time_s: extremes.min.time_s,
                least_separation_m: least_separation.0,
                least_separation_time_s: least_separation.1,
                clearance_m: clearance.least.0,
                clearance_time_s: clearance.least.1,
                tether_work_j,
                winch_work_j,
                collided: n_collisions > 0,
                first_collision_s,
                collisions: n_collisions,
                slack_intervals,
                docking,
                end_reason,
                end_time_s: final_state.time_s,
                final_state,
                steps,
                rejected_steps,
            },
            events,
            trajectory: samples,
            control: None,
        }
    }
}

#[cfg(test)]
mod column_tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The columns are the JSON keys of a sample, in order, each with its own value.
    #[test]
    fn columns_are_the_json_keys_with_their_values() {
        let s = Sample {
            time_s: 1.0,
            tug_position_m: 2.0,
            debris_position_m: 3.0,
            tug_velocity_mps: 4.0,
            debris_velocity_mps: 5.0,
            length_m: 6.0,
            tension_n: 7.0,
            kind: SampleKind::Output,
        };
        let json = serde_json::to_value(s).unwrap();
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        let mut sorted_columns = Sample::COLUMNS.to_vec();
        sorted_columns.sort_unstable();
        let mut sorted_keys = keys.clone();
        sorted_keys.sort_unstable();
        assert_eq!(
            sorted_keys, sorted_columns,
            "every numeric field is a column"
        );
        for (name, v) in Sample::COLUMNS.iter().zip(s.values()) {
            assert_eq!(json[name].as_f64().unwrap(), v, "{name}");
        }
    }
}
