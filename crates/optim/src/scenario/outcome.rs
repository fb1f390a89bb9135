//! The verdict on one scenario run: the requirements, their violations, the exact reel
//! extrema of the commanded length, and the check of a simulated run against the settings.

use serde::{Deserialize, Serialize};
use tether_sim::chebyshev;
use tether_sim::{EndReason, EventKind, LengthLaw, Summary, TensionForm};

use super::capture::Scenario;
use super::settings::ElasticSettings;

/// Relative slack allowed on the reel limits when checking them (rounding of L̇, L̈).
pub const REEL_LIMIT_REL_TOL: f64 = 1e-9;

/// Which requirement of a capture (docs/elastic.md) a violation breaks.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Requirement {
    /// The bodies met (x1 − x2 = 0) before docking, condition (15). `value`: relative speed at
    /// the first collision (m/s); `limit`: 0.
    NoCollision,
    /// The run ended without docking. `value`: separation at the end (m); `limit`: the docking
    /// radius.
    Docking,
    /// Docked too fast. `value`: relative speed at docking (m/s); `limit`:
    /// `max_docking_speed_mps`.
    DockingSpeed,
    /// The tension exceeded `max_peak_tension_n`. `value`: the peak (N).
    PeakTension,
    /// The tether was slack after `settle_time_s` for longer than `max_slack_time_s`. `value`:
    /// slack time after it (s); `limit`: `max_slack_time_s` (0 without one); `time_s`: when it
    /// first went slack after the settling time.
    Taut,
    /// The tension fell below `min_tension_n` after `settle_time_s`. `value`: the least
    /// tension after it (N, 0 where the tether is slack); `limit`: `min_tension_n`; `time_s`:
    /// when.
    MinTension,
    /// Docked outside `docking_window_s` of t_k. `value`: |docking time − t_k| (s); `limit`:
    /// the window.
    DockingWindow,
    /// The commanded length reels faster than `max_reel_speed_mps`. `value`: max |L̇| (m/s).
    ReelSpeed,
    /// The commanded length accelerates faster than `max_reel_accel_mps2`. `value`: max |L̈|.
    ReelAccel,
}

impl Requirement {
    /// The config-style name.
    pub fn name(self) -> &'static str {
        match self {
            Self::NoCollision => "no_collision",
            Self::Docking => "docking",
            Self::DockingSpeed => "docking_speed",
            Self::PeakTension => "peak_tension",
            Self::Taut => "taut",
            Self::MinTension => "min_tension",
            Self::DockingWindow => "docking_window",
            Self::ReelSpeed => "reel_speed",
            Self::ReelAccel => "reel_accel",
        }
    }
}

/// One broken requirement in one scenario × form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Violation {
    /// Which requirement.
    pub requirement: Requirement,
    /// When it is first broken (s).
    pub time_s: f64,
    /// The offending value (see [`Requirement`] for its meaning).
    pub value: f64,
    /// The limit it broke.
    pub limit: f64,
    /// The same in words, e.g. `collides at 12.520 s at 1.349 m/s`.
    pub message: String,
}

/// Largest reel speed and acceleration of a commanded length over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ReelExtrema {
    /// max |L̇| (m/s) on the grid.
    pub max_speed_mps: f64,
    /// When (s).
    pub max_speed_time_s: f64,
    /// max |L̈| (m/s²) on the grid.
    pub max_accel_mps2: f64,
    /// When (s).
    pub max_accel_time_s: f64,
}

