//! The viscoelastic run as a [`Driver`] with named steps: [`Driver::start`] sets up the state at
//! t = 0; each [`Driver::advance`] takes one step in a fixed slack/taut mode (RK4's plain steps
//! committed on a fast path), cuts it at a mode switch, [`Driver::locate_events`] on the step's
//! interpolant, writes the output samples and [`Driver::commit`]s; [`Driver::finish`] assembles
//! the result. Tension extremes are updated in one place, [`Driver::note_tension`].

use crate::error::{Result, SimError};
use crate::events::{crossings, illinois, may_cross, Event, EventKind};
use crate::initial::InitialState;
use crate::integrate::{
    dopri_factor, dopri_step_with, initial_step, rk4_step_with, Dense, DopriSettings, System,
};
use crate::law::{LawEval, SeriesLaw};
use crate::result::{Clearance, EndReason, Extremes, Record, Sample, SampleKind, SimResult};
use crate::series::DopriPhase;
use crate::settings::{Integrator, Model, SimSettings, StopAt};
use crate::viscoelastic::{idx, Coefficients, Fixed, InMode, Viscoelastic, STATE_LEN};

/// The event functions of the viscoelastic run, in the order of [`EventValues`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EventFn {
    /// x1 − x2: a collision where it crosses zero.
    Collision = 0,
    /// |x1 − x2| − L: the slack/taut switch H_v of eq. (24).
    Switch = 1,
    /// max(|x1 − x2|, L) − r: docking where it falls through zero.
    Docking = 2,
    /// L − floor: the length floor where it falls through zero.
    Floor = 3,
}

impl EventFn {
    /// The functions that end or mark a run inside a step (all but the switch, which cuts the
    /// step instead).
    const LOCATED: [Self; 3] = [Self::Collision, Self::Docking, Self::Floor];
}

/// (value, slope) of each [`EventFn`] at one state.
#[derive(Debug, Clone, Copy)]
struct EventValues([(f64, f64); 4]);

impl EventValues {
    /// Value of function `e`.
    #[inline]
    fn value(&self, e: EventFn) -> f64 {
        self.0[e as usize].0
    }

    /// Could function `e` cross zero between `self` (step start) and `end`, a step `h` later?
    #[inline]
    fn may_cross(&self, end: &Self, e: EventFn, h: f64) -> bool {
        let (g0, s0) = self.0[e as usize];
        let (g1, s1) = end.0[e as usize];
        may_cross(g0, g1, s0, s1, h)
    }
}

/// The parameters of the event functions.
#[derive(Debug, Clone, Copy)]
struct EventFns {
    r_dock: f64,
    floor: f64,
}

impl EventFns {
    /// The event functions and their slopes at state `y` with inputs `u`.
    #[inline]
    fn eval(&self, u: &LawEval, y: &[f64; STATE_LEN]) -> EventValues {
        let d = y[idx::X1] - y[idx::X2];
        let dv = y[idx::V1] - y[idx::V2];
        let ad = d.abs();
        let sd = if d >= 0.0 { dv } else { -dv };
        let dock = if ad > u.l { (ad, sd) } else { (u.l, u.ldot) };
        EventValues([
            (d, dv),
            (ad - u.l, sd - u.ldot),
            (dock.0 - self.r_dock, dock.1),
            (u.l - self.floor, u.ldot),
        ])
    }
}

/// A trajectory point at state `y`, inputs `u`, tension `tension`.
#[inline]
fn sample(t: f64, y: &[f64; STATE_LEN], u: &LawEval, tension: f64) -> Sample {
    Sample {
        time_s: t,
        tug_position_m: y[idx::X1],
        debris_position_m: y[idx::X2],
        tug_velocity_mps: y[idx::V1],
        debris_velocity_mps: y[idx::V2],
        length_m: u.l,
        tension_n: tension,
        kind: SampleKind::Output,
    }
}

/// An event of `kind` at state `y`, inputs `u`.
fn event(kind: EventKind, t: f64, y: &[f64; STATE_LEN], u: &LawEval) -> Event {
    Event {
        kind,
        time_s: t,
        separation_m: y[idx::X1] - y[idx::X2],
        relative_speed_mps: (y[idx::V1] - y[idx::V2]).abs(),
        length_m: u.l,
    }
}

/// How and where a run ended.
#[derive(Debug, Clone, Copy)]
struct End {
    reason: EndReason,
    t: f64,
    y: [f64; STATE_LEN],
    u: LawEval,
}

