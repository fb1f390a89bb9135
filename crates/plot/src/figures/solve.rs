//! The `solve` figure: the rigid law's curves with its certified extrema, or one panel per
//! capture scenario for a viscoelastic solve.

use tether_api::{Config, Optimise, RigidSolve, ScenarioRuns, SolveResponse};

use crate::engine::{render_svg, Figure, HLine, LineStyle, Marker, Panel, Series};
use crate::error::PlotError;

/// The rigid `solve` figure: L, L̇ and T of the optimal law against t (rigid tether,
/// eq. (10)) from the curves the response carries, with T_min, the certified peak and minimum
/// and the physical lower bound marked. `None` when the response holds no law.
pub fn solution(r: &RigidSolve) -> Option<Figure> {
    let sol = &r.solution;
    let (Some(spec), Some(thrust), Some(c)) = (&sol.law, sol.thrust_n, &r.curve) else {
        return None;
    };
    let curve = |label: &str, ys: &[f64]| {
        Series::new(
            label,
            c.time_s.iter().copied().zip(ys.iter().copied()).collect(),
            LineStyle::Solid,
        )
    };
    let length = Panel {
        title: format!("Optimal length law L(t), {} family", spec.family_name()),
        x_label: "t, s".into(),
        y_label: "length L, m".into(),
        series: vec![curve("L", &c.length_m)],
        ..Panel::default()
    };
    let rate = Panel {
        title: "Reel rate dL/dt".into(),
        x_label: "t, s".into(),
        y_label: "reel rate dL/dt, m/s".into(),
        series: vec![curve("dL/dt", &c.reel_rate_mps)],
        hlines: r
            .optimise
            .max_reel_speed_mps
            .map(|v| HLine {
                label: format!("-v_max = -{v} m/s"),
                y: -v,
            })
            .into_iter()
            .collect(),
        ..Panel::default()
    };
    let mut hlines = vec![HLine {
        label: format!("T_min = {} N", r.optimise.min_tension_n),
        y: r.optimise.min_tension_n,
    }];
    if let Some(b) = sol.lower_bound_peak_tension_n {
        hlines.push(HLine {
            label: format!("physical lower bound on the peak: {b:.2} N"),
            y: b,
        });
    }
    let mut markers = Vec::new();
    if let (Some(pk), Some(t)) = (sol.peak_tension_n, sol.peak_tension_time_s) {
        markers.push(Marker {
            label: format!("peak {pk:.2} N at {t:.2} s"),
            x: t,
            y: pk,
            color: 2,
            in_legend: false,
        });
    }
    if let (Some(m), Some(t)) = (sol.min_tension_n, sol.min_tension_time_s) {
        markers.push(Marker {
            label: format!("min {m:.2} N at {t:.2} s"),
            x: t,
            y: m,
            color: 1,
            in_legend: false,
        });
    }
    let tension = Panel {
        title: format!("Tension T(t), rigid tether (eq. 10), F = {thrust:.3} N"),
        x_label: "t, s".into(),
        y_label: "tension T, N".into(),
        series: vec![curve("T", &c.tension_n)],
        hlines,
        markers,
        ..Panel::default()
    };
    Some(
        Figure::new("tether-opt solve")
            .panel(length)
            .panel(rate)
            .panel(tension),
    )
}

/// A titled figure with one empty panel, for a solve with no law to draw.
fn no_law(r: &SolveResponse) -> Figure {
    Figure::new(format!(
        "tether-opt solve: no law ({})",
        r.message().unwrap_or("no reason given")
    ))
    // One empty panel: a figure needs one to be drawn, and the title says why it is empty.
    .panel(Panel {
        title: "no law to draw".into(),
        ..Panel::default()
    })
}

/// The scenario runs a viscoelastic response carries (`None` for a rigid one, and for a
/// viscoelastic one that was read back from its JSON, which does not hold them).
fn carried_runs(r: &SolveResponse) -> Option<&[ScenarioRuns]> {
    match r {
        SolveResponse::Threshold(t) => t.runs.as_deref(),
        SolveResponse::Design(d) => d.runs.as_deref(),
        SolveResponse::RobustThreshold(t) => t.runs.as_deref(),
        SolveResponse::RobustDesign(d) => d.runs.as_deref(),
        SolveResponse::FeedbackDesign(d) => d.runs.as_deref(),
        SolveResponse::RobustFeedbackDesign(d) => d.runs.as_deref(),
        _ => None,
    }
}

/// The figure of a solve of `cfg`: L, L̇ and T (rigid) or one panel per scenario
/// (viscoelastic); a titled empty figure when there is no law to draw.
///
/// A viscoelastic figure draws the scenario runs the response carries, so a response fresh
/// from [`tether_api::solve`] is not simulated again. Only a response read back without them
/// (from a result document, or from Python's result dict) has its law re-run, through
/// [`tether_api::scenario_runs`] with `cfg`'s settings — the same runs the solve would carry.
pub fn solve(cfg: &Config, r: &SolveResponse) -> Result<Figure, PlotError> {
    match (r, r.law_and_thrust()) {
        (_, None) => Ok(no_law(r)),
        (SolveResponse::Rigid(rs), Some(_)) => Ok(solution(rs).unwrap_or_else(|| no_law(r))),
        (_, Some((law, f))) => {
            let what = match r {
                SolveResponse::Threshold(_) | SolveResponse::RobustThreshold(_) => "min_thrust",
                _ => "peak_tension",
            };
            let title = format!("tether-opt solve: {what} at F = {f:.2} N");
            if let Some(runs) = carried_runs(r) {
                return Ok(super::scenarios(&title, runs));
            }
            let Some(Optimise::Viscoelastic(s)) = &cfg.optimise else {
                return Ok(no_law(r));
            };
            let runs = tether_api::scenario_runs(&cfg.system, law, f, s)?;
            Ok(super::scenarios(&title, &runs))
        }
    }
}

/// The `solve` figure of `cfg` and its response as SVG text: what `tether-opt solve --plot`
/// writes and the service's `?plot=svg` answers.
pub fn solve_svg(cfg: &Config, r: &SolveResponse) -> Result<String, PlotError> {
    render_svg(&solve(cfg, r)?)
}