/// max |L̇| and |L̈| of the commanded length `law` up to `t_end`. For a feedforward law, its
/// own [`tether_sim::FeedforwardLaw::rate_extrema`] over its whole duration: exact for a
/// winch-limited law (piecewise quadratic), on its grid (which includes the start transient)
/// otherwise; a length jump at capture (C = 0, unshaped, unlimited) counts as an infinite
/// speed (`null` in JSON). For a series law, exact over [0, `t_end`]: the ends and the roots of
/// L̈ and of its derivative as polynomials in x = cos ωt (colleague-matrix roots, as in
/// [`crate::verify`]).
pub fn reel_extrema(law: &LengthLaw, t_end: f64) -> ReelExtrema {
    if let Some(ff) = law.as_feedforward() {
        let r = ff.rate_extrema();
        let (v, vt) = if ff.length_jump() != 0.0 {
            // C = 0, unshaped and unlimited: the length jumps at capture (an infinite rate).
            (f64::INFINITY, 0.0)
        } else if r.max_payout_mps >= r.max_reel_in_mps {
            (r.max_payout_mps, r.max_payout_time_s)
        } else {
            (r.max_reel_in_mps, r.max_reel_in_time_s)
        };
        return ReelExtrema {
            max_speed_mps: v,
            max_speed_time_s: vt,
            max_accel_mps2: r.max_accel_mps2,
            max_accel_time_s: r.max_accel_time_s,
        };
    }
    let t_end = t_end.clamp(0.0, law.duration());
    let mut ex = ReelExtrema {
        max_speed_mps: 0.0,
        max_speed_time_s: 0.0,
        max_accel_mps2: 0.0,
        max_accel_time_s: 0.0,
    };
    let mut visit = |t: f64| {
        let e = law.eval(t);
        if e.ldot.abs() > ex.max_speed_mps {
            ex.max_speed_mps = e.ldot.abs();
            ex.max_speed_time_s = t;
        }
        if e.lddot.abs() > ex.max_accel_mps2 {
            ex.max_accel_mps2 = e.lddot.abs();
            ex.max_accel_time_s = t;
        }
    };
    visit(0.0);
    visit(t_end);
    if let Some(series) = law.as_series() {
        // Exact: with x = cos ωt, L̈ = P(x), so L̇ is extreme where P = 0 and L̈ where P' = 0
        // (or at the ends); t ↦ x is monotone on [0, t_k].
        let p = series.accel_series();
        let w = series.omega();
        let roots = chebyshev::roots_in_unit_interval(p)
            .into_iter()
            .chain(chebyshev::roots_in_unit_interval(&chebyshev::derivative(p)));
        for x in roots {
            let t = x.clamp(-1.0, 1.0).acos() / w;
            if t <= t_end {
                visit(t);
            }
        }
    }
    ex
}

/// What one scenario × form run gave, and which requirements it broke.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ScenarioOutcome {
    /// Scenario name.
    pub scenario: String,
    /// Tension form.
    pub tension: TensionForm,
    /// Thrust of the run (N).
    pub thrust_n: f64,
    /// Every requirement met.
    pub ok: bool,
    /// The bodies docked.
    pub docked: bool,
    /// Docking time (s).
    pub docking_time_s: Option<f64>,
    /// Relative speed at docking (m/s).
    pub docking_speed_mps: Option<f64>,
    /// Largest tension (N), at step ends and events.
    pub peak_tension_n: f64,
    /// When (s).
    pub peak_tension_time_s: f64,
    /// Smallest tension (N).
    pub min_tension_n: f64,
    /// When (s).
    pub min_tension_time_s: f64,
    /// Slack intervals [start, end] (s).
    pub slack_intervals: Vec<[f64; 2]>,
    /// The least tension from `settle_time_s` until docking (N): over the trajectory samples
    /// (every [`OUTPUT_STEP_S`] and at events) in that window, and 0 in any slack interval
    /// in it; `null` without a settling time.
    #[serde(default)]
    pub settled_min_tension_n: Option<f64>,
    /// When (s).
    #[serde(default)]
    pub settled_min_tension_time_s: Option<f64>,
    /// Work of the tension on the bodies, −∫ T ḋ dt, up to the end of the run (J); 0 in a
    /// result written before it was recorded.
    #[serde(default)]
    pub tether_work_j: f64,
    /// Number of collisions (the run continues through them to docking).
    pub collisions: usize,
    /// First collision (s).
    pub first_collision_s: Option<f64>,
    /// Smallest (x1 − x2)/L over the trajectory samples (every [`OUTPUT_STEP_S`]) and the
    /// events before docking: ≥ 1 while taut, near 0 before a collision, negative after one
    /// (the bodies pass through each other). A smooth margin for the design search.
    pub min_stretch: f64,
    /// Largest reel speed and acceleration of the commanded length up to the end of the run.
    pub reel: ReelExtrema,
    /// Why the run ended.
    pub end_reason: EndReason,
    /// When (s).
    pub end_time_s: f64,
    /// Integration steps taken.
    pub steps: u64,
    /// Broken requirements, in time order.
    pub violations: Vec<Violation>,
}