/// What the run had recorded at a collision that ends it, kept while the trajectory is followed
/// past contact to the separation's next minimum (see [`Driver::follow_past_contact`]); the
/// result is the record at contact, with only the least separation taken from beyond it.
#[derive(Debug, Clone, Copy)]
struct Contact {
    end: End,
    events: usize,
    event_points: usize,
    samples: usize,
    slack_intervals: usize,
    slack_start: Option<f64>,
    ext: Extremes,
    steps: u64,
    rejected: u64,
}

/// Relative slack (of t_k) with which an output time counts as inside a step.
const OUTPUT_SLACK: f64 = 1e-12;
/// How close (relative to the largest |extreme| so far, at least 1 N) a tension estimated
/// from the interpolant's slope must come to an extreme for the point to be evaluated: far
/// above the estimate's error (that of the interpolant's derivative, about the tolerance).
const EXTREMUM_SCREEN: f64 = 1e-3;
/// Most mode flips in place (without advancing) before the run is declared stuck.
const MAX_FLIPS_IN_PLACE: u32 = 8;

/// The law's inputs at the RK4 stage times t + h/2 and t + h. For a cosine series the phase
/// (cos ωt, sin ωt) is advanced by rotation through ωh/2 — two complex multiplications a step
/// instead of two `sin_cos` calls — and re-synchronised exactly every [`Rotor::RESYNC`]
/// rotations, which keeps its drift below 1e-13.
struct Rotor<'a> {
    series: Option<&'a SeriesLaw>,
    tk: f64,
    omega: f64,
    /// cos and sin of ω·h/2.
    ch: f64,
    sh: f64,
    /// The step size the rotation is for.
    h: f64,
    /// Where the next continuing step starts.
    t_next: f64,
    /// cos and sin of ω·t at the current step start.
    c: f64,
    s: f64,
    count: u32,
}

impl<'a> Rotor<'a> {
    const RESYNC: u32 = 512;

    fn new(model: &'a Viscoelastic, h: f64) -> Self {
        let series = model.law.as_series();
        let omega = series.map_or(0.0, |s| s.omega());
        let (sh, ch) = (0.5 * omega * h).sin_cos();
        Self {
            series,
            tk: model.law.duration(),
            omega,
            ch,
            sh,
            h,
            t_next: 0.0,
            c: 1.0,
            s: 0.0,
            count: 0,
        }
    }

    #[inline]
    fn rotate(&mut self) -> (f64, f64) {
        let c = self.c * self.ch - self.s * self.sh;
        let s = self.s * self.ch + self.c * self.sh;
        self.c = c;
        self.s = s;
        (c, s)
    }

    /// Inputs at t + h/2 and t + h. Rotation is used when this step continues the previous
    /// one with the rotor's step size; otherwise (a step split at a switch) the phase is
    /// computed afresh.
    #[inline(always)]
    fn advance(&mut self, model: &Viscoelastic, t: f64, h: f64) -> (LawEval, LawEval) {
        let Some(series) = self.series.filter(|_| t + h <= self.tk) else {
            return (model.inputs(t + 0.5 * h), model.inputs(t + h));
        };
        let regular = (h - self.h).abs() <= 1e-9 * self.h;
        let continues = regular && (t - self.t_next).abs() <= 1e-9 * self.h;
        self.t_next = t + h;
        if !regular {
            // A step split at a switch: compute the phase afresh, and resynchronise next time.
            let (s1, c1) = (self.omega * (t + h)).sin_cos();
            self.c = c1;
            self.s = s1;
            self.count = Self::RESYNC;
            return (series.eval(t + 0.5 * h), series.eval_cs(c1, s1));
        }
        self.count += 2;
        if !continues || self.count >= Self::RESYNC {
            self.count = 0;
            let (s, c) = (self.omega * t).sin_cos();
            self.c = c;
            self.s = s;
        }
        // The right-hand side reads only L and L̇ (see `eval_length_rate_cs`).
        let (ch, sh) = self.rotate();
        let uh = series.eval_length_rate_cs(ch, sh);
        let (c1, s1) = self.rotate();
        (uh, series.eval_length_rate_cs(c1, s1))
    }
}

