//! The inextensible tether of §II in closed form: tension (10), motion (11), work (23), exact
//! tension extrema from the polynomial in x = cos ωt, and the least thrust (eq. (20) generalised).

use crate::chebyshev;
use crate::error::{Result, SimError};
use crate::events::{Event, EventKind};
use crate::initial::InitialState;
use crate::input::Input;
use crate::law::{LengthLaw, SeriesLaw};
use crate::params::SystemParams;
use crate::result::{Clearance, EndReason, Extremes, Record, Sample, SampleKind, SimResult};
use crate::settings::{Model, SimSettings, StopAt};

/// Exact extrema of the tension over an interval.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct TensionExtrema {
    /// Smallest tension (N).
    pub min_n: f64,
    /// Its time (s).
    pub min_time_s: f64,
    /// Largest tension (N).
    pub max_n: f64,
    /// Its time (s).
    pub max_time_s: f64,
}

/// The rigid-tether model for one system and one cosine-series law.
///
/// With l = L(t), eq. (10) reads T = M (F/m1 − L̈); since L̈ is a Chebyshev series in
/// x = cos ωt, so is T, and its extrema over [0, t_k] are the end points and the roots of dT/dx.
///
/// ```
/// use tether_sim::{LawSpec, Rigid, SeriesLaw, SystemParams};
/// let p = SystemParams::table1();
/// let law = SeriesLaw::new(&LawSpec::paper_law8(), 20.0, 50.0).unwrap();
/// let rigid = Rigid::new(&p, &law).unwrap();
/// // Eq. (20): law (8) needs F > m1 L0 ω²/2 = 29.85 N for Table 1.
/// approx::assert_relative_eq!(rigid.least_thrust(0.0), 29.845, max_relative = 1e-4);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Rigid {
    params: SystemParams,
    law: SeriesLaw,
    /// Chebyshev coefficients of T in x = cos ωt.
    tension: Vec<f64>,
}

/// Converts x = cos ωt in [−1, 1] to t in [0, t_k].
fn time_of(x: f64, omega: f64) -> f64 {
    x.clamp(-1.0, 1.0).acos() / omega
}

impl Rigid {
    /// Builds the model. The law must have the system's L0 and t_k.
    pub fn new(params: &SystemParams, law: &SeriesLaw) -> Result<Self> {
        params.validate()?;
        let tol = 1e-12;
        if (law.initial_length() - params.initial_length_m).abs() > tol * params.initial_length_m {
            return Err(SimError::invalid(
                Input::Law.field("initial_length_m"),
                law.initial_length(),
                "must equal system.initial_length_m",
            ));
        }
        if (law.duration() - params.duration_s).abs() > tol * params.duration_s {
            return Err(SimError::invalid(
                Input::Law.field("duration_s"),
                law.duration(),
                "must equal system.duration_s",
            ));
        }
        let m = params.reduced_mass();
        let mut tension: Vec<f64> = law.accel_series().iter().map(|a| -m * a).collect();
        tension[0] += m * params.thrust_n / params.tug_mass_kg;
        Ok(Self {
            params: *params,
            law: law.clone(),
            tension,
        })
    }

    /// The system.
    pub fn params(&self) -> &SystemParams {
        &self.params
    }

    /// The law.
    pub fn law(&self) -> &SeriesLaw {
        &self.law
    }

    /// Chebyshev coefficients of T(x), x = cos ωt.
    pub fn tension_series(&self) -> &[f64] {
        &self.tension
    }

    /// Tension at time t, eq. (10).
    pub fn tension(&self, t: f64) -> f64 {
        let m = self.params.reduced_mass();
        m * (self.params.thrust_n / self.params.tug_mass_kg - self.law.eval(t).lddot)
    }

    /// Exact extrema of T over [0, t_k].
    pub fn tension_extrema(&self) -> TensionExtrema {
        self.tension_extrema_until(self.params.duration_s)
    }