impl ScenarioOutcome {
    /// The earliest violation, if any.
    pub fn first_violation(&self) -> Option<&Violation> {
        self.violations.first()
    }

    /// Slack time after `t0` (s).
    pub fn slack_after(&self, t0: f64) -> f64 {
        self.slack_intervals
            .iter()
            .map(|[a, b]| (b - a.max(t0)).max(0.0))
            .sum()
    }
}

/// The earliest violation over `outcomes` (ties: the first in input order), with its outcome.
pub fn first_violation(outcomes: &[ScenarioOutcome]) -> Option<(&ScenarioOutcome, &Violation)> {
    let mut best: Option<(&ScenarioOutcome, &Violation)> = None;
    for o in outcomes {
        if let Some(v) = o.first_violation() {
            if best.is_none_or(|(_, b)| v.time_s < b.time_s) {
                best = Some((o, v));
            }
        }
    }
    best
}

/// Checks one run against the requirements (`tk`: the manoeuvre's duration t_k, the centre of
/// the docking window).
#[allow(clippy::too_many_arguments)]
pub(super) fn outcome(
    sc: &Scenario,
    tk: f64,
    thrust: f64,
    form: TensionForm,
    law: &LengthLaw,
    run: &tether_sim::SimResult,
    s: &ElasticSettings,
) -> ScenarioOutcome {
    let sm = &run.summary;
    let dock_t = sm.docking.map(|d| d.time_s);
    let horizon = dock_t.unwrap_or(sm.end_time_s);
    let min_stretch = min_stretch(run, horizon);
    let reel = reel_extrema(law, horizon);
    let settled = s
        .settle_time_s
        .and_then(|t0| settled_min_tension(run, t0, horizon));
    // Each requirement's violation, in this order (the sort below is stable).
    let mut v: Vec<Violation> = [
        collision(run, horizon),
        docking_window(sm, s, tk),
        docking(sm, s),
        peak_tension(sm, s),
        taut(sm, s, horizon),
        min_tension(settled, s),
        reel_speed(&reel, s),
        reel_accel(&reel, s),
    ]
    .into_iter()
    .flatten()
    .collect();
    v.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    ScenarioOutcome {
        scenario: sc.name.clone(),
        tension: form,
        thrust_n: thrust,
        ok: v.is_empty(),
        docked: sm.docking.is_some(),
        docking_time_s: dock_t,
        docking_speed_mps: sm.docking.map(|d| d.relative_speed_mps),
        peak_tension_n: sm.peak_tension_n,
        peak_tension_time_s: sm.peak_tension_time_s,
        min_tension_n: sm.min_tension_n,
        min_tension_time_s: sm.min_tension_time_s,
        slack_intervals: sm.slack_intervals.clone(),
        settled_min_tension_n: settled.map(|(t, _)| t),
        settled_min_tension_time_s: settled.map(|(_, at)| at),
        tether_work_j: sm.tether_work_j,
        collisions: sm.collisions,
        first_collision_s: sm.first_collision_s,
        min_stretch: if min_stretch.is_finite() {
            min_stretch
        } else {
            1.0
        },
        reel,
        end_reason: sm.end_reason,
        end_time_s: sm.end_time_s,
        steps: sm.steps,
        violations: v,
    }
}