/// The viscoelastic run in progress.
struct Driver<'a> {
    model: &'a Viscoelastic,
    set: &'a SimSettings,
    /// The model's constants.
    k: Coefficients,
    ev: EventFns,
    dopri: DopriSettings,
    /// The law's duration.
    tk: f64,
    /// Sub-intervals of the event scan inside a step.
    n_sub: usize,
    /// Debris mass m2: m2·ẍ2 = ±T carries the tension out of the slope.
    m2: f64,
    /// Below this L (twice the docking radius) docking and the floor are tested.
    near_end_l: f64,
    // The state at the start of the next step.
    t: f64,
    y: [f64; STATE_LEN],
    f: [f64; STATE_LEN],
    u: LawEval,
    g: EventValues,
    taut: bool,
    /// Dormand–Prince's proposal for the next step.
    h: f64,
    /// RK4's next grid point is `grid_k · step_s`.
    grid_k: u64,
    rotor: Rotor<'a>,
    phase: DopriPhase<'a>,
    flips_in_place: u32,
    // What the run has recorded.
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
    /// Set once a collision has ended the run while the trajectory is followed past contact.
    contact: Option<Contact>,
    /// Events found in the current step (reused).
    found: Vec<(f64, EventKind)>,
}

/// Runs the viscoelastic model from `init` with `set` (validated by the caller).
pub(crate) fn run_viscoelastic(
    model: &Viscoelastic,
    init: &InitialState,
    set: &SimSettings,
) -> Result<SimResult> {
    let mut driver = Driver::start(model, init, set);
    loop {
        match driver.advance() {
            Ok(Some(end)) => return Ok(driver.finish(end)),
            Ok(None) if driver.past_least_separation() => {
                let end = driver.contact_end();
                return Ok(driver.finish(end));
            }
            Ok(None) => {}
            // Past contact the run has already ended: a failure there only stops the search
            // for the least separation.
            Err(_) if driver.contact.is_some() => {
                let end = driver.contact_end();
                return Ok(driver.finish(end));
            }
            Err(e) => return Err(e),
        }
    }
}

impl<'a> Driver<'a> {
    /// The state at t = 0. Exactly at its length (|d| = L) the tether starts in the taut mode
    /// (ε = 0 there, so the tension is C·ε̇ and the two modes agree on the spring part).
    fn start(model: &'a Viscoelastic, init: &InitialState, set: &'a SimSettings) -> Self {
        let tk = model.law.duration();
        let dopri = DopriSettings {
            rtol: set.rtol,
            atol: set.atol,
            max_step: set.max_step_s.unwrap_or(tk / 100.0),
            min_step: 1e-13 * tk,
        };
        let ev = EventFns {
            r_dock: set.docking_radius_m,
            floor: set.length_floor_m,
        };
        let y = [
            init.tug_position_m,
            init.debris_position_m,
            init.tug_velocity_mps,
            init.debris_velocity_mps,
            0.0,
            0.0,
        ];
        let u = model.inputs(0.0);
        let taut = (y[idx::X1] - y[idx::X2]).abs() >= u.l;
        let sys = InMode { model, taut };
        let f = sys.rhs(0.0, &u, &y);
        let first = sample(0.0, &y, &u, model.force_in(&u, &y, taut).tension);
        let h = match set.integrator {
            Integrator::Rk4 => set.step_s,
            Integrator::Dopri5 => initial_step(&sys, 0.0, &y, &f, &dopri),
        };
        Self {
            model,
            set,
            k: Coefficients::new(&model.params),
            ev,
            dopri,
            tk,
            n_sub: match set.integrator {
                Integrator::Rk4 => 4,
                Integrator::Dopri5 => 16,
            },
            m2: model.params.debris_mass_kg,
            near_end_l: 2.0 * set.docking_radius_m,
            t: 0.0,
            y,
            f,
            u,
            g: ev.eval(&u, &y),
            taut,
            h,
            grid_k: 1,
            rotor: Rotor::new(model, set.step_s),
            phase: DopriPhase::new(model.law.as_series(), tk),
            flips_in_place: 0,
            steps: 0,
            rejected: 0,
            next_out: if set.output_samples {
                set.output_step_s
            } else {
                f64::INFINITY
            },
            samples: if set.output_samples {
                vec![first]
            } else {
                Vec::new()
            },
            events: Vec::new(),
            event_points: Vec::new(),
            slack_start: if taut { None } else { Some(0.0) },
            slack_intervals: Vec::new(),
            ext: Extremes::new(first),
            least: (y[idx::X1] - y[idx::X2], 0.0),
            clearance: Clearance::start(y[idx::X1] - y[idx::X2]),
            contact: None,
            found: Vec::new(),
        }
    }

    /// The one place the tension extremes are updated: tension `v` at (t, y, u).
    #[inline]
    fn note_tension(&mut self, t: f64, y: &[f64; STATE_LEN], u: &LawEval, v: f64) {
        self.ext.add(v, || sample(t, y, u, v));
    }

