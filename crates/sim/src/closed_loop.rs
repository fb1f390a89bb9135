//! The closed-loop run of a feedback law: the state of [`crate::loop_model`] (x1, x2, v1, v2,
//! L, w and five work quadratures), stepped by RK4 or Dormand–Prince between the controller's sample instants
//! (each a step boundary, where Dormand–Prince restarts from a fresh slope), with the
//! slack/taut switch cut inside steps and the events located on each step's interpolant as
//! in the open-loop run. Kept apart from [`crate::driver`], whose fast paths assume L(t) known
//! in advance. The model is docs/feedback.md.

use crate::error::{Result, SimError};
use crate::events::{crossings, may_cross, Event, EventKind};
use crate::feedback::FeedbackLaw;
use crate::initial::InitialState;
use crate::integrate::{
    dopri_factor, dopri_step, initial_step, rk4_step, Dense, DopriSettings, System,
};
use crate::params::SystemParams;
use crate::result::{
    Clearance, ControlRecord, ControlSample, EndReason, EnergyBalance, Extremes, Record, Sample,
    SampleKind, SimResult,
};
use crate::sensor::SensorBank;
use crate::settings::{Integrator, Model, SimSettings, StopAt};
use crate::viscoelastic::Coefficients;

pub use crate::loop_model::{cidx, Loop, LoopForce, CLOSED_LEN};
use crate::loop_model::{State, Stepped};
use cidx as c;

/// The event functions, in order: collision x1 − x2, the switch |x1 − x2| − L, docking
/// max(|x1 − x2|, L) − r, the floor L − floor (as the open-loop run's, with L a state).
const COLLISION: usize = 0;
const SWITCH: usize = 1;
const DOCKING: usize = 2;
const FLOOR: usize = 3;
const LOCATED: [usize; 3] = [COLLISION, DOCKING, FLOOR];

/// (value, slope) of each event function at `y`.
fn events_at(y: &State, r_dock: f64, floor: f64) -> [(f64, f64); 4] {
    let d = y[c::X1] - y[c::X2];
    let dv = y[c::V1] - y[c::V2];
    let (l, w) = (y[c::L], y[c::W]);
    let ad = d.abs();
    let sd = if d >= 0.0 { dv } else { -dv };
    let dock = if ad > l { (ad, sd) } else { (l, w) };
    [
        (d, dv),
        (ad - l, sd - w),
        (dock.0 - r_dock, dock.1),
        (l - floor, w),
    ]
}

/// A trajectory point (its length the actual L).
fn sample(t: f64, y: &State, tension: f64) -> Sample {
    Sample {
        time_s: t,
        tug_position_m: y[c::X1],
        debris_position_m: y[c::X2],
        tug_velocity_mps: y[c::V1],
        debris_velocity_mps: y[c::V2],
        length_m: y[c::L],
        tension_n: tension,
        kind: SampleKind::Output,
    }
}

/// One accepted step.
struct Step {
    y1: State,
    f1: State,
    dense: Dense<CLOSED_LEN>,
    h: f64,
}

/// Relative slack (of the horizon) with which a time counts as reached.
const TIME_SLACK: f64 = 1e-12;
/// Most mode flips in place before the run is declared stuck.
const MAX_FLIPS_IN_PLACE: u32 = 8;

/// The closed-loop run in progress.
struct Run<'a> {
    law: &'a FeedbackLaw,
    params: &'a SystemParams,
    /// The coefficients of `params`.
    coef: Coefficients,
    set: &'a SimSettings,
    dopri: DopriSettings,
    horizon: f64,
    period: f64,
    sensors: SensorBank,
    // State at the start of the next step.
    t: f64,
    y: State,
    f: State,
    taut: bool,
    correction: f64,
    /// The state at t = 0 (for the energy balance).
    y0: State,
    h: f64,
    /// The next sample index and its time.
    k: u64,
    next_sample: f64,
    flips: u32,
    // Record.
    steps: u64,
    rejected: u64,
    next_out: f64,
    samples: Vec<Sample>,
    events: Vec<Event>,
    event_points: Vec<Sample>,
    slack_start: Option<f64>,
    slack_intervals: Vec<[f64; 2]>,
    ext: Extremes,
    /// The least separation x1 − x2 so far and its time.
    least: (f64, f64),
    /// The least separation up to the last slack minimum so far.
    clearance: Clearance,
    control: Vec<ControlSample>,
    max_rate: f64,
    max_accel: f64,
}

/// How and where the run ended.
struct End {
    reason: EndReason,
    t: f64,
    y: State,
}