    /// Exact extrema of T over [0, t_end]: candidates are both ends and the roots of dT/dx that
    /// fall inside (computed from the colleague matrix).
    pub fn tension_extrema_until(&self, t_end: f64) -> TensionExtrema {
        let w = self.law.omega();
        let x_end = (w * t_end.clamp(0.0, self.params.duration_s)).cos();
        let mut cand = vec![1.0, x_end];
        cand.extend(
            chebyshev::roots_in_unit_interval(&chebyshev::derivative(&self.tension))
                .into_iter()
                .filter(|x| *x >= x_end),
        );
        let mut best = TensionExtrema {
            min_n: f64::INFINITY,
            min_time_s: 0.0,
            max_n: f64::NEG_INFINITY,
            max_time_s: 0.0,
        };
        for x in cand {
            let v = chebyshev::eval_t(&self.tension, x);
            let t = time_of(x, w);
            if v < best.min_n {
                best.min_n = v;
                best.min_time_s = t;
            }
            if v > best.max_n {
                best.max_n = v;
                best.max_time_s = t;
            }
        }
        best
    }

    /// The least separation L(t) of the rigid tether over [0, t_end] and its time: candidates
    /// are both ends and the roots of dL/dx inside. With `past_contact` (a run stopped at a
    /// collision) the interval runs on to the next stationary point of L after t_end (or t_k),
    /// so the value is how far below zero the length goes past contact.
    pub fn least_separation_until(&self, t_end: f64, past_contact: bool) -> (f64, f64) {
        let w = self.law.omega();
        let c = self.law.length_series();
        let roots = chebyshev::roots_in_unit_interval(&chebyshev::derivative(c));
        let mut x_end = (w * t_end.clamp(0.0, self.params.duration_s)).cos();
        if past_contact {
            // x = cos ωt falls as t rises: the next stationary point is the largest root below.
            x_end = roots
                .iter()
                .copied()
                .filter(|x| *x < x_end)
                .fold(-1.0, f64::max);
        }
        let mut best = (f64::INFINITY, 0.0);
        for x in [1.0, x_end]
            .into_iter()
            .chain(roots.into_iter().filter(|x| *x >= x_end))
        {
            let v = chebyshev::eval_t(c, x);
            if v < best.0 {
                best = (v, time_of(x, w));
            }
        }
        best
    }

    /// The least thrust F for which min_t T(t) >= `min_tension_n` with this law — eq. (20)
    /// generalised to any coefficients, from the exact maximum of L̈ over [0, t_k]:
    /// F = m1 (T_min/M + max L̈).
    pub fn least_thrust(&self, min_tension_n: f64) -> f64 {
        let (_, max) = chebyshev::extrema(self.law.accel_series());
        self.params.tug_mass_kg * (min_tension_n / self.params.reduced_mass() + max.value)
    }

    /// Work of the tension over the whole manoeuvre by eq. (23): W = (m2/m) L0 F. (It holds for
    /// every law with zero end rates: see docs/model.md, erratum E6.)
    pub fn work_closed_form(&self) -> f64 {
        let p = &self.params;
        p.debris_mass_kg / p.total_mass() * p.initial_length_m * p.thrust_n
    }

    /// W = −∫₀^{t_end} T L̇ dt by composite Gauss–Legendre quadrature (5 nodes on `panels`
    /// equal panels): an independent check of [`Rigid::work_closed_form`].
    pub fn work_quadrature(&self, t_end: f64, panels: usize) -> f64 {
        const X: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683_1,
            0.538_469_310_105_683_1,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let n = panels.max(1);
        let h = t_end / n as f64;
        let mut acc = 0.0;
        for i in 0..n {
            let mid = (i as f64 + 0.5) * h;
            for (x, w) in X.iter().zip(W.iter()) {
                let t = mid + 0.5 * h * x;
                acc += w * self.tension(t) * self.law.eval(t).ldot;
            }
        }
        -acc * 0.5 * h
    }

    /// Positions and velocities [x1, x2, ẋ1, ẋ2] at t, eq. (11) integrated twice: the centre of
    /// mass moves under F/m from its initial state; x1 = x_c + (m2/m) L, x2 = x_c − (m1/m) L.
    pub fn state(&self, t: f64, initial: &InitialState) -> [f64; 4] {
        let p = &self.params;
        let m = p.total_mass();
        let (m1r, m2r) = (p.tug_mass_kg / m, p.debris_mass_kg / m);
        let xc0 = m1r * initial.tug_position_m + m2r * initial.debris_position_m;
        let vc0 = m1r * initial.tug_velocity_mps + m2r * initial.debris_velocity_mps;
        let xc = xc0 + vc0 * t + 0.5 * p.thrust_n / m * t * t;
        let vc = vc0 + p.thrust_n / m * t;
        let e = self.law.eval(t);
        [
            xc + m2r * e.l,
            xc - m1r * e.l,
            vc + m2r * e.ldot,
            vc - m1r * e.ldot,
        ]
    }

