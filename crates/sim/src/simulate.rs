//! Running a model: settings, the initial state, the integration driver with event location,
//! and the run's summary, events and trajectory.

use crate::error::{finite, positive, Result, SimError};
use crate::events::{crossings, may_cross, Event, EventKind};
use crate::integrate::{
    dopri_factor, dopri_step, initial_step, rk4_step, Dense, DopriSettings, System,
};
use crate::law::{LawEval, LengthLaw};
use crate::params::SystemParams;
use crate::viscoelastic::{idx, TensionForm, Viscoelastic, STATE_LEN};
use serde::{Deserialize, Serialize};

/// Which tether model to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// Inextensible tether, in closed form (§II): the separation follows L(t) exactly.
    Rigid,
    /// Viscoelastic tether, eqs. (24)–(28), integrated numerically.
    #[default]
    Viscoelastic,
}

/// Which integrator to use for the viscoelastic model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classic fixed-step fourth-order Runge–Kutta (the paper's method), step `step_s`.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with dense output, tolerances `rtol`/`atol`.
    #[default]
    Dopri5,
}

/// When a run stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StopAt {
    /// At the first collision, or at docking.
    #[default]
    Collision,
    /// Only at docking (or the length floor): continue through collisions, as the paper's
    /// plots do (the 1-D bodies pass through each other).
    Docking,
}

/// How to run a simulation. Every field has a default; configs may give any subset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// `rigid` or `viscoelastic` (default).
    pub model: Model,
    /// `rk4` or `dopri5` (default).
    pub integrator: Integrator,
    /// Relative tolerance of Dormand–Prince (default 1e-9).
    pub rtol: f64,
    /// Absolute tolerance of Dormand–Prince (default 1e-12).
    pub atol: f64,
    /// Fixed step of RK4 (s, default 1e-3).
    pub step_s: f64,
    /// Largest Dormand–Prince step (s); `null` (default) means t_k/100.
    pub max_step_s: Option<f64>,
    /// Interval of the output trajectory (s, default 0.1).
    pub output_step_s: f64,
    /// Docking radius (m, default 0.05): the bodies dock when their separation and the
    /// commanded length are both within it.
    pub docking_radius_m: f64,
    /// Length floor (m, default 1e-3): a run that has not docked ends when L falls to it,
    /// rather than integrating into the 1/L singularity at t_k. Must be below the docking radius.
    pub length_floor_m: f64,
    /// `collision` (default: stop at the first collision) or `docking` (continue through).
    pub stop_at: StopAt,
    /// Most steps a run may take before it is declared failed (default 10,000,000).
    pub max_steps: u64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            model: Model::Viscoelastic,
            integrator: Integrator::Dopri5,
            rtol: 1e-9,
            atol: 1e-12,
            step_s: 1e-3,
            max_step_s: None,
            output_step_s: 0.1,
            docking_radius_m: 0.05,
            length_floor_m: 1e-3,
            stop_at: StopAt::Collision,
            max_steps: 10_000_000,
        }
    }
}

impl SimSettings {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        positive("rtol", self.rtol)?;
        positive("atol", self.atol)?;
        positive("step_s", self.step_s)?;
        if let Some(m) = self.max_step_s {
            positive("max_step_s", m)?;
        }
        positive("output_step_s", self.output_step_s)?;
        positive("docking_radius_m", self.docking_radius_m)?;
        positive("length_floor_m", self.length_floor_m)?;
        if self.length_floor_m >= self.docking_radius_m {
            return Err(SimError::invalid(
                "length_floor_m",
                self.length_floor_m,
                "must be below docking_radius_m",
            ));
        }
        if self.max_steps == 0 {
            return Err(SimError::invalid("max_steps", 0.0, "must be > 0"));
        }
        Ok(())
    }
}

/// Positions and velocities of both bodies at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// x1(0) (m).
    pub tug_position_m: f64,
    /// x2(0) (m), default 0 (as in all of the paper's cases).
    #[serde(default)]
    pub debris_position_m: f64,
    /// ẋ1(0) (m/s).
    #[serde(default)]
    pub tug_velocity_mps: f64,
    /// ẋ2(0) (m/s).
    #[serde(default)]
    pub debris_velocity_mps: f64,
}