/// Runs feedback law `law` on `params` from `init` with `set` (validated by the caller).
pub(crate) fn run_closed_loop(
    law: &FeedbackLaw,
    params: &SystemParams,
    init: &InitialState,
    set: &SimSettings,
) -> Result<SimResult> {
    let mut run = Run::start(law, params, init, set);
    loop {
        if let Some(end) = run.advance()? {
            return Ok(run.finish(end));
        }
    }
}

impl<'a> Run<'a> {
    fn start(
        law: &'a FeedbackLaw,
        params: &'a SystemParams,
        init: &InitialState,
        set: &'a SimSettings,
    ) -> Self {
        let horizon = law.horizon();
        let r0 = law.reference_eval(0.0);
        let mut y = [0.0; CLOSED_LEN];
        y[c::X1] = init.tug_position_m;
        y[c::X2] = init.debris_position_m;
        y[c::V1] = init.tug_velocity_mps;
        y[c::V2] = init.debris_velocity_mps;
        y[c::L] = r0.l;
        // The winch starts at the reference's rate as far as its speed limit allows: an
        // elastic feedforward reference starts by paying out at the rate that lets the damper
        // cancel the capture's stretch, which can be many times v_max.
        y[c::W] = law.options().winch.limit_speed(r0.ldot);
        let taut = (y[c::X1] - y[c::X2]).abs() >= y[c::L];
        let sys = Loop {
            law,
            params,
            correction: 0.0,
            taut,
        };
        let first = sample(0.0, &y, sys.force(&y).tension);
        let dopri = DopriSettings {
            rtol: set.rtol,
            atol: set.atol,
            max_step: set.max_step_s.unwrap_or(law.reference_duration() / 100.0),
            min_step: 1e-13 * horizon,
        };
        Self {
            law,
            params,
            coef: Coefficients::new(params),
            set,
            dopri,
            horizon,
            period: law.options().sensors.period_s(),
            sensors: SensorBank::new(law.options().sensors, law.noise()),
            t: 0.0,
            y,
            y0: y,
            f: [0.0; CLOSED_LEN],
            taut,
            correction: 0.0,
            h: 0.0,
            k: 0,
            next_sample: 0.0,
            flips: 0,
            steps: 0,
            rejected: 0,
            next_out: set.output_step_s,
            samples: vec![first],
            events: Vec::new(),
            event_points: Vec::new(),
            slack_start: if taut { None } else { Some(0.0) },
            slack_intervals: Vec::new(),
            ext: Extremes::new(first),
            least: (first.tug_position_m - first.debris_position_m, 0.0),
            clearance: Clearance::start(first.tug_position_m - first.debris_position_m),
            control: Vec::new(),
            max_rate: y[c::W].abs(),
            max_accel: 0.0,
        }
    }