/// The least stretch (x1 − x2)/L up to `horizon`, over the trajectory and the events before
/// docking; infinite if there is none with L > 0.
fn min_stretch(run: &tether_sim::SimResult, horizon: f64) -> f64 {
    let mut min_stretch = f64::INFINITY;
    for p in &run.trajectory {
        if p.time_s <= horizon && p.length_m > 0.0 {
            min_stretch = min_stretch.min((p.tug_position_m - p.debris_position_m) / p.length_m);
        }
    }
    for e in &run.events {
        if e.time_s <= horizon && e.length_m > 0.0 && e.kind != EventKind::Docking {
            min_stretch = min_stretch.min(e.separation_m / e.length_m);
        }
    }
    min_stretch
}

/// The first collision up to `horizon` (condition (15)).
fn collision(run: &tether_sim::SimResult, horizon: f64) -> Option<Violation> {
    let sm = &run.summary;
    let e = run
        .events
        .iter()
        .find(|e| e.kind == EventKind::Collision && e.time_s <= horizon)?;
    Some(Violation {
        requirement: Requirement::NoCollision,
        time_s: e.time_s,
        value: e.relative_speed_mps,
        limit: 0.0,
        message: format!(
            "collides at {:.3} s at {:.3} m/s ({} collision{} before {})",
            e.time_s,
            e.relative_speed_mps,
            sm.collisions,
            if sm.collisions == 1 { "" } else { "s" },
            if sm.docking.is_some() {
                "docking"
            } else {
                "the end of the run"
            }
        ),
    })
}

/// Docking further than `docking_window_s` from t_k.
fn docking_window(sm: &Summary, s: &ElasticSettings, tk: f64) -> Option<Violation> {
    let (d, w) = (sm.docking?, s.docking_window_s?);
    let off = (d.time_s - tk).abs();
    (off > w).then(|| Violation {
        requirement: Requirement::DockingWindow,
        time_s: d.time_s,
        value: off,
        limit: w,
        message: format!(
            "docks at {:.3} s, {off:.3} s from t_k = {} s (window ± {} s)",
            d.time_s,
            tether_sim::number(tk),
            tether_sim::number(w)
        ),
    })
}

/// No docking at all, or docking faster than `max_docking_speed_mps`.
fn docking(sm: &Summary, s: &ElasticSettings) -> Option<Violation> {
    match sm.docking {
        None => Some(Violation {
            requirement: Requirement::Docking,
            time_s: sm.end_time_s,
            value: sm.final_state.tug_position_m - sm.final_state.debris_position_m,
            limit: s.docking_radius_m,
            message: format!(
                "does not dock: the run ends at {:.3} s ({:?}) with separation {:.4} m",
                sm.end_time_s,
                sm.end_reason,
                sm.final_state.tug_position_m - sm.final_state.debris_position_m
            ),
        }),
        Some(d) => {
            let lim = s.max_docking_speed_mps?;
            (d.relative_speed_mps > lim).then(|| Violation {
                requirement: Requirement::DockingSpeed,
                time_s: d.time_s,
                value: d.relative_speed_mps,
                limit: lim,
                message: format!(
                    "docks at {:.3} s at {:.4} m/s, above the limit {} m/s",
                    d.time_s,
                    d.relative_speed_mps,
                    tether_sim::number(lim)
                ),
            })
        }
    }
}

/// A peak tension above `max_peak_tension_n`.
fn peak_tension(sm: &Summary, s: &ElasticSettings) -> Option<Violation> {
    let lim = s.max_peak_tension_n?;
    (sm.peak_tension_n > lim).then(|| Violation {
        requirement: Requirement::PeakTension,
        time_s: sm.peak_tension_time_s,
        value: sm.peak_tension_n,
        limit: lim,
        message: format!(
            "tension {:.3} N at {:.3} s exceeds the limit {} N",
            sm.peak_tension_n,
            sm.peak_tension_time_s,
            tether_sim::number(lim)
        ),
    })
}