impl InitialState {
    /// The paper's (14) and case (29a): x1 = L0, x2 = 0, both at rest.
    pub fn at_rest(l0: f64) -> Self {
        Self::stretched(l0, 1.0)
    }

    /// The paper's cases (29): x1 = `factor`·L0, x2 = 0, both at rest (a: 1, b: 0.85, c: 1.15,
    /// d: 1.3).
    pub fn stretched(l0: f64, factor: f64) -> Self {
        Self {
            tug_position_m: factor * l0,
            debris_position_m: 0.0,
            tug_velocity_mps: 0.0,
            debris_velocity_mps: 0.0,
        }
    }

    /// Checks the fields: finite, and the tug ahead of the debris (x1 > x2).
    pub fn validate(&self) -> Result<()> {
        finite("tug_position_m", self.tug_position_m)?;
        finite("debris_position_m", self.debris_position_m)?;
        finite("tug_velocity_mps", self.tug_velocity_mps)?;
        finite("debris_velocity_mps", self.debris_velocity_mps)?;
        if self.tug_position_m <= self.debris_position_m {
            return Err(SimError::invalid(
                "tug_position_m",
                self.tug_position_m,
                "must exceed debris_position_m (the tug leads)",
            ));
        }
        Ok(())
    }
}

/// One trajectory sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Docking {
    /// Docking time (s).
    pub time_s: f64,
    /// |ẋ1 − ẋ2| at docking (m/s).
    pub relative_speed_mps: f64,
    /// Separation at docking (m).
    pub separation_m: f64,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimResult {
    /// Headline numbers.
    pub summary: Summary,
    /// Events in time order.
    pub events: Vec<Event>,
    /// Samples at the output interval, plus the final state.
    pub trajectory: Vec<Sample>,
}

/// Runs one simulation: the rigid closed form or the viscoelastic model, from `initial`.
///
/// ```
/// use tether_sim::*;
/// let p = SystemParams::table1();
/// let law = LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
/// let init = InitialState::stretched(p.initial_length_m, 1.3); // Fig. 4d
/// let set = SimSettings { stop_at: StopAt::Docking, ..SimSettings::default() };
/// let r = simulate(&p, TensionForm::Paper, &law, &init, &set).unwrap();
/// assert!(r.summary.collided);
/// assert!((r.summary.first_collision_s.unwrap() - 13.0).abs() < 1.5);
/// ```
pub fn simulate(
    params: &SystemParams,
    form: TensionForm,
    law: &LengthLaw,
    initial: &InitialState,
    settings: &SimSettings,
) -> Result<SimResult> {
    params.validate()?;
    initial
        .validate()
        .map_err(|e| e.prefixed("initial_state"))?;
    settings.validate().map_err(|e| e.prefixed("simulation"))?;
    match settings.model {
        Model::Rigid => crate::rigid::simulate_rigid(params, law, initial, settings),
        Model::Viscoelastic => run_viscoelastic(
            &Viscoelastic {
                params: *params,
                law: law.clone(),
                form,
            },
            initial,
            settings,
        ),
    }
}

/// The event functions of the viscoelastic run, with their slopes.
struct EventFns {
    r_dock: f64,
    floor: f64,
}

impl EventFns {
    /// (value, slope) of: collision d; switch |d| − L; docking max(|d|, L) − r; floor L − floor.
    #[inline]
    fn eval(&self, u: &LawEval, y: &[f64; STATE_LEN]) -> [(f64, f64); 4] {
        let d = y[idx::X1] - y[idx::X2];
        let dv = y[idx::V1] - y[idx::V2];
        let ad = d.abs();
        let sd = if d >= 0.0 { dv } else { -dv };
        let dock = if ad > u.l { (ad, sd) } else { (u.l, u.ldot) };
        [
            (d, dv),
            (ad - u.l, sd - u.ldot),
            (dock.0 - self.r_dock, dock.1),
            (u.l - self.floor, u.ldot),
        ]
    }
}