    fn sys(&self) -> Stepped<'a> {
        Stepped {
            lp: Loop {
                law: self.law,
                params: self.params,
                correction: self.correction,
                taut: self.taut,
            },
            k: self.coef,
        }
    }

    fn ev(&self, y: &State) -> [(f64, f64); 4] {
        events_at(y, self.set.docking_radius_m, self.set.length_floor_m)
    }

    /// The controller at sample instant t_k = `self.t`: read the sensors, take the delayed
    /// measurement, set the held correction, and restart the slope.
    fn sample_instant(&mut self) {
        let (t, y) = (self.t, self.y);
        let sys = self.sys();
        let tension = sys.force(&y).tension;
        let m = self
            .sensors
            .read(self.k, t, tension, y[c::L], y[c::X1] - y[c::X2]);
        // The reference at t, evaluated once for the correction, the record and the slope.
        let r = self.law.reference_eval(t);
        if let Some(seen) = self.sensors.delayed(m) {
            self.correction =
                self.law
                    .correction_at(t, seen.time_s, seen.tension_n, seen.length_m, &r);
        }
        self.control.push(ControlSample {
            time_s: t,
            command_mps: self.law.feedforward(&r) + self.correction,
            payout_rate_mps: y[c::W],
            length_m: y[c::L],
            reference_length_m: r.l,
            tension_n: tension,
            measured_tension_n: m.tension_n,
            reference_tension_n: self.law.reference_tension_at(t, &r),
            measured_range_m: m.range_m,
        });
        self.k += 1;
        self.next_sample = self.k as f64 * self.period;
        let sys = self.sys();
        self.f = sys.rhs(t, &r, &y);
        if self.set.integrator == Integrator::Dopri5 && self.steps == 0 {
            self.h = initial_step(&sys, t, &y, &self.f, &self.dopri);
        }
    }

    /// The step size to try from `self.t`, ending at the next sample instant at the latest.
    fn trial_step(&self) -> f64 {
        let left = self.next_sample - self.t;
        match self.set.integrator {
            // Equal RK4 steps of at most step_s over the sample interval.
            Integrator::Rk4 => {
                let n = (self.period / self.set.step_s - 1e-9).ceil().max(1.0);
                (self.period / n).min(left)
            }
            Integrator::Dopri5 => {
                let h = self.h.min(self.dopri.max_step);
                if h >= left * (1.0 - 1e-9) {
                    left
                } else {
                    h
                }
            }
        }
    }

    /// One step of size `h` (exactly `h` if `fixed`, else Dormand–Prince may shrink it).
    fn take_step(&mut self, h: f64, fixed: bool) -> Result<Step> {
        let sys = self.sys();
        let (t, y, f) = (self.t, self.y, self.f);
        let step = match self.set.integrator {
            Integrator::Rk4 => {
                let (y1, f1, _) = rk4_step(&sys, t, &y, &f, h);
                Step {
                    y1,
                    f1,
                    dense: Dense::Hermite {
                        t0: t,
                        h,
                        y0: y,
                        f0: f,
                        y1,
                        f1,
                    },
                    h,
                }
            }
            Integrator::Dopri5 => {
                let mut hh = h;
                let mut rejected_before = false;
                // The reference is evaluated afresh at each stage, not rotated as in the
                // open-loop run: a closed-loop run's docking time moves by up to milliseconds
                // under rounding-level changes of its inputs (docs/performance.md).
                loop {
                    let a = dopri_step(&sys, t, &y, &f, hh, &self.dopri);
                    if a.err <= 1.0 || (fixed && a.err.is_finite()) {
                        if !fixed {
                            let fac = dopri_factor(a.err);
                            self.h = hh * if rejected_before { fac.min(1.0) } else { fac };
                        }
                        break Step {
                            y1: a.y1,
                            f1: a.f1,
                            dense: a.dense,
                            h: hh,
                        };
                    }
                    self.rejected += 1;
                    rejected_before = true;
                    hh *= dopri_factor(a.err).min(0.9);
                    if hh < self.dopri.min_step {
                        return Err(SimError::IntegrationFailed {
                            time_s: t,
                            reason: format!(
                                "step size fell below {} s",
                                crate::number(self.dopri.min_step)
                            ),
                        });
                    }
                }
            }
        };
        if step.y1.iter().any(|v| !v.is_finite()) {
            return Err(SimError::IntegrationFailed {
                time_s: t,
                reason: "the state became non-finite (step too large for the tether's \
                         stiffness or the winch's time constant?)"
                    .into(),
            });
        }
        Ok(step)
    }

    /// Crossings of event function `e` over a step.
    fn scan(
        &self,
        dense: &Dense<CLOSED_LEN>,
        t1: f64,
        g0: f64,
        g1: f64,
        e: usize,
    ) -> Vec<(f64, bool)> {
        let (r, fl) = (self.set.docking_radius_m, self.set.length_floor_m);
        crossings(
            |tt| events_at(&dense.eval(tt), r, fl)[e].0,
            self.t,
            t1,
            g0,
            g1,
            16,
        )
    }

    fn note(&mut self, t: f64, y: &State, v: f64) {
        self.ext.add(v, || sample(t, y, v));
    }

    /// The least separation over the step from the current state to `t1`: its end, and a
    /// minimum inside it (the relative velocity turning from closing to opening) located on the
    /// step's dense output by golden-section search.
    fn note_separation(&mut self, t1: f64, step: &Step) {
        let gap = |y: &State| y[c::X1] - y[c::X2];
        let closing = |y: &State| y[c::V1] - y[c::V2];
        let end = gap(&step.y1);
        let before = self.least;
        if end < self.least.0 {
            self.least = (end, t1);
        }
        if closing(&self.y) < 0.0 && closing(&step.y1) > 0.0 {
            const GOLDEN: f64 = 0.381_966_011_250_105_1;
            let (mut a, mut b) = (self.t, t1);
            for _ in 0..80 {
                let (m1, m2) = (a + GOLDEN * (b - a), b - GOLDEN * (b - a));
                if gap(&step.dense.eval(m1)) < gap(&step.dense.eval(m2)) {
                    b = m2;
                } else {
                    a = m1;
                }
            }
            let t = 0.5 * (a + b);
            let inside = gap(&step.dense.eval(t));
            if inside < self.least.0 {
                self.least = (inside, t);
            }
            self.clearance.note_minimum(!self.taut, before, inside, t);
        }
    }

    fn record_event(&mut self, kind: EventKind, t: f64, y: &State, v: f64) {
        self.events.push(Event {
            kind,
            time_s: t,
            separation_m: y[c::X1] - y[c::X2],
            relative_speed_mps: (y[c::V1] - y[c::V2]).abs(),
            length_m: y[c::L],
        });
        self.event_points.push(sample(t, y, v).marked(kind.into()));
        self.note(t, y, v);
    }

    fn flip(&mut self, t: f64) {
        self.taut = !self.taut;
        if self.taut {
            if let Some(s) = self.slack_start.take() {
                self.slack_intervals.push([s, t]);
            }
        } else {
            self.slack_start = Some(t);
        }
    }

    /// One step of the run: returns how it ended, if it did.
    fn advance(&mut self) -> Result<Option<End>> {
        if self.steps >= self.set.max_steps {
            return Err(SimError::IntegrationFailed {
                time_s: self.t,
                reason: format!("max_steps ({}) reached", self.set.max_steps),
            });
        }
        if self.t >= self.horizon * (1.0 - TIME_SLACK) {
            return Ok(Some(End {
                reason: EndReason::TimeLimit,
                t: self.t,
                y: self.y,
            }));
        }
        if self.t >= self.next_sample - TIME_SLACK * self.horizon {
            self.sample_instant();
        }
        let h = self.trial_step().min(self.horizon - self.t);
        let mut step = self.take_step(h, false)?;
        let g0 = self.ev(&self.y);
        let mut g1 = self.ev(&step.y1);
        // Does the trajectory leave the current mode inside the step? Then end the step there.
        let mut switched = false;
        if may_cross(
            g0[SWITCH].0,
            g1[SWITCH].0,
            g0[SWITCH].1,
            g1[SWITCH].1,
            step.h,
        ) {
            let t1 = self.t + step.h;
            let exit = self
                .scan(&step.dense, t1, g0[SWITCH].0, g1[SWITCH].0, SWITCH)
                .into_iter()
                .find(|&(_, pos_before)| pos_before == self.taut);
            if let Some((te, _)) = exit {
                if te - self.t <= 1e-12 * self.horizon {
                    return self.flip_in_place().map(|()| None);
                }
                step = self.take_step(te - self.t, true)?;
                g1 = self.ev(&step.y1);
                switched = true;
            }
        }
        self.flips = 0;
        let t1 = self.t + step.h;
        let end = self.locate(&step, &g0, &g1, switched);
        let t_cut = end.as_ref().map_or(t1, |e| e.t);
        self.write_outputs(&step.dense, t_cut);
        self.steps += 1;
        if end.is_some() {
            return Ok(end);
        }
        self.commit(t1, &step, switched);
        Ok(None)
    }

    fn flip_in_place(&mut self) -> Result<()> {
        self.flips += 1;
        if self.flips > MAX_FLIPS_IN_PLACE {
            return Err(SimError::IntegrationFailed {
                time_s: self.t,
                reason: "the tether switches between slack and taut without advancing".into(),
            });
        }
        let (t, y) = (self.t, self.y);
        let v = self.sys().force(&y).tension;
        self.flip(t);
        let kind = if self.taut {
            EventKind::Taut
        } else {
            EventKind::Slack
        };
        self.record_event(kind, t, &y, v);
        let r = self.law.reference_eval(t);
        self.f = self.sys().rhs(t, &r, &y);
        Ok(())
    }

    /// Locates and records the events inside the step (and the switch at its end), returning
    /// the end of the run if one ends it.
    fn locate(
        &mut self,
        step: &Step,
        g0: &[(f64, f64); 4],
        g1: &[(f64, f64); 4],
        switched: bool,
    ) -> Option<End> {
        let t1 = self.t + step.h;
        let mut found: Vec<(f64, EventKind)> = Vec::new();
        for e in LOCATED {
            if !may_cross(g0[e].0, g1[e].0, g0[e].1, g1[e].1, step.h) {
                continue;
            }
            for (te, pos_before) in self.scan(&step.dense, t1, g0[e].0, g1[e].0, e) {
                let kind = match (e, pos_before) {
                    (COLLISION, _) => Some(EventKind::Collision),
                    (DOCKING, true) => Some(EventKind::Docking),
                    (FLOOR, true) => Some(EventKind::LengthFloor),
                    _ => None,
                };
                if let Some(kind) = kind {
                    found.push((te, kind));
                }
            }
        }
        if switched {
            let kind = if self.taut {
                EventKind::Slack
            } else {
                EventKind::Taut
            };
            found.push((t1, kind));
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (te, kind) in found {
            let ye = if te == t1 {
                step.y1
            } else {
                step.dense.eval(te)
            };
            let v = self.sys().force(&ye).tension;
            self.record_event(kind, te, &ye, v);
            let reason = match kind {
                EventKind::Collision if self.set.stop_at == StopAt::Collision => {
                    Some(EndReason::Collision)
                }
                EventKind::Docking => Some(EndReason::Docking),
                EventKind::LengthFloor => Some(EndReason::LengthFloor),
                _ => None,
            };
            if let Some(reason) = reason {
                return Some(End {
                    reason,
                    t: te,
                    y: ye,
                });
            }
        }
        None
    }

    fn write_outputs(&mut self, dense: &Dense<CLOSED_LEN>, t_cut: f64) {
        // Without output samples (a dispersion's runs) the extremes are the step ends' and
        // the events'.
        if !self.set.output_samples {
            return;
        }
        while self.next_out <= t_cut + TIME_SLACK * self.horizon {
            let t = self.next_out;
            let y = dense.eval(t);
            let v = self.sys().force(&y).tension;
            self.samples.push(sample(t, &y, v));
            self.note(t, &y, v);
            self.next_out += self.set.output_step_s;
        }
    }

    fn commit(&mut self, t1: f64, step: &Step, switched: bool) {
        self.note_separation(t1, step);
        self.t = t1;
        self.y = step.y1;
        self.f = step.f1;
        let v = self.sys().force(&self.y).tension;
        let y = self.y;
        self.note(t1, &y, v);
        self.max_rate = self.max_rate.max(y[c::W].abs());
        self.max_accel = self.max_accel.max(step.f1[c::W].abs());
        if switched {
            self.flip(t1);
            let r = self.law.reference_eval(t1);
            self.f = self.sys().rhs(t1, &r, &y);
            let v = self.sys().force(&y).tension;
            self.note(t1, &y, v);
        }
    }

    fn finish(mut self, end: End) -> SimResult {
        if let Some(s) = self.slack_start.take() {
            self.slack_intervals.push([s, end.t]);
        }
        let sys = self.sys();
        let final_state = sample(end.t, &end.y, sys.force(&end.y).tension);
        let energy = self.energy(&end.y);
        let record = Record {
            model: Model::Viscoelastic,
            integrator: Some(self.set.integrator),
            tension_form: Some(self.params.tether.tension),
            extremes: self.ext,
            events: self.events,
            event_points: self.event_points,
            samples: self.samples,
            slack_intervals: self.slack_intervals,
            steps: (self.steps, self.rejected),
            least_separation: self.least,
            clearance: self.clearance,
        };
        let mut result = record.finish(
            end.reason,
            final_state,
            end.y[c::W_TETHER],
            Some(end.y[c::W_WINCH]),
        );
        result.control = Some(ControlRecord {
            samples: self.control,
            max_payout_rate_mps: self.max_rate,
            max_winch_accel_mps2: self.max_accel,
            energy,
        });
        result
    }

    /// The energy balance from the start to state `y`.
    fn energy(&self, y: &State) -> EnergyBalance {
        let p = self.params;
        let ke = |y: &State| {
            0.5 * p.tug_mass_kg * y[c::V1].powi(2) + 0.5 * p.debris_mass_kg * y[c::V2].powi(2)
        };
        let u = |y: &State| elastic_energy(p, y);
        let y0 = self.y0;
        let thrust = y[c::W_THRUST];
        let kinetic = ke(y) - ke(&y0);
        let elastic = u(y) - u(&y0);
        let damping = y[c::W_DAMP];
        let winch = -y[c::W_WINCH];
        let clamp = y[c::W_CLAMP];
        EnergyBalance {
            thrust_work_j: thrust,
            kinetic_change_j: kinetic,
            elastic_change_j: elastic,
            damping_j: damping,
            winch_absorbed_j: winch,
            clamp_j: clamp,
            residual_j: thrust - (kinetic + elastic + damping + winch + clamp),
        }
    }
}

/// U = ½ (EA/L)(r − L)² while r > L, else 0.
fn elastic_energy(p: &SystemParams, y: &State) -> f64 {
    let r = (y[c::X1] - y[c::X2]).abs();
    let l = y[c::L];
    if r > l && l > 0.0 {
        0.5 * p.tether.stiffness_n * (r - l).powi(2) / l
    } else {
        0.0
    }
}