    /// Takes the tension inside the current step (from its start to `tc`) into the extremes:
    /// where the debris's acceleration ±T/m2 is stationary on the step's interpolant (located
    /// in closed form, [`Dense::stationary_slopes`]), the tension of the state interpolated
    /// there, so a peak between step ends is found whatever the output grid.
    ///
    /// The slope there, m2 times the interpolant's ẍ2, estimates the tension; only a point
    /// whose estimate comes within [`EXTREMUM_SCREEN`] of the extremes is evaluated (all of
    /// them in a step where x1 − x2 changes sign, which flips the estimate's sign).
    #[inline]
    fn note_tension_inside(&mut self, step: &Step, tc: f64) {
        let (pts, n) = step.stationary_debris_accel(self.t, &self.y, &self.f);
        if n == 0 {
            return;
        }
        let d0 = self.y[idx::X1] - self.y[idx::X2];
        let d1 = step.y1[idx::X1] - step.y1[idx::X2];
        let screen = (d0 >= 0.0) == (d1 >= 0.0);
        let sign = if d0 >= 0.0 { self.m2 } else { -self.m2 };
        let (hi, lo) = (self.ext.peak.tension_n, self.ext.min.tension_n);
        let tol = EXTREMUM_SCREEN * hi.abs().max(lo.abs()).max(1.0);
        for &(tm, accel) in &pts[..n] {
            let est = sign * accel;
            if tm < tc && (!screen || est > hi - tol || est < lo + tol) {
                let ym = step.eval(self.t, &self.y, &self.f, tm);
                let um = self.model.law.eval(tm);
                let v = self.tension(&um, &ym);
                self.note_tension(tm, &ym, &um, v);
            }
        }
    }

    /// Takes the separation over the current step, from its start to `tc` (state `yc`), into
    /// the least separation: `tc` itself and, where ẋ1 − ẋ2 rises through zero inside, the
    /// minimum located there on the interpolant `dense` (to [`crate::events::TIME_TOLERANCE`]).
    #[inline]
    fn note_separation(
        &mut self,
        dense: impl Fn(f64) -> [f64; STATE_LEN],
        tc: f64,
        yc: &[f64; STATE_LEN],
    ) {
        let dc = yc[idx::X1] - yc[idx::X2];
        let before = self.least;
        if dc < self.least.0 {
            self.least = (dc, tc);
        }
        let dv0 = self.y[idx::V1] - self.y[idx::V2];
        let dvc = yc[idx::V1] - yc[idx::V2];
        if !(dv0 < 0.0 && dvc >= 0.0) {
            return;
        }
        let rel = |y: [f64; STATE_LEN]| y[idx::V1] - y[idx::V2];
        let tm = illinois(|t| rel(dense(t)), self.t, tc, dv0, dvc);
        let ym = dense(tm);
        let dm = ym[idx::X1] - ym[idx::X2];
        if dm < self.least.0 {
            self.least = (dm, tm);
        }
        self.clearance.note_minimum(!self.taut, before, dm, tm);
    }

    /// Past contact, whether the separation has passed its minimum (it rises at the step end).
    fn past_least_separation(&self) -> bool {
        self.contact.is_some() && self.y[idx::V1] - self.y[idx::V2] >= 0.0
    }

    /// The end of a run followed past contact (the collision's); any end otherwise.
    fn contact_end(&self) -> End {
        self.contact.map_or(
            End {
                reason: EndReason::LengthFloor,
                t: self.t,
                y: self.y,
                u: self.u,
            },
            |c| c.end,
        )
    }

    /// A collision has ended the run at `end`: keep what was recorded up to it and follow the
    /// trajectory on (recording nothing that counts) to the separation's next minimum.
    fn follow_past_contact(&mut self, end: End) {
        self.contact = Some(Contact {
            end,
            events: self.events.len(),
            event_points: self.event_points.len(),
            samples: self.samples.len(),
            slack_intervals: self.slack_intervals.len(),
            slack_start: self.slack_start,
            ext: self.ext,
            steps: self.steps,
            rejected: self.rejected,
        });
    }

    /// The tension in the current mode at (y, u).
    #[inline]
    fn tension(&self, u: &LawEval, y: &[f64; STATE_LEN]) -> f64 {
        self.k.force(u, y, self.taut).tension
    }

