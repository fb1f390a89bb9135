//! The viscoelastic run: steps of RK4 or Dormand–Prince in a fixed slack/taut mode, event
//! location on each step's interpolant, output samples and the run's extremes.

use crate::error::{Result, SimError};
use crate::events::{crossings, may_cross, Event, EventKind};
use crate::initial::InitialState;
use crate::integrate::{
    dopri_factor, dopri_step, initial_step, rk4_step_with, Dense, DopriSettings, System,
};
use crate::law::{LawEval, SeriesLaw};
use crate::result::{finish, EndReason, Extremes, Sample, SimResult};
use crate::settings::{Integrator, Model, SimSettings, StopAt};
use crate::viscoelastic::{idx, InMode, Viscoelastic, STATE_LEN};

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
    #[inline]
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

/// Takes one step in a fixed mode: RK4 with size `h`, or Dormand–Prince with error control
/// starting from `h` (rejections shrink it; `h_next` receives the proposal for the next step).
/// With `fixed`, Dormand–Prince takes exactly `h` (used to end a step on a switching time).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn take_step(
    sys: &InMode<'_>,
    rotor: &mut Rotor<'_>,
    set: &SimSettings,
    dopri: &DopriSettings,
    t: f64,
    y: &[f64; STATE_LEN],
    f: &[f64; STATE_LEN],
    h: f64,
    fixed: bool,
    h_next: &mut f64,
    rejected: &mut u64,
) -> Result<Step> {
    let step = match set.integrator {
        Integrator::Rk4 => {
            let (uh, u1) = rotor.advance(sys.model, t, h);
            let (y1, f1) = rk4_step_with(sys, t, y, f, h, &uh, &u1);
            Step {
                y1,
                f1,
                u1,
                dense: None,
                h,
            }
        }
        Integrator::Dopri5 => {
            let mut hh = h.min(dopri.max_step);
            let mut reject_run = false;
            loop {
                let a = dopri_step(sys, t, y, f, hh, dopri);
                if a.err <= 1.0 || (fixed && a.err.is_finite()) {
                    let fac = dopri_factor(a.err);
                    if !fixed {
                        *h_next = hh * if reject_run { fac.min(1.0) } else { fac };
                    }
                    break Step {
                        y1: a.y1,
                        f1: a.f1,
                        u1: a.u1,
                        dense: Some(a.dense),
                        h: hh,
                    };
                }
                *rejected += 1;
                reject_run = true;
                hh *= dopri_factor(a.err).min(0.9);
                if hh < dopri.min_step {
                    return Err(SimError::IntegrationFailed {
                        time_s: t,
                        reason: format!("step size fell below {:e} s", dopri.min_step),
                    });
                }
            }
        }
    };
    if step.y1.iter().any(|v| !v.is_finite()) {
        return Err(SimError::IntegrationFailed {
            time_s: t,
            reason: "the state became non-finite (step too large for the tether's stiffness?)"
                .into(),
        });
    }
    Ok(step)
}

/// Index of the switching function among [`EventFns::eval`]'s outputs.
const SWITCH: usize = 1;

/// Could event function `k` cross zero inside a step of size `h`?
#[inline]
fn flagged(g0: &[(f64, f64); 4], g1: &[(f64, f64); 4], k: usize, h: f64) -> bool {
    may_cross(g0[k].0, g1[k].0, g0[k].1, g1[k].1, h)
}

/// All crossings of event function `k` over a step (interpolant `dense` from t), with the
/// side before each.
#[allow(clippy::too_many_arguments)]
fn scan(
    model: &Viscoelastic,
    ev: &EventFns,
    dense: &Dense<STATE_LEN>,
    t: f64,
    g0: &[(f64, f64); 4],
    g1: &[(f64, f64); 4],
    k: usize,
    n_sub: usize,
) -> Vec<(f64, bool)> {
    let gfun = |tt: f64| {
        let yy = dense.eval(tt);
        let uu = model.law.eval(tt);
        ev.eval(&uu, &yy)[k].0
    };
    crossings(gfun, t, dense.t1(), g0[k].0, g1[k].0, n_sub)
}