    /// Times (s) in (0, t_k) where the series `c` (in x) crosses `level`, with the sign before
    /// the crossing (true = above), in time order.
    fn level_crossings(&self, c: &[f64], level: f64) -> Vec<(f64, bool)> {
        let mut shifted = c.to_vec();
        shifted[0] -= level;
        let w = self.law.omega();
        let mut roots = chebyshev::roots_in_unit_interval(&shifted);
        roots.sort_by(|a, b| b.total_cmp(a)); // descending x = ascending t
        let mut out = Vec::new();
        for x in roots {
            if !(-1.0 + 1e-9..1.0 - 1e-12).contains(&x) {
                continue;
            }
            // Sign just before (larger x) and after the root.
            let dx = 1e-7_f64.min((1.0 - x) / 2.0);
            let before = chebyshev::eval_t(&shifted, (x + dx).min(1.0));
            let after = chebyshev::eval_t(&shifted, (x - dx).max(-1.0));
            if (before > 0.0) != (after > 0.0) || before.abs() < 1e-12 || after.abs() < 1e-12 {
                out.push((time_of(x, w), before > 0.0));
            }
        }
        out
    }
}

/// The rigid model as a run: closed-form trajectory and exact events (collision where L(t)
/// reaches 0 before t_k, slack where the law needs T < 0, docking where L reaches the docking
/// radius).
pub(crate) fn simulate_rigid(
    params: &SystemParams,
    law: &LengthLaw,
    initial: &InitialState,
    set: &SimSettings,
) -> Result<SimResult> {
    let Some(series) = law.as_series() else {
        return Err(SimError::unsupported_law(
            Input::Law.field("family"),
            "elastic_feedforward",
            "the rigid model needs a cosine-series law (odd_cosine or cosine)",
        ));
    };
    let rigid = Rigid::new(params, series)?;
    check_rigid_start(params, initial)?;
    let run = RigidRun {
        rigid: &rigid,
        series,
        initial,
    };
    let found = rigid_events(&rigid, series, params.duration_s, set.docking_radius_m);
    let walk = run.walk(found, set.stop_at, params.duration_s);
    let t_end = walk.t_end;
    let extremes = run.extremes(t_end);
    let samples = if set.output_samples {
        run.samples(t_end, set.output_step_s)
    } else {
        Vec::new()
    };
    let record = Record {
        model: Model::Rigid,
        integrator: None,
        tension_form: None,
        extremes,
        events: walk.events,
        event_points: walk.event_points,
        samples,
        slack_intervals: walk.slack_intervals,
        steps: (0, 0),
        least_separation: rigid.least_separation_until(t_end, walk.reason == EndReason::Collision),
        // A rigid tether is never slack: no slack minimum, the initial separation L0.
        clearance: Clearance::start(run.sample(0.0).length_m),
    };
    Ok(record.finish(
        walk.reason,
        run.sample(t_end),
        rigid.work_quadrature(t_end, 400),
        None,
    ))
}

/// The rigid model starts with the tether just taut and at rest relative to the bodies:
/// x1 − x2 = L0 and l̇(0) = 0.
fn check_rigid_start(params: &SystemParams, initial: &InitialState) -> Result<()> {
    let l0 = params.initial_length_m;
    if (initial.tug_position_m - initial.debris_position_m - l0).abs() > 1e-9 * l0 {
        return Err(SimError::invalid(
            Input::InitialState.field("tug_position_m"),
            initial.tug_position_m,
            "must equal debris_position_m + initial_length_m for the rigid model",
        ));
    }
    if (initial.tug_velocity_mps - initial.debris_velocity_mps).abs() > 1e-12 {
        return Err(SimError::invalid(
            Input::InitialState.field("tug_velocity_mps"),
            initial.tug_velocity_mps,
            "must equal debris_velocity_mps for the rigid model (l̇(0) = 0)",
        ));
    }
    Ok(())
}