/// Slack after `settle_time_s` (up to `horizon`), with the total slack time after it: any
/// slack without `max_slack_time_s`, a total above it with one.
fn taut(sm: &Summary, s: &ElasticSettings, horizon: f64) -> Option<Violation> {
    let t0 = s.settle_time_s?;
    let after: Vec<[f64; 2]> = sm
        .slack_intervals
        .iter()
        .filter(|[a, b]| *b > t0 && *a < horizon)
        .copied()
        .collect();
    let first = after.first()?;
    let total: f64 = after
        .iter()
        .map(|[a, b]| (b.min(horizon) - a.max(t0)).max(0.0))
        .sum();
    if s.max_slack_time_s.is_some_and(|lim| total <= lim) {
        return None;
    }
    let allowance = match s.max_slack_time_s {
        Some(lim) => format!(", more than the {} s allowed", tether_sim::number(lim)),
        None => String::new(),
    };
    let start = first[0].max(t0);
    Some(Violation {
        requirement: Requirement::Taut,
        time_s: start,
        value: total,
        limit: s.max_slack_time_s.unwrap_or(0.0),
        message: format!(
            "slack at {start:.3} s, after the settling time {} s ({total:.3} s slack in \
             all{allowance})",
            tether_sim::number(t0)
        ),
    })
}

/// The least tension in [`t0`, `horizon`] and when: the trajectory samples in it, and 0 at
/// the start (within it) of any slack interval that overlaps it; `None` if it holds neither.
fn settled_min_tension(run: &tether_sim::SimResult, t0: f64, horizon: f64) -> Option<(f64, f64)> {
    let window = |t: f64| t >= t0 && t <= horizon;
    let samples = run
        .trajectory
        .iter()
        .filter(|p| window(p.time_s))
        .map(|p| (p.tension_n, p.time_s));
    let slack = run
        .summary
        .slack_intervals
        .iter()
        .filter(|[a, b]| *b > t0 && *a < horizon)
        .map(|[a, _]| (0.0, a.max(t0)));
    samples
        .chain(slack)
        .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)))
}

/// A tension below `min_tension_n` after `settle_time_s` (`settled`: the least one and when).
fn min_tension(settled: Option<(f64, f64)>, s: &ElasticSettings) -> Option<Violation> {
    let (lim, t0) = (s.min_tension_n?, s.settle_time_s?);
    let (t, at) = settled?;
    (t < lim).then(|| Violation {
        requirement: Requirement::MinTension,
        time_s: at,
        value: t,
        limit: lim,
        message: format!(
            "tension {t:.3} N at {at:.3} s, below the least {} N after the settling time {} s",
            tether_sim::number(lim),
            tether_sim::number(t0)
        ),
    })
}

/// A commanded |L̇| above `max_reel_speed_mps` (with [`REEL_LIMIT_REL_TOL`]).
fn reel_speed(reel: &ReelExtrema, s: &ElasticSettings) -> Option<Violation> {
    let lim = s.max_reel_speed_mps?;
    (reel.max_speed_mps > lim * (1.0 + REEL_LIMIT_REL_TOL)).then(|| Violation {
        requirement: Requirement::ReelSpeed,
        time_s: reel.max_speed_time_s,
        value: reel.max_speed_mps,
        limit: lim,
        message: format!(
            "commands |dL/dt| = {:.4} m/s at {:.3} s, above the limit {} m/s",
            reel.max_speed_mps,
            reel.max_speed_time_s,
            tether_sim::number(lim)
        ),
    })
}

/// A commanded |L̈| above `max_reel_accel_mps2` (with [`REEL_LIMIT_REL_TOL`]).
fn reel_accel(reel: &ReelExtrema, s: &ElasticSettings) -> Option<Violation> {
    let lim = s.max_reel_accel_mps2?;
    (reel.max_accel_mps2 > lim * (1.0 + REEL_LIMIT_REL_TOL)).then(|| Violation {
        requirement: Requirement::ReelAccel,
        time_s: reel.max_accel_time_s,
        value: reel.max_accel_mps2,
        limit: lim,
        message: format!(
            "commands |d²L/dt²| = {:.4} m/s² at {:.3} s, above the limit {} m/s²",
            reel.max_accel_mps2,
            reel.max_accel_time_s,
            tether_sim::number(lim)
        ),
    })
}