pub(crate) fn run_viscoelastic(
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
    // Exactly at its length (|d| = L) the tether starts in the taut mode (ε = 0 there, so the
    // tension is C·ε̇ and the two modes agree on the spring part).
    let mut taut = (y[idx::X1] - y[idx::X2]).abs() >= u.l;
    let mut f = InMode { model, taut }.rhs(0.0, &u, &y);
    let t0_tension = model.force_in(&u, &y, taut).tension;
    let mut slack_start = if taut { None } else { Some(0.0) };
    let mut slack_intervals = Vec::new();
    let mut ext = Extremes::new(0.0, t0_tension);
    let mut events: Vec<Event> = Vec::new();
    let mut trajectory = vec![sample(0.0, &y, &u, t0_tension)];
    let mut next_out = set.output_step_s;
    let mut h = match set.integrator {
        Integrator::Rk4 => set.step_s,
        Integrator::Dopri5 => initial_step(&InMode { model, taut }, t, &y, &f, &dopri),
    };
    let mut grid_k: u64 = 1;
    let (mut steps, mut rejected) = (0u64, 0u64);
    let mut g_prev = ev.eval(&u, &y);
    let n_sub = match set.integrator {
        Integrator::Rk4 => 4,
        Integrator::Dopri5 => 16,
    };
    let mut end: Option<(EndReason, f64, [f64; STATE_LEN], LawEval)> = None;
    let mut rotor = Rotor::new(model, set.step_s);
    let mut found: Vec<(f64, EventKind)> = Vec::new();
    let mut flips_in_place = 0u32;
    let m2 = model.params.debris_mass_kg;
    while end.is_none() {
        if steps >= set.max_steps {
            return Err(SimError::IntegrationFailed {
                time_s: t,
                reason: format!("max_steps ({}) reached", set.max_steps),
            });
        }
        let sys = InMode { model, taut };
        let mut pending: Option<(Step, [(f64, f64); 4])> = None;
        if set.integrator == Integrator::Rk4 {
            // Fast path: RK4 steps with nothing to locate and nothing to output, committed
            // here without building an interpolant. The first step that needs more is handed
            // to the general path below.
            loop {
                let h_try = grid_k as f64 * set.step_s - t;
                let (uh, u1) = rotor.advance(model, t, h_try);
                let (y1, f1) = rk4_step_with(&sys, t, &y, &f, h_try, &uh, &u1);
                let g1 = ev.eval(&u1, &y1);
                let t1 = t + h_try;
                // Docking and the floor need L within the docking radius (g >= L − r > 0
                // otherwise), so far from the end only collision and the switch are tested.
                let near_end =
                    u1.l <= 2.0 * set.docking_radius_m || u.l <= 2.0 * set.docking_radius_m;
                let plain = steps < set.max_steps
                    && y1.iter().all(|v| v.is_finite())
                    && next_out > t1 + 1e-12 * tk
                    && t1 <= tk
                    && !flagged(&g_prev, &g1, 0, h_try)
                    && !flagged(&g_prev, &g1, SWITCH, h_try)
                    && !(near_end
                        && (flagged(&g_prev, &g1, 2, h_try) || flagged(&g_prev, &g1, 3, h_try)));
                if !plain {
                    let step = Step {
                        y1,
                        f1,
                        u1,
                        dense: None,
                        h: h_try,
                    };
                    pending = Some((step, g1));
                    break;
                }
                steps += 1;
                t = t1;
                y = y1;
                f = f1;
                u = u1;
                g_prev = g1;
                let pull = f[idx::V2] * m2;
                ext.add(
                    t,
                    if y[idx::X1] >= y[idx::X2] {
                        pull
                    } else {
                        -pull
                    },
                );
                grid_k += 1;
            }
            if steps >= set.max_steps {
                continue;
            }
            if let Some((st, _)) = &pending {
                if st.y1.iter().any(|v| !v.is_finite()) {
                    return Err(SimError::IntegrationFailed {
                        time_s: t,
                        reason: "the state became non-finite (step too large for the tether's stiffness?)".into(),
                    });
                }
            }
        }
        let (mut step, mut g1) = match pending {
            Some(p) => p,
            None => {
                let st = take_step(
                    &sys,
                    &mut rotor,
                    set,
                    &dopri,
                    t,
                    &y,
                    &f,
                    h,
                    false,
                    &mut h,
                    &mut rejected,
                )?;
                let g1 = ev.eval(&st.u1, &st.y1);
                (st, g1)
            }
        };
        // Does the trajectory leave the current mode inside the step? Then end the step there.
        let leave = if flagged(&g_prev, &g1, SWITCH, step.h) {
            scan(
                model,
                &ev,
                &step.interp(t, &y, &f),
                t,
                &g_prev,
                &g1,
                SWITCH,
                n_sub,
            )
            .into_iter()
            .find(|&(_, pos_before)| pos_before == taut)
        } else {
            None
        };
        let mut switched = false;
        if let Some((te, _)) = leave {
            if te - t <= 1e-12 * tk.max(1.0) {
                // The mode is left right at the step start: flip without stepping.
                flips_in_place += 1;
                if flips_in_place > 8 {
                    return Err(SimError::IntegrationFailed {
                        time_s: t,
                        reason: "the tether switches between slack and taut without advancing"
                            .into(),
                    });
                }
                taut = !taut;
                events.push(event(
                    if taut {
                        EventKind::Taut
                    } else {
                        EventKind::Slack
                    },
                    t,
                    &y,
                    &u,
                ));
                update_slack(&mut slack_start, &mut slack_intervals, taut, t);
                f = InMode { model, taut }.rhs(t, &u, &y);
                continue;
            }
            let mut unused = h;
            step = take_step(
                &sys,
                &mut rotor,
                set,
                &dopri,
                t,
                &y,
                &f,
                te - t,
                true,
                &mut unused,
                &mut rejected,
            )?;
            g1 = ev.eval(&step.u1, &step.y1);
            switched = true;
        }
        flips_in_place = 0;
        let t1 = t + step.h;
        found.clear();
        let needs_interp = [0, 2, 3].iter().any(|&k| flagged(&g_prev, &g1, k, step.h))
            || next_out <= t1 + 1e-12 * tk;
        if !needs_interp && !switched {
            // The common step: nothing to locate, nothing to output.
            steps += 1;
            t = t1;
            y = step.y1;
            u = step.u1;
            g_prev = g1;
            f = step.f1;
            // The debris' acceleration carries the tension: m2·ẍ2 = ±T (sign of x1 − x2).
            let pull = f[idx::V2] * m2;
            ext.add(
                t,
                if y[idx::X1] >= y[idx::X2] {
                    pull
                } else {
                    -pull
                },
            );
            if set.integrator == Integrator::Rk4
                && t >= grid_k as f64 * set.step_s - 1e-9 * set.step_s
            {
                grid_k += 1;
            }
            continue;
        }
        let dense = step.interp(t, &y, &f);
        for k in [0, 2, 3] {
            if !flagged(&g_prev, &g1, k, step.h) {
                continue;
            }
            for (te, pos_before) in scan(model, &ev, &dense, t, &g_prev, &g1, k, n_sub) {
                let kind = match (k, pos_before) {
                    (0, _) => Some(EventKind::Collision),
                    (2, true) => Some(EventKind::Docking),
                    (3, true) => Some(EventKind::LengthFloor),
                    _ => None,
                };
                if let Some(kind) = kind {
                    found.push((te, kind));
                }
            }
        }
        if switched {
            found.push((
                t1,
                if taut {
                    EventKind::Slack
                } else {
                    EventKind::Taut
                },
            ));
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut t_cut = t1;
        for &(te, kind) in &found {
            let (ye, ue) = if te == t1 {
                (step.y1, step.u1)
            } else {
                (dense.eval(te), model.law.eval(te))
            };
            events.push(event(kind, te, &ye, &ue));
            ext.add(te, model.force_in(&ue, &ye, taut).tension);
            match kind {
                EventKind::Collision if set.stop_at == StopAt::Collision => {
                    end = Some((EndReason::Collision, te, ye, ue));
                }
                EventKind::Docking => end = Some((EndReason::Docking, te, ye, ue)),
                EventKind::LengthFloor => end = Some((EndReason::LengthFloor, te, ye, ue)),
                _ => {}
            }
            if end.is_some() {
                t_cut = te;
                break;
            }
        }
        while next_out <= t_cut + 1e-12 * tk {
            let yo = dense.eval(next_out);
            let uo = model.law.eval(next_out);
            trajectory.push(sample(
                next_out,
                &yo,
                &uo,
                model.force_in(&uo, &yo, taut).tension,
            ));
            next_out += set.output_step_s;
        }
        steps += 1;
        if end.is_some() {
            break;
        }
        t = t1;
        y = step.y1;
        u = step.u1;
        g_prev = g1;
        ext.add(t, model.force_in(&u, &y, taut).tension);
        if switched {
            taut = !taut;
            update_slack(&mut slack_start, &mut slack_intervals, taut, t);
            f = InMode { model, taut }.rhs(t, &u, &y);
            ext.add(t, model.force_in(&u, &y, taut).tension);
        } else {
            f = step.f1;
        }
        if set.integrator == Integrator::Rk4 && t >= grid_k as f64 * set.step_s - 1e-9 * set.step_s
        {
            grid_k += 1;
        }
        if t > tk {
            // Unreachable when the floor event works (L(t_k) = 0 < floor); kept so a run can
            // never loop past the law.
            end = Some((EndReason::LengthFloor, t, y, u));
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
    let final_state = sample(
        t_end,
        &y_end,
        &u_end,
        model.force_in(&u_end, &y_end, taut).tension,
    );
    if trajectory.last().is_none_or(|s| s.time_s < t_end) {
        trajectory.push(final_state);
    }
    let mut r = finish(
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
    );
    r.summary.winch_work_j = Some(y_end[idx::W_WINCH]);
    Ok(r)
}

fn event(kind: EventKind, t: f64, y: &[f64; STATE_LEN], u: &LawEval) -> Event {
    Event {
        kind,
        time_s: t,
        separation_m: y[idx::X1] - y[idx::X2],
        relative_speed_mps: (y[idx::V1] - y[idx::V2]).abs(),
        length_m: u.l,
    }
}

fn update_slack(slack_start: &mut Option<f64>, intervals: &mut Vec<[f64; 2]>, taut: bool, t: f64) {
    if taut {
        if let Some(s) = slack_start.take() {
            intervals.push([s, t]);
        }
    } else {
        *slack_start = Some(t);
    }
}