/// Every event of the law in time order: slack and taut where T crosses 0, collisions where L
/// reaches 0 strictly before `tk`, and docking at the last downward crossing of the docking
/// radius.
fn rigid_events(
    rigid: &Rigid,
    series: &SeriesLaw,
    tk: f64,
    docking_radius_m: f64,
) -> Vec<(f64, EventKind)> {
    let mut found: Vec<(f64, EventKind)> = Vec::new();
    for (t, above) in rigid.level_crossings(rigid.tension_series(), 0.0) {
        found.push((
            t,
            if above {
                EventKind::Slack
            } else {
                EventKind::Taut
            },
        ));
    }
    // Collisions: L(t) = 0 strictly before t_k (the root at x = −1 is t_k itself).
    for (t, _) in rigid.level_crossings(series.length_series(), 0.0) {
        if t < tk * (1.0 - 1e-9) {
            found.push((t, EventKind::Collision));
        }
    }
    // Also a law that stays at or below zero from a touching root: covered by sign tests above.
    let dock = rigid
        .level_crossings(series.length_series(), docking_radius_m)
        .into_iter()
        .filter(|(_, above)| *above)
        .map(|(t, _)| t)
        .next_back();
    if let Some(t) = dock {
        found.push((t, EventKind::Docking));
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    found
}

/// The events up to the end of the run, their marked points, the slack intervals, and why and
/// when the run ends.
struct Walk {
    events: Vec<Event>,
    event_points: Vec<Sample>,
    slack_intervals: Vec<[f64; 2]>,
    reason: EndReason,
    t_end: f64,
}

/// One rigid run: the model, its law and the initial state the closed form starts from.
struct RigidRun<'a> {
    rigid: &'a Rigid,
    series: &'a SeriesLaw,
    initial: &'a InitialState,
}

impl RigidRun<'_> {
    /// The output sample at `t` from the closed form.
    fn sample(&self, t: f64) -> Sample {
        let s = self.rigid.state(t, self.initial);
        Sample {
            time_s: t,
            tug_position_m: s[0],
            debris_position_m: s[1],
            tug_velocity_mps: s[2],
            debris_velocity_mps: s[3],
            length_m: self.series.eval(t).l,
            tension_n: self.rigid.tension(t),
            kind: SampleKind::Output,
        }
    }

    /// Walks the events in time order until the run ends (docking, or a collision when it
    /// stops at one; else t_k), recording each and the slack intervals.
    fn walk(&self, found: Vec<(f64, EventKind)>, stop_at: StopAt, tk: f64) -> Walk {
        let mut events = Vec::new();
        let mut event_points = Vec::new();
        let mut end: Option<(EndReason, f64)> = None;
        let mut slack_start = if self.rigid.tension(0.0) < 0.0 {
            Some(0.0)
        } else {
            None
        };
        let mut slack_intervals = Vec::new();
        for (t, kind) in found {
            let e = self.series.eval(t);
            events.push(Event {
                kind,
                time_s: t,
                separation_m: e.l,
                relative_speed_mps: e.ldot.abs(),
                length_m: e.l,
            });
            event_points.push(self.sample(t).marked(kind.into()));
            match kind {
                EventKind::Slack => slack_start = Some(t),
                EventKind::Taut => {
                    if let Some(s) = slack_start.take() {
                        slack_intervals.push([s, t]);
                    }
                }
                EventKind::Collision if stop_at == StopAt::Collision => {
                    end = Some((EndReason::Collision, t));
                }
                EventKind::Docking => end = Some((EndReason::Docking, t)),
                _ => {}
            }
            if end.is_some() {
                break;
            }
        }
        // No docking crossing (cannot happen for a valid law, L(t_k) = 0 < radius): end at t_k.
        let (reason, t_end) = end.unwrap_or((EndReason::LengthFloor, tk));
        if let Some(s) = slack_start.take() {
            slack_intervals.push([s, t_end]);
        }
        Walk {
            events,
            event_points,
            slack_intervals,
            reason,
            t_end,
        }
    }

    /// The exact tension extrema up to `t_end`, as points whose tension is the exact value.
    fn extremes(&self, t_end: f64) -> Extremes {
        let ex = self.rigid.tension_extrema_until(t_end);
        let mut peak = self.sample(ex.max_time_s);
        peak.tension_n = ex.max_n;
        let mut min = self.sample(ex.min_time_s);
        min.tension_n = ex.min_n;
        let mut extremes = Extremes::new(peak);
        extremes.min = min.marked(SampleKind::MinTension);
        extremes
    }

    /// Output samples every `step` seconds before `t_end`.
    fn samples(&self, t_end: f64, step: f64) -> Vec<Sample> {
        let mut samples = Vec::new();
        let mut i = 0u64;
        loop {
            let t = i as f64 * step;
            if t >= t_end {
                break;
            }
            samples.push(self.sample(t));
            i += 1;
        }
        samples
    }
}