/// Whether a run starts slack: |x1 − x2| < L strictly.
fn g_start_slack(fo: &crate::viscoelastic::TetherForce, y: &[f64; STATE_LEN], u: &LawEval) -> bool {
    !fo.taut && (y[idx::X1] - y[idx::X2]).abs() < u.l
}

fn sample(t: f64, y: &[f64; STATE_LEN], u: &LawEval, tension: f64) -> Sample {
    Sample {
        time_s: t,
        tug_position_m: y[idx::X1],
        debris_position_m: y[idx::X2],
        tug_velocity_mps: y[idx::V1],
        debris_velocity_mps: y[idx::V2],
        length_m: u.l,
        tension_n: tension,
    }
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

fn run_viscoelastic(
    model: &Viscoelastic,
    init: &InitialState,
    set: &SimSettings,
) -> Result<SimResult> {
    let tk = model.law.duration();
    let ev = EventFns {
        r_dock: set.docking_radius_m,
        floor: set.length_floor_m,
    };
    let dopri = DopriSettings {
        rtol: set.rtol,
        atol: set.atol,
        max_step: set.max_step_s.unwrap_or(tk / 100.0),
        min_step: 1e-13 * tk,
    };
    let mut t = 0.0;
    let mut y = [
        init.tug_position_m,
        init.debris_position_m,
        init.tug_velocity_mps,
        init.debris_velocity_mps,
        0.0,
        0.0,
    ];
    let mut u = model.inputs(0.0);
    let mut f = model.rhs(0.0, &u, &y);
    let m2 = model.params.debris_mass_kg;
    let t0_force = model.force(&u, &y);
    // Exactly at its length (|d| = L) the tether counts as taut for the slack bookkeeping.
    let mut slack_start = if g_start_slack(&t0_force, &y, &u) {
        Some(0.0)
    } else {
        None
    };
    let mut slack_intervals = Vec::new();
    let mut ext = Extremes::new(0.0, t0_force.tension);
    let mut events: Vec<Event> = Vec::new();
    let mut trajectory = vec![sample(0.0, &y, &u, t0_force.tension)];
    let mut next_out = set.output_step_s;
    let mut h = match set.integrator {
        Integrator::Rk4 => set.step_s,
        Integrator::Dopri5 => initial_step(model, t, &y, &f, &dopri),
    };
    let (mut steps, mut rejected) = (0u64, 0u64);
    let mut g_prev = ev.eval(&u, &y);
    let n_sub = match set.integrator {
        Integrator::Rk4 => 4,
        Integrator::Dopri5 => 16,
    };
    let mut end: Option<(EndReason, f64, [f64; STATE_LEN], LawEval)> = None;
    let mut found: Vec<(f64, EventKind)> = Vec::new();
    while end.is_none() {
        if steps >= set.max_steps {
            return Err(SimError::IntegrationFailed {
                time_s: t,
                reason: format!("max_steps ({}) reached", set.max_steps),
            });
        }
        let (y1, f1, u1, dense, h_used) = match set.integrator {
            Integrator::Rk4 => {
                let (y1, f1, u1) = rk4_step(model, t, &y, &f, h);
                let dense = Dense::Hermite {
                    t0: t,
                    h,
                    y0: y,
                    f0: f,
                    y1,
                    f1,
                };
                (y1, f1, u1, dense, h)
            }
            Integrator::Dopri5 => {
                let mut reject_run = false;
                loop {
                    let hh = h.min(dopri.max_step);
                    let a = dopri_step(model, t, &y, &f, hh, &dopri);
                    if a.err <= 1.0 {
                        let fac = dopri_factor(a.err);
                        h = hh * if reject_run { fac.min(1.0) } else { fac };
                        break (a.y1, a.f1, a.u1, a.dense, hh);
                    }
                    rejected += 1;
                    reject_run = true;
                    h = hh * dopri_factor(a.err).min(0.9);
                    if h < dopri.min_step {
                        return Err(SimError::IntegrationFailed {
                            time_s: t,
                            reason: format!("step size fell below {:e} s", dopri.min_step),
                        });
                    }
                }
            }
        };
        if y1.iter().any(|v| !v.is_finite()) {
            return Err(SimError::IntegrationFailed {
                time_s: t,
                reason: "the state became non-finite (step too large for the tether's stiffness?)"
                    .into(),
            });
        }
        let t1 = t + h_used;
        let g1 = ev.eval(&u1, &y1);
        found.clear();
        for (k, ((g0v, s0), (g1v, s1))) in g_prev.iter().zip(g1.iter()).enumerate() {
            if !may_cross(*g0v, *g1v, *s0, *s1, h_used) {
                continue;
            }
            let sign_change = (*g0v >= 0.0) != (*g1v >= 0.0);
            let n = if sign_change && set.integrator == Integrator::Rk4 {
                1
            } else {
                n_sub
            };
            let gfun = |tt: f64| {
                let yy = dense.eval(tt);
                let uu = model.law.eval(tt);
                ev.eval(&uu, &yy)[k].0
            };
            for (te, pos_before) in crossings(gfun, t, t1, *g0v, *g1v, n) {
                let kind = match (k, pos_before) {
                    (0, _) => Some(EventKind::Collision),
                    (1, true) => Some(EventKind::Slack),
                    (1, false) => Some(EventKind::Taut),
                    (2, true) => Some(EventKind::Docking),
                    (3, true) => Some(EventKind::LengthFloor),
                    _ => None,
                };
                if let Some(kind) = kind {
                    found.push((te, kind));
                }
            }
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut t_cut = t1;
        for &(te, kind) in &found {
            let ye = dense.eval(te);
            let ue = model.law.eval(te);
            let fo = model.force(&ue, &ye);
            let d = ye[idx::X1] - ye[idx::X2];
            events.push(Event {
                kind,
                time_s: te,
                separation_m: d,
                relative_speed_mps: (ye[idx::V1] - ye[idx::V2]).abs(),
                length_m: ue.l,
            });
            ext.add(te, fo.tension);
            match kind {
                EventKind::Slack => slack_start = Some(te),
                EventKind::Taut => {
                    if let Some(s) = slack_start.take() {
                        slack_intervals.push([s, te]);
                    }
                }
                EventKind::Collision if set.stop_at == StopAt::Collision => {
                    end = Some((EndReason::Collision, te, ye, ue));
                }
                EventKind::Docking => end = Some((EndReason::Docking, te, ye, ue)),
                EventKind::LengthFloor => end = Some((EndReason::LengthFloor, te, ye, ue)),
                EventKind::Collision => {}
            }
            if end.is_some() {
                t_cut = te;
                break;
            }
        }
        while next_out <= t_cut + 1e-12 * tk {
            let yo = dense.eval(next_out);
            let uo = model.law.eval(next_out);
            trajectory.push(sample(next_out, &yo, &uo, model.force(&uo, &yo).tension));
            next_out += set.output_step_s;
        }
        steps += 1;
        if end.is_none() {
            t = t1;
            y = y1;
            f = f1;
            u = u1;
            g_prev = g1;
            // The debris' acceleration carries the tension: m2·ẍ2 = ±T (sign of x1 − x2).
            let pull = f1[idx::V2] * m2;
            ext.add(
                t,
                if y[idx::X1] >= y[idx::X2] {
                    pull
                } else {
                    -pull
                },
            );
            if t > tk {
                // Unreachable when the floor event works (L(t_k) = 0 < floor); kept so a run
                // can never loop past the law.
                end = Some((EndReason::LengthFloor, t, y, u));
            }
        }
    }
    let Some((reason, t_end, y_end, u_end)) = end else {
        return Err(SimError::IntegrationFailed {
            time_s: t,
            reason: "run ended without a reason".into(),
        });
    };
    if let Some(s) = slack_start.take() {
        slack_intervals.push([s, t_end]);
    }
    let final_state = sample(t_end, &y_end, &u_end, model.force(&u_end, &y_end).tension);
    if trajectory.last().is_none_or(|s| s.time_s < t_end) {
        trajectory.push(final_state);
    }
    Ok(finish(
        Model::Viscoelastic,
        Some(set.integrator),
        Some(model.form),
        ext,
        y_end[idx::W_TETHER],
        slack_intervals,
        events,
        reason,
        final_state,
        trajectory,
        (steps, rejected),
    ))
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