    /// The model in mode `TAUT`.
    #[inline]
    fn fixed<const TAUT: bool>(&self) -> Fixed<'a, TAUT> {
        Fixed {
            model: self.model,
            k: self.k,
        }
    }

    /// The tension read from the slope `f` of the current mode: m2·ẍ2 = ±T (sign of x1 − x2).
    #[inline]
    fn tension_from_slope(&self, y: &[f64; STATE_LEN], f: &[f64; STATE_LEN]) -> f64 {
        let pull = f[idx::V2] * self.m2;
        if y[idx::X1] >= y[idx::X2] {
            pull
        } else {
            -pull
        }
    }

    /// Moves RK4's grid on once the step end has reached its next point.
    #[inline]
    fn advance_grid(&mut self) {
        if self.set.integrator == Integrator::Rk4
            && self.t >= self.grid_k as f64 * self.set.step_s - 1e-9 * self.set.step_s
        {
            self.grid_k += 1;
        }
    }

    /// Commits a step that needs nothing located and writes no output: the new state, its
    /// slope and event values, and the tension (from the slope) into the extremes.
    #[inline]
    fn commit_plain(&mut self, t1: f64, step: &Step, g1: EventValues) {
        let (t0, y0, f0) = (self.t, self.y, self.f);
        self.note_separation(|t| step.eval(t0, &y0, &f0, t), t1, &step.y1);
        self.note_tension_inside(step, t1);
        self.steps += 1;
        self.t = t1;
        self.y = step.y1;
        self.f = step.f1;
        self.u = step.u1;
        self.g = g1;
        let v = self.tension_from_slope(&self.y, &self.f);
        let (y, u) = (self.y, self.u);
        self.note_tension(t1, &y, &u, v);
    }

    /// RK4's fast path: plain steps on the grid committed without building an interpolant,
    /// until one needs more (an event may lie inside, an output is due, the run is at t_k or
    /// out of steps); that step is returned for the general path.
    fn rk4_fast_steps(&mut self) -> Result<(Step, EventValues)> {
        if self.taut {
            self.rk4_fast_steps_in::<true>()
        } else {
            self.rk4_fast_steps_in::<false>()
        }
    }

    /// [`Self::rk4_fast_steps`] in mode `TAUT` (the current one).
    #[inline(always)]
    fn rk4_fast_steps_in<const TAUT: bool>(&mut self) -> Result<(Step, EventValues)> {
        let set = self.set;
        let sys = self.fixed::<TAUT>();
        loop {
            let h = self.grid_k as f64 * set.step_s - self.t;
            let (uh, u1) = self.rotor.advance(self.model, self.t, h);
            let (y1, f1) = rk4_step_with(&sys, self.t, &self.y, &self.f, h, &uh, &u1);
            let step = Step {
                y1,
                f1,
                u1,
                dense: None,
                h,
            };
            let g1 = self.ev.eval(&u1, &y1);
            let t1 = self.t + h;
            // Docking and the floor need L within the docking radius (g >= L − r > 0
            // otherwise), so far from the end only collision and the switch are tested.
            let near_end = u1.l <= self.near_end_l || self.u.l <= self.near_end_l;
            let g0 = &self.g;
            let plain = self.steps < set.max_steps
                && self.contact.is_none()
                && y1.iter().all(|v| v.is_finite())
                && self.next_out > t1 + OUTPUT_SLACK * self.tk
                && t1 <= self.tk
                && !g0.may_cross(&g1, EventFn::Collision, h)
                && !g0.may_cross(&g1, EventFn::Switch, h)
                && !(near_end
                    && (g0.may_cross(&g1, EventFn::Docking, h)
                        || g0.may_cross(&g1, EventFn::Floor, h)));
            if !plain {
                if self.steps < set.max_steps && y1.iter().any(|v| !v.is_finite()) {
                    return Err(non_finite(self.t));
                }
                return Ok((step, g1));
            }
            self.commit_plain(t1, &step, g1);
            self.grid_k += 1;
        }
    }

    /// Flips the mode at the current time (the trajectory leaves it right at the step start),
    /// recording the switch event.
    fn flip_in_place(&mut self) -> Result<()> {
        self.flips_in_place += 1;
        if self.flips_in_place > MAX_FLIPS_IN_PLACE {
            return Err(SimError::IntegrationFailed {
                time_s: self.t,
                reason: "the tether switches between slack and taut without advancing".into(),
            });
        }
        let (t, y, u) = (self.t, self.y, self.u);
        // The event point carries the tension of the mode being left, as at a switch found
        // inside a step.
        let v = self.tension(&u, &y);
        self.taut = !self.taut;
        let kind = if self.taut {
            EventKind::Taut
        } else {
            EventKind::Slack
        };
        self.record_event(kind, t, &y, &u, v);
        self.update_slack(t);
        self.f = self.k.rhs(&u, &y, self.taut);
        Ok(())
    }

    /// Records an event and its point (with `tension`), and notes the tension.
    fn record_event(&mut self, kind: EventKind, t: f64, y: &[f64; STATE_LEN], u: &LawEval, v: f64) {
        self.events.push(event(kind, t, y, u));
        self.event_points
            .push(sample(t, y, u, v).marked(kind.into()));
        self.note_tension(t, y, u, v);
    }

    /// Opens or closes a slack interval at `t` for the (new) mode.
    fn update_slack(&mut self, t: f64) {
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
        let (mut step, mut g1) = if self.set.integrator == Integrator::Rk4 {
            let pending = self.rk4_fast_steps()?;
            if self.steps >= self.set.max_steps {
                return Ok(None);
            }
            pending
        } else {
            let (h0, t) = (self.h, self.t);
            let st = self.take_step(t, h0, false)?;
            let g1 = self.ev.eval(&st.u1, &st.y1);
            (st, g1)
        };
        // Does the trajectory leave the current mode inside the step? Then end the step there.
        let switched = match self.mode_exit(&step, &g1) {
            Some(te) if te - self.t <= 1e-12 * self.tk.max(1.0) => {
                self.flip_in_place()?;
                return Ok(None);
            }
            Some(te) => {
                let t = self.t;
                step = self.take_step(t, te - t, true)?;
                g1 = self.ev.eval(&step.u1, &step.y1);
                true
            }
            None => false,
        };
        self.flips_in_place = 0;
        let t1 = self.t + step.h;
        let needs_interp = EventFn::LOCATED
            .iter()
            .any(|&e| self.g.may_cross(&g1, e, step.h))
            || self.next_out <= t1 + OUTPUT_SLACK * self.tk;
        if !needs_interp && !switched {
            self.commit_plain(t1, &step, g1);
            self.advance_grid();
            return Ok(None);
        }
        let dense = step.interp(self.t, &self.y, &self.f);
        let end = self.locate_events(&step, &dense, &g1, switched);
        self.write_outputs(&dense, end.map_or(t1, |e| e.t));
        self.steps += 1;
        if let Some(e) = end {
            if e.reason == EndReason::Collision && self.contact.is_none() {
                // Ended at contact; the step runs on to its end for the least separation.
                self.follow_past_contact(e);
                self.write_outputs(&dense, t1);
            } else {
                self.note_separation(|t| dense.eval(t), e.t, &e.y);
                self.note_tension_inside(&step, e.t);
                return Ok(end);
            }
        }
        self.note_separation(|t| dense.eval(t), t1, &step.y1);
        self.note_tension_inside(&step, t1);
        self.commit(t1, &step, g1, switched);
        if self.t > self.tk {
            // Unreachable when the floor event works (L(t_k) = 0 < floor); kept so a run can
            // never loop past the law.
            return Ok(Some(End {
                reason: EndReason::LengthFloor,
                t: self.t,
                y: self.y,
                u: self.u,
            }));
        }
        Ok(None)
    }

    /// The time the trajectory leaves the current mode inside `step`, if it does.
    fn mode_exit(&self, step: &Step, g1: &EventValues) -> Option<f64> {
        if !self.g.may_cross(g1, EventFn::Switch, step.h) {
            return None;
        }
        let dense = step.interp(self.t, &self.y, &self.f);
        self.scan(&dense, g1, EventFn::Switch)
            .into_iter()
            .find(|&(_, pos_before)| pos_before == self.taut)
            .map(|(te, _)| te)
    }

    /// All crossings of event function `e` over the step with interpolant `dense`, with the
    /// side before each.
    fn scan(&self, dense: &Dense<STATE_LEN>, g1: &EventValues, e: EventFn) -> Vec<(f64, bool)> {
        let gfun = |tt: f64| {
            let yy = dense.eval(tt);
            let uu = self.model.law.eval(tt);
            self.ev.eval(&uu, &yy).value(e)
        };
        crossings(
            gfun,
            self.t,
            dense.t1(),
            self.g.value(e),
            g1.value(e),
            self.n_sub,
        )
    }

    /// Locates the events inside the step (and the switch at its end, if `switched`), records
    /// them in time order, and returns the end of the run if one of them ends it.
    fn locate_events(
        &mut self,
        step: &Step,
        dense: &Dense<STATE_LEN>,
        g1: &EventValues,
        switched: bool,
    ) -> Option<End> {
        let t1 = self.t + step.h;
        let mut found = std::mem::take(&mut self.found);
        found.clear();
        for e in EventFn::LOCATED {
            if !self.g.may_cross(g1, e, step.h) {
                continue;
            }
            for (te, pos_before) in self.scan(dense, g1, e) {
                let kind = match (e, pos_before) {
                    (EventFn::Collision, _) => Some(EventKind::Collision),
                    (EventFn::Docking, true) => Some(EventKind::Docking),
                    (EventFn::Floor, true) => Some(EventKind::LengthFloor),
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
        let mut end = None;
        for &(te, kind) in &found {
            let (ye, ue) = if te == t1 {
                (step.y1, step.u1)
            } else {
                (dense.eval(te), self.model.law.eval(te))
            };
            let v = self.tension(&ue, &ye);
            self.record_event(kind, te, &ye, &ue, v);
            let reason = match kind {
                EventKind::Collision
                    if self.set.stop_at == StopAt::Collision && self.contact.is_none() =>
                {
                    Some(EndReason::Collision)
                }
                EventKind::Docking => Some(EndReason::Docking),
                EventKind::LengthFloor => Some(EndReason::LengthFloor),
                _ => None,
            };
            if let Some(reason) = reason {
                end = Some(End {
                    reason,
                    t: te,
                    y: ye,
                    u: ue,
                });
                break;
            }
        }
        self.found = found;
        end
    }

    /// Writes the output samples due up to `t_cut` from the step's interpolant.
    fn write_outputs(&mut self, dense: &Dense<STATE_LEN>, t_cut: f64) {
        while self.next_out <= t_cut + OUTPUT_SLACK * self.tk {
            let t = self.next_out;
            let (y, u) = (dense.eval(t), self.model.law.eval(t));
            let v = self.tension(&u, &y);
            self.samples.push(sample(t, &y, &u, v));
            self.next_out += self.set.output_step_s;
        }
    }

    /// Commits a step that went through the general path: the new state, its tension, and,
    /// if the step ended on a switch, the new mode and its tension.
    fn commit(&mut self, t1: f64, step: &Step, g1: EventValues, switched: bool) {
        self.t = t1;
        self.y = step.y1;
        self.u = step.u1;
        self.g = g1;
        let (y, u) = (self.y, self.u);
        // From the slope, as on the plain path, so the extremes do not depend on which path
        // a step took (an output sample sends a step down this one).
        self.note_tension(t1, &y, &u, self.tension_from_slope(&y, &step.f1));
        self.f = step.f1;
        if switched {
            self.taut = !self.taut;
            self.update_slack(t1);
            self.f = self.k.rhs(&u, &y, self.taut);
            self.note_tension(t1, &y, &u, self.tension(&u, &y));
        }
        self.advance_grid();
    }

    /// Takes one step in the current mode from (t, y, f): RK4 with size `h`, or Dormand–Prince
    /// with error control starting from `h` (rejections shrink it; unless `fixed`, the proposal
    /// for the next step is kept). With `fixed`, Dormand–Prince takes exactly `h` (used to end
    /// a step on a switching time).
    fn take_step(&mut self, t: f64, h: f64, fixed: bool) -> Result<Step> {
        if self.taut {
            self.take_step_in::<true>(t, h, fixed)
        } else {
            self.take_step_in::<false>(t, h, fixed)
        }
    }

    /// [`Self::take_step`] in mode `TAUT` (the current one).
    #[inline(always)]
    fn take_step_in<const TAUT: bool>(&mut self, t: f64, h: f64, fixed: bool) -> Result<Step> {
        let sys = self.fixed::<TAUT>();
        let (y, f) = (&self.y, &self.f);
        let step = match self.set.integrator {
            Integrator::Rk4 => {
                let (uh, u1) = self.rotor.advance(self.model, t, h);
                let (y1, f1) = rk4_step_with(&sys, t, y, f, h, &uh, &u1);
                Step {
                    y1,
                    f1,
                    u1,
                    dense: None,
                    h,
                }
            }
            Integrator::Dopri5 => {
                let dopri = &self.dopri;
                let mut hh = h.min(dopri.max_step);
                let mut reject_run = false;
                loop {
                    let model = self.model;
                    let u = self.phase.inputs(t, hh, |tt| model.inputs(tt));
                    let a = dopri_step_with(&sys, t, y, f, hh, dopri, &u);
                    if a.err <= 1.0 || (fixed && a.err.is_finite()) {
                        let fac = dopri_factor(a.err);
                        if !fixed {
                            self.h = hh * if reject_run { fac.min(1.0) } else { fac };
                        }
                        break Step {
                            y1: a.y1,
                            f1: a.f1,
                            u1: a.u1,
                            dense: Some(a.dense),
                            h: hh,
                        };
                    }
                    self.rejected += 1;
                    reject_run = true;
                    hh *= dopri_factor(a.err).min(0.9);
                    if hh < dopri.min_step {
                        return Err(SimError::IntegrationFailed {
                            time_s: t,
                            reason: format!(
                                "step size fell below {} s",
                                crate::number(dopri.min_step)
                            ),
                        });
                    }
                }
            }
        };
        if step.y1.iter().any(|v| !v.is_finite()) {
            return Err(non_finite(t));
        }
        Ok(step)
    }

    /// The result of the run that ended at `end`.
    fn finish(mut self, end: End) -> SimResult {
        if let Some(c) = self.contact.take() {
            // Followed past contact: the record is the one at contact.
            self.events.truncate(c.events);
            self.event_points.truncate(c.event_points);
            self.samples.truncate(c.samples);
            self.slack_intervals.truncate(c.slack_intervals);
            self.slack_start = c.slack_start;
            self.ext = c.ext;
            self.steps = c.steps;
            self.rejected = c.rejected;
        }
        if let Some(s) = self.slack_start.take() {
            self.slack_intervals.push([s, end.t]);
        }
        let final_state = sample(end.t, &end.y, &end.u, self.tension(&end.u, &end.y));
        let record = Record {
            model: Model::Viscoelastic,
            integrator: Some(self.set.integrator),
            tension_form: Some(self.model.params.tether.tension),
            extremes: self.ext,
            events: self.events,
            event_points: self.event_points,
            samples: self.samples,
            slack_intervals: self.slack_intervals,
            steps: (self.steps, self.rejected),
            least_separation: self.least,
            clearance: self.clearance,
        };
        record.finish(
            end.reason,
            final_state,
            end.y[idx::W_TETHER],
            Some(end.y[idx::W_WINCH]),
        )
    }
}

/// The error of a step whose state became non-finite.
fn non_finite(t: f64) -> SimError {
    SimError::IntegrationFailed {
        time_s: t,
        reason: "the state became non-finite (step too large for the tether's stiffness?)".into(),
    }
}

/// One accepted step of the driver.
struct Step {
    y1: [f64; STATE_LEN],
    f1: [f64; STATE_LEN],
    u1: LawEval,
    /// Dormand–Prince's continuous extension; `None` for RK4, whose cubic Hermite interpolant
    /// is built from the step's ends only when an event or an output needs it.
    dense: Option<Dense<STATE_LEN>>,
    h: f64,
}

impl Step {
    /// The state at `tt` on the step's interpolant from (t, y, f), without building it.
    #[inline]
    fn eval(
        &self,
        t: f64,
        y: &[f64; STATE_LEN],
        f: &[f64; STATE_LEN],
        tt: f64,
    ) -> [f64; STATE_LEN] {
        match &self.dense {
            Some(d) => d.eval(tt),
            None => self.interp(t, y, f).eval(tt),
        }
    }

    /// Where the debris's acceleration (the slope of ẋ2, ±T/m2) is stationary inside the
    /// step from (t, y, f), with its value there ([`Dense::stationary_slopes`]).
    #[inline]
    fn stationary_debris_accel(
        &self,
        t: f64,
        y: &[f64; STATE_LEN],
        f: &[f64; STATE_LEN],
    ) -> ([(f64, f64); 2], usize) {
        let v = idx::V2;
        match &self.dense {
            Some(d) => d.stationary_slopes(v),
            None => Dense::<1>::Hermite {
                t0: t,
                h: self.h,
                y0: [y[v]],
                f0: [f[v]],
                y1: [self.y1[v]],
                f1: [self.f1[v]],
            }
            .stationary_slopes(0),
        }
    }

    /// The interpolant over the step from (t, y, f).
    fn interp(&self, t: f64, y: &[f64; STATE_LEN], f: &[f64; STATE_LEN]) -> Dense<STATE_LEN> {
        self.dense.unwrap_or(Dense::Hermite {
            t0: t,
            h: self.h,
            y0: *y,
            f0: *f,
            y1: self.y1,
            f1: self.f1,
        })
    }
}
