//! The figures each command draws, built from results as [`plot::Figure`]s.

use crate::plot::{Figure, HLine, LineStyle, Marker, Panel, Series, Span, VLine};
use tether_optim::{Problem, Solution};
use tether_sim::{EventKind, Model, Rigid, Sample, SeriesLaw, SimResult, TensionForm};

const STYLES: [LineStyle; 3] = [LineStyle::Solid, LineStyle::Dotted, LineStyle::Dashed];

/// A config path's file stem (`configs/fig4d.json` → `fig4d`), for legends.
pub fn stem(path: &str) -> String {
    std::path::Path::new(path)
        .file_stem()
        .map_or_else(|| path.to_string(), |s| s.to_string_lossy().into_owned())
}

/// One simulation run to draw: its name and result, with the inputs the result does not carry.
#[derive(Debug, Clone, Copy)]
pub struct Run<'a> {
    /// The config path (or any name); its file stem labels the run in overlays.
    pub name: &'a str,
    /// What the run produced.
    pub result: &'a SimResult,
    /// Thrust F of the run (N).
    pub thrust_n: f64,
    /// Initial tug position x1(0) of the run (m).
    pub initial_tug_position_m: f64,
}

/// A number with at most `decimals` decimals, trailing zeros dropped (`150`, `1.3`, `0.05`).
fn num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A tension value for a label: whole newtons from 100 N up, else two decimals.
fn newtons(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0} N")
    } else {
        format!("{v:.2} N")
    }
}

/// `f(sample)` at time `t`, linearly interpolated in the trajectory (clamped to its ends).
fn at_time(traj: &[Sample], t: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    let i = traj.partition_point(|s| s.time_s < t);
    match (i.checked_sub(1).and_then(|j| traj.get(j)), traj.get(i)) {
        (Some(a), Some(b)) if b.time_s > a.time_s => {
            let w = (t - a.time_s) / (b.time_s - a.time_s);
            f(a) + w * (f(b) - f(a))
        }
        (_, Some(b)) => f(b),
        (Some(a), None) => f(a),
        (None, None) => f64::NAN,
    }
}

/// Times in seconds as a list for a legend note: `13.2, 27.5 s`.
fn time_list(ts: &[f64]) -> String {
    let list: Vec<String> = ts.iter().map(|t| format!("{t:.1}")).collect();
    // A no-break space keeps the unit with the last time when the legend wraps.
    format!("{}\u{a0}s", list.join(", "))
}

/// The figure that fits a set of simulation runs (one per config, overlaid): with the rigid
/// model, L and T against t (the paper's Figs. 2–3, tension by eq. (10)); with the viscoelastic
/// model, x1 and x2 against t (Figs. 4–5, eqs. (24)–(26)) with the tension below.
///
/// The title carries F and x1(0) (per run in a legend note when the runs differ). Each run has
/// its own colour. On the tension panel the peak and the minimum tension of each run are marked
/// with their values and times, taken from the run's summary (located extrema, not the output
/// samples), and its slack intervals are shaded. Collisions are thin grey vertical lines with a
/// ring where the bodies meet, their times listed in the legend; docking is a ring, labelled
/// (in the legend when more than two runs are overlaid).
pub fn simulation(runs: &[Run<'_>]) -> Figure {
    let many = runs.len() > 1;
    let names: Vec<String> = runs.iter().map(|r| stem(r.name)).collect();
    let rigid = runs.iter().all(|r| r.result.summary.model == Model::Rigid);
    let tag = |i: usize, what: &str| {
        if many {
            format!("{what} ({})", names[i])
        } else {
            what.to_string()
        }
    };
    // Single run: the paper's black x1 and red x2; overlays: one colour per run.
    let run_color = |i: usize| if many { i } else { 0 };
    let other_color = |i: usize| if many { i } else { 2 };
    let t_style = |i: usize| STYLES[i % STYLES.len()];

    let series = |i: usize, f: &dyn Fn(&Sample) -> f64, what: &str, style: LineStyle| {
        let r = runs[i].result;
        Series::new(
            tag(i, what),
            r.trajectory.iter().map(|s| (s.time_s, f(s))).collect(),
            style,
        )
    };

    // ---- events: collisions, docking, slack, extrema ----
    let mut vlines = Vec::new();
    let mut top_markers = Vec::new();
    let mut spans = Vec::new();
    let mut extrema = Vec::new();
    let top_value = |s: &Sample| {
        if rigid {
            s.length_m
        } else {
            s.tug_position_m
        }
    };
    for (i, run) in runs.iter().enumerate() {
        let r = run.result;
        let collisions: Vec<f64> = r
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Collision)
            .map(|e| e.time_s)
            .collect();
        // The rings of a run's collisions share one legend entry listing their times.
        let what = if collisions.len() == 1 {
            "collision at"
        } else {
            "collisions at"
        };
        let listed = tag(i, &format!("{what} {}", time_list(&collisions)));
        for (j, &t) in collisions.iter().enumerate() {
            vlines.push(VLine {
                label: String::new(),
                x: t,
            });
            top_markers.push(Marker {
                label: if j == 0 {
                    listed.clone()
                } else {
                    String::new()
                },
                x: t,
                y: at_time(&r.trajectory, t, top_value),
                color: run_color(i),
                in_legend: true,
            });
        }
        if let Some(d) = &r.summary.docking {
            let docked = tag(
                i,
                &format!(
                    "docked {:.2} s, {} m/s",
                    d.time_s,
                    num(d.relative_speed_mps, 3)
                ),
            );
            top_markers.push(Marker {
                label: docked,
                x: d.time_s,
                y: at_time(&r.trajectory, d.time_s, top_value),
                color: run_color(i),
                // More than two runs dock close together: list them rather than crowd the corner.
                in_legend: runs.len() > 2,
            });
        }
        for iv in &r.summary.slack_intervals {
            spans.push(Span {
                label: tag(i, if rigid { "T < 0 needed" } else { "slack" }),
                start: iv[0],
                end: iv[1],
                color: if many { i } else { 5 },
            });
        }
        let s = &r.summary;
        extrema.push(Marker {
            label: tag(
                i,
                &format!(
                    "peak {} at {:.2} s",
                    newtons(s.peak_tension_n),
                    s.peak_tension_time_s
                ),
            ),
            x: s.peak_tension_time_s,
            y: s.peak_tension_n,
            color: run_color(i),
            in_legend: false,
        });
        extrema.push(Marker {
            label: tag(
                i,
                &format!(
                    "min {} at {:.2} s",
                    newtons(s.min_tension_n),
                    s.min_tension_time_s
                ),
            ),
            x: s.min_tension_time_s,
            y: s.min_tension_n,
            color: run_color(i),
            in_legend: false,
        });
    }

    // ---- title: F and x1(0), common or per run ----
    let model = if rigid {
        "rigid tether"
    } else {
        "viscoelastic tether"
    };
    let same = |f: &dyn Fn(&Run<'_>) -> f64| runs.windows(2).all(|w| f(&w[0]) == f(&w[1]));
    let mut title = format!("tether-opt simulate: {model}");
    let mut params = Vec::new();
    if let Some(first) = runs.first() {
        if same(&|r| r.thrust_n) {
            title.push_str(&format!(", F = {} N", num(first.thrust_n, 3)));
        } else {
            params.push("F");
        }
        if same(&|r| r.initial_tug_position_m) {
            title.push_str(&format!(
                ", x1(0) = {} m",
                num(first.initial_tug_position_m, 3)
            ));
        } else {
            params.push("x1(0)");
        }
    }
    let mut run_notes: Vec<String> = Vec::new();
    if !params.is_empty() {
        for (i, r) in runs.iter().enumerate() {
            let mut parts = Vec::new();
            if params.contains(&"F") {
                parts.push(format!("F = {} N", num(r.thrust_n, 3)));
            }
            if params.contains(&"x1(0)") {
                parts.push(format!("x1(0) = {} m", num(r.initial_tug_position_m, 3)));
            }
            run_notes.push(format!("{}: {}", names[i], parts.join(", ")));
        }
    }

    let tension = Panel {
        title: if rigid {
            "Tension force T(t), rigid tether (eq. 10)".into()
        } else {
            "Tether tension T(t)".into()
        },
        x_label: "t, s".into(),
        y_label: "tension T, N".into(),
        series: (0..runs.len())
            .map(|i| series(i, &|s| s.tension_n, "T", t_style(i)).with_color(run_color(i)))
            .collect(),
        hlines: vec![HLine {
            label: "T = 0".into(),
            y: 0.0,
        }],
        vlines: vlines.clone(),
        spans,
        markers: extrema,
        notes: Vec::new(),
    };
    let top = if rigid {
        Panel {
            title: "Tether length control law L(t)".into(),
            x_label: "t, s".into(),
            y_label: "length L, m".into(),
            series: (0..runs.len())
                .map(|i| series(i, &|s| s.length_m, "L", t_style(i)).with_color(run_color(i)))
                .collect(),
            vlines,
            markers: top_markers,
            notes: run_notes,
            ..Panel::default()
        }
    } else {
        let mut pos: Vec<Series> = (0..runs.len())
            .map(|i| {
                series(i, &|s| s.tug_position_m, "x1 (tug)", LineStyle::Solid)
                    .with_color(run_color(i))
            })
            .collect();
        pos.extend((0..runs.len()).map(|i| {
            series(
                i,
                &|s| s.debris_position_m,
                "x2 (debris)",
                LineStyle::Dashed,
            )
            .with_color(other_color(i))
        }));
        Panel {
            title: "Coordinates x1 (tug) and x2 (debris)".into(),
            x_label: "t, s".into(),
            y_label: "position x1, x2, m".into(),
            series: pos,
            vlines,
            markers: top_markers,
            notes: run_notes,
            ..Panel::default()
        }
    };
    Figure::new(title).panel(top).panel(tension)
}

/// One capture scenario to draw: its name, x1(0) and a run per tension form.
#[derive(Debug, Clone)]
pub struct ScenarioRuns<'a> {
    /// The scenario's name.
    pub name: String,
    /// Its initial tug position x1(0) (m).
    pub initial_tug_position_m: f64,
    /// `(tension form, result)` per form, the first one drawn solid with the commanded L.
    pub runs: Vec<(TensionForm, &'a SimResult)>,
}

/// The capture-scenario figure of a viscoelastic `solve`/`verify`: one panel per scenario,
/// the separation x1 − x2 of every form, the commanded length L of the first, the contact
/// line x1 − x2 = 0, and collisions as rings on the separation curve with their times in the
/// legend.
// Not called yet: `solve`/`verify` draw their scenario figure themselves for now.
pub fn scenarios(title: &str, panels: &[ScenarioRuns<'_>]) -> Figure {
    let mut fig = Figure::new(title);
    fig.columns = 2;
    fig.panel_width = 560;
    fig.panel_height = 300;
    for sc in panels {
        let mut panel = Panel {
            title: format!(
                "scenario {}: x1(0) = {} m",
                sc.name,
                num(sc.initial_tug_position_m, 3)
            ),
            x_label: "t, s".into(),
            y_label: "separation x1 − x2 and L, m".into(),
            hlines: vec![HLine {
                label: "contact (x1 = x2)".into(),
                y: 0.0,
            }],
            ..Panel::default()
        };
        let sep = |s: &Sample| s.tug_position_m - s.debris_position_m;
        for (k, (form, r)) in sc.runs.iter().enumerate() {
            panel.series.push(
                Series::new(
                    format!("x1 − x2 ({})", form.name()),
                    r.trajectory.iter().map(|s| (s.time_s, sep(s))).collect(),
                    if k == 0 {
                        LineStyle::Solid
                    } else {
                        LineStyle::Dotted
                    },
                )
                .with_color(k),
            );
            if k == 0 {
                panel.series.push(
                    Series::new(
                        "L (commanded)",
                        r.trajectory
                            .iter()
                            .map(|s| (s.time_s, s.length_m))
                            .collect(),
                        LineStyle::Dashed,
                    )
                    .with_color(2),
                );
            }
            let collisions: Vec<f64> = r
                .events
                .iter()
                .filter(|e| e.kind == EventKind::Collision)
                .map(|e| e.time_s)
                .collect();
            let listed = format!("collisions at {} ({})", time_list(&collisions), form.name());
            for (j, &t) in collisions.iter().enumerate() {
                panel.vlines.push(VLine {
                    label: String::new(),
                    x: t,
                });
                panel.markers.push(Marker {
                    label: if j == 0 {
                        listed.clone()
                    } else {
                        String::new()
                    },
                    x: t,
                    y: at_time(&r.trajectory, t, sep),
                    color: k,
                    in_legend: true,
                });
            }
        }
        fig = fig.panel(panel);
    }
    fig
}

/// Points of the `solve` figure's curves.
const SOLUTION_POINTS: usize = 801;

/// The `solve` figure: L, L̇ and T of the optimal law against t (rigid tether, eq. (10)), with
/// T_min, the certified peak and the physical lower bound marked. A solution without a law
/// (infeasible) gives a figure with the reason as its title and no panels.
pub fn solution(problem: &Problem, sol: &Solution) -> Result<Figure, tether_sim::SimError> {
    let (Some(spec), Some(thrust)) = (&sol.law, sol.thrust_n) else {
        let why = sol.message.clone().unwrap_or_default();
        return Ok(Figure::new(format!("tether-opt solve: no law ({why})")));
    };
    let p = problem.system.with_thrust(thrust);
    let law = SeriesLaw::new(spec, p.initial_length_m, p.duration_s)?;
    let rigid = Rigid::new(&p, &law)?;
    let tk = p.duration_s;
    let ts: Vec<f64> = (0..SOLUTION_POINTS)
        .map(|i| tk * i as f64 / (SOLUTION_POINTS - 1) as f64)
        .collect();
    let curve = |label: &str, f: &dyn Fn(f64) -> f64| {
        Series::new(
            label,
            ts.iter().map(|&t| (t, f(t))).collect(),
            LineStyle::Solid,
        )
    };
    let length = Panel {
        title: format!("Optimal length law L(t), {} family", spec.family_name()),
        x_label: "t, s".into(),
        y_label: "length L, m".into(),
        series: vec![curve("L", &|t| law.eval(t).l)],
        ..Panel::default()
    };
    let mut rate_lines = Vec::new();
    if let Some(v) = problem.settings.max_reel_speed_mps {
        rate_lines.push(HLine {
            label: format!("-v_max = -{v} m/s"),
            y: -v,
        });
    }
    let rate = Panel {
        title: "Reel rate dL/dt".into(),
        x_label: "t, s".into(),
        y_label: "reel rate dL/dt, m/s".into(),
        series: vec![curve("dL/dt", &|t| law.eval(t).ldot)],
        hlines: rate_lines,
        ..Panel::default()
    };
    let mut hlines = vec![HLine {
        label: format!("T_min = {} N", problem.settings.min_tension_n),
        y: problem.settings.min_tension_n,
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
        series: vec![curve("T", &|t| rigid.tension(t))],
        hlines,
        markers,
        ..Panel::default()
    };
    Ok(Figure::new("tether-opt solve")
        .panel(length)
        .panel(rate)
        .panel(tension))
}

/// The `pareto` figure: certified peak tension against work W = (m2/m)·L0·F, with the physical
/// lower bound at each thrust.
pub fn pareto(front: &[Solution]) -> Figure {
    let ok: Vec<&Solution> = front
        .iter()
        .filter(|s| s.status == tether_optim::Status::Optimal)
        .collect();
    let pts = |f: &dyn Fn(&Solution) -> Option<f64>| -> Vec<(f64, f64)> {
        ok.iter().filter_map(|s| Some((s.work_j?, f(s)?))).collect()
    };
    let panel = Panel {
        title: "Pareto front: peak tension against work (thrust)".into(),
        x_label: "work W, J".into(),
        y_label: "peak tension T, N".into(),
        series: vec![
            Series::new(
                "certified optimum",
                pts(&|s| s.peak_tension_n),
                LineStyle::Markers,
            ),
            Series::new(
                "physical lower bound on the peak",
                pts(&|s| s.lower_bound_peak_tension_n),
                LineStyle::Dashed,
            )
            .with_color(2),
        ],
        ..Panel::default()
    };
    Figure::new("tether-opt pareto").panel(panel)
}

/// Most samples a dispersion scatter draws (the first ones by index: an unbiased subsample,
/// since every sample's draws are independent).
pub const MAX_SCATTER_POINTS: usize = 5000;

/// A step-line histogram of `values` in `bins` bins: (x, count) corners.
fn histogram(values: &[f64], bins: usize) -> Vec<(f64, f64)> {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let width = if hi > lo {
        (hi - lo) / bins as f64
    } else {
        1.0
    };
    let mut counts = vec![0u64; bins];
    for v in values {
        let k = (((v - lo) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let mut pts = vec![(lo, 0.0)];
    for (k, c) in counts.iter().enumerate() {
        let x0 = lo + width * k as f64;
        pts.push((x0, *c as f64));
        pts.push((x0 + width, *c as f64));
    }
    pts.push((lo + width * bins as f64, 0.0));
    pts
}

/// A 40-bin histogram panel of `values`, with a labelled limit line.
fn histogram_panel(
    title: String,
    x_label: &str,
    values: &[f64],
    limit: Option<(String, f64)>,
) -> Panel {
    Panel {
        title,
        x_label: x_label.into(),
        y_label: "samples".into(),
        series: vec![Series::new(
            "samples per bin",
            histogram(values, 40),
            LineStyle::Solid,
        )],
        vlines: limit
            .map(|(label, x)| VLine { label, x })
            .into_iter()
            .collect(),
        ..Panel::default()
    }
}

/// The figure of a dispersion: histograms of peak tension and docking speed with their limits
/// marked, and a scatter of the two parameters that drive failures most, by outcome.
pub fn dispersion(
    run: &tether_optim::ShardResult,
    summary: &tether_optim::DispersionSummary,
) -> Figure {
    let req = &run.settings.requirements;
    let peaks: Vec<f64> = run
        .samples
        .iter()
        .filter_map(|r| r.peak_tension_n)
        .collect();
    let speeds: Vec<f64> = run
        .samples
        .iter()
        .filter_map(|r| r.docking_speed_mps)
        .collect();
    let peak = histogram_panel(
        format!("peak tension over {} samples", peaks.len()),
        "peak tension T, N",
        &peaks,
        req.max_peak_tension_n.map(|l| (format!("limit {l} N"), l)),
    );
    let speed = histogram_panel(
        format!("docking speed over {} docked samples", speeds.len()),
        "docking speed, m/s",
        &speeds,
        req.max_docking_speed_mps
            .map(|l| (format!("limit {l} m/s"), l)),
    );
    let mut fig = Figure::new(format!(
        "tether-opt dispersion: {} samples, P(any failure) = {:.4}",
        summary.samples,
        summary
            .mode(tether_optim::dispersion::Mode::Any)
            .probability
    ))
    .panel(peak)
    .panel(speed);
    let drivers = &summary.drivers;
    if let Some(x) = drivers.first() {
        let y = drivers.get(1).unwrap_or(x);
        if let Ok(points) = tether_optim::scatter(run, x, y) {
            let shown = &points[..points.len().min(MAX_SCATTER_POINTS)];
            let part = |failed: bool| -> Vec<(f64, f64)> {
                shown
                    .iter()
                    .filter(|p| p.failed == failed)
                    .map(|p| (p.x, p.y))
                    .collect()
            };
            fig = fig.panel(Panel {
                title: format!(
                    "the two parameters that drive failures most ({} of {} samples)",
                    shown.len(),
                    points.len()
                ),
                x_label: x.clone(),
                y_label: y.clone(),
                series: vec![
                    Series::new("passed", part(false), LineStyle::Markers).with_color(1),
                    Series::new("failed", part(true), LineStyle::Markers).with_color(2),
                ],
                ..Panel::default()
            });
        }
    }
    fig
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::plot::{render_svg, SCALE};
    use tether_sim::{
        InitialState, Integrator, LawSpec, LengthLaw, SimSettings, StopAt, SystemParams,
    };

    /// Fig. 5's case (F = 150 N, x1(0) = 26 m, law (8), RK4) or Fig. 4d's (F = 100 N, ε0 = 1.3).
    fn run(thrust: f64, stretched: bool, form: TensionForm) -> SimResult {
        let p = SystemParams::table1().with_thrust(thrust);
        let law =
            LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s).unwrap();
        let init = if stretched {
            InitialState::stretched(p.initial_length_m, 1.3)
        } else {
            InitialState {
                tug_position_m: 26.0,
                debris_position_m: 0.0,
                tug_velocity_mps: 0.0,
                debris_velocity_mps: 0.0,
            }
        };
        let set = SimSettings {
            model: Model::Viscoelastic,
            integrator: Integrator::Rk4,
            step_s: 1e-3,
            stop_at: StopAt::Docking,
            ..SimSettings::default()
        };
        tether_sim::simulate(&p, form, &law, &init, &set).unwrap()
    }

    /// A `<text>` element: its content and estimated box in viewBox units.
    #[derive(Debug)]
    struct TextBox {
        text: String,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
    }

    fn attr(tag: &str, name: &str) -> Option<String> {
        let key = format!(" {name}=\"");
        let i = tag.find(&key)? + key.len();
        let j = tag[i..].find('"')? + i;
        Some(tag[i..j].to_string())
    }

    /// Every unrotated text of the SVG with a box estimated from its font size: 0.6 em per
    /// character wide, 1 em high, placed by its anchor and `dy`.
    fn texts(svg: &str) -> Vec<TextBox> {
        let mut out = Vec::new();
        for part in svg.split("<text").skip(1) {
            let Some(end) = part.find('>') else { continue };
            let tag = &part[..end];
            let body = part[end + 1..].split("</text>").next().unwrap_or("").trim();
            if tag.contains("transform") || body.is_empty() {
                continue;
            }
            let num = |n: &str| attr(tag, n).and_then(|v| v.parse::<f64>().ok()).unwrap();
            let (x, y, fs) = (num("x"), num("y"), num("font-size"));
            let text = body
                .replace("&amp;", "&")
                .replace("&lt;", "<")
                .replace("&gt;", ">");
            let w = text.chars().count() as f64 * 0.6 * fs;
            let x0 = match attr(tag, "text-anchor").as_deref() {
                Some("middle") => x - w / 2.0,
                Some("end") => x - w,
                _ => x,
            };
            let y0 = match attr(tag, "dy").as_deref() {
                Some("0.76em") => y,
                Some("0.5ex") => y - 0.5 * fs,
                _ => y - fs,
            };
            out.push(TextBox {
                text,
                x0,
                y0,
                x1: x0 + w,
                y1: y0 + fs,
            });
        }
        out
    }

    fn view_box(svg: &str) -> (f64, f64, f64, f64) {
        let head = &svg[..svg.find('>').unwrap()];
        let vb: Vec<f64> = attr(head, "viewBox")
            .unwrap()
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        let w: f64 = attr(head, "width").unwrap().parse().unwrap();
        let h: f64 = attr(head, "height").unwrap().parse().unwrap();
        (w, h, vb[2], vb[3])
    }

    /// The first two texts whose boxes overlap, if any.
    fn first_overlap(boxes: &[TextBox]) -> Option<(&TextBox, &TextBox)> {
        boxes.iter().enumerate().find_map(|(i, a)| {
            boxes[i + 1..]
                .iter()
                .find(|b| a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1)
                .map(|b| (a, b))
        })
    }

    fn assert_readable(svg: &str) {
        let (_, _, vw, vh) = view_box(svg);
        let boxes = texts(svg);
        assert!(boxes.len() > 20, "too few texts: {}", boxes.len());
        for b in &boxes {
            assert!(!b.text.ends_with('…'), "cut text {:?}", b.text);
            assert!(
                b.x0 >= 0.0 && b.y0 >= 0.0 && b.x1 <= vw && b.y1 <= vh,
                "text outside the figure: {b:?}"
            );
        }
        if let Some((a, b)) = first_overlap(&boxes) {
            panic!("overlapping texts {a:?} and {b:?}");
        }
    }

    #[test]
    fn overlap_check_sees_stacked_labels() {
        // Two labels written at the same spot, as the old renderer stacked collision labels.
        let svg = r#"<svg width="10" height="10" viewBox="0 0 80 80">
<text x="5" y="5" dy="0.76em" text-anchor="start" font-size="10">
fig5: collision 13.2 s
</text>
<text x="9" y="9" dy="0.76em" text-anchor="start" font-size="10">
fig5-no-compression: collision 13.2 s
</text>
<text x="5" y="60" dy="0.76em" text-anchor="start" font-size="10">
apart
</text>
</svg>"#;
        let boxes = texts(svg);
        assert_eq!(boxes.len(), 3);
        let (a, b) = first_overlap(&boxes).unwrap();
        assert!(a.text.starts_with("fig5:") && b.text.starts_with("fig5-no"));
        assert!(first_overlap(&boxes[1..]).is_none());
    }

    #[test]
    fn differing_thrusts_are_named_per_run() {
        let a = run(100.0, false, TensionForm::Paper);
        let b = run(150.0, false, TensionForm::Paper);
        let mk = |name, result, thrust_n| Run {
            name,
            result,
            thrust_n,
            initial_tug_position_m: 26.0,
        };
        let fig = simulation(&[mk("f100", &a, 100.0), mk("f150", &b, 150.0)]);
        assert!(!fig.title.contains("F ="), "{}", fig.title);
        assert!(fig.title.contains("x1(0) = 26 m"), "{}", fig.title);
        let notes = &fig.panels[0].notes;
        assert!(notes.contains(&"f100: F = 100 N".to_string()), "{notes:?}");
        assert!(notes.contains(&"f150: F = 150 N".to_string()), "{notes:?}");
        assert_readable(&render_svg(&fig).unwrap());
    }

    #[test]
    fn fig5_overlay_is_readable_and_marks_the_extrema() {
        let paper = run(150.0, false, TensionForm::Paper);
        let nc = run(150.0, false, TensionForm::NoCompression);
        let runs = [
            Run {
                name: "configs/fig5.json",
                result: &paper,
                thrust_n: 150.0,
                initial_tug_position_m: 26.0,
            },
            Run {
                name: "configs/fig5-no-compression.json",
                result: &nc,
                thrust_n: 150.0,
                initial_tug_position_m: 26.0,
            },
        ];
        let fig = simulation(&runs);
        assert!(fig.title.contains("F = 150 N") && fig.title.contains("x1(0) = 26 m"));
        let svg = render_svg(&fig).unwrap();
        assert_readable(&svg);
        let all: String = texts(&svg).into_iter().map(|b| b.text + "\n").collect();
        for r in [&paper, &nc] {
            let s = &r.summary;
            let peak = format!(
                "peak {} at {:.2} s",
                newtons(s.peak_tension_n),
                s.peak_tension_time_s
            );
            let min = format!(
                "min {} at {:.2} s",
                newtons(s.min_tension_n),
                s.min_tension_time_s
            );
            assert!(all.contains(&peak), "no {peak:?} in\n{all}");
            assert!(all.contains(&min), "no {min:?} in\n{all}");
        }
        // The viewBox is SCALE times finer than the nominal size.
        let (w, h, vw, vh) = view_box(&svg);
        approx::assert_relative_eq!(vw, w * f64::from(SCALE), epsilon = 1e-9);
        approx::assert_relative_eq!(vh, h * f64::from(SCALE), epsilon = 1e-9);
        assert!(vw >= 8.0 * w && vh >= 8.0 * h);
    }

    #[test]
    fn fig4d_overlay_marks_the_located_peak_not_the_sampled_one() {
        let paper = run(100.0, true, TensionForm::Paper);
        let nc = run(100.0, true, TensionForm::NoCompression);
        let mk = |name, result| Run {
            name,
            result,
            thrust_n: 100.0,
            initial_tug_position_m: 26.0,
        };
        let runs = [mk("fig4d", &paper), mk("fig4d-no-compression", &nc)];
        let svg = render_svg(&simulation(&runs)).unwrap();
        assert_readable(&svg);
        let s = &nc.summary;
        let label = format!(
            "peak {} at {:.2} s",
            newtons(s.peak_tension_n),
            s.peak_tension_time_s
        );
        assert!(svg.contains(&label), "no {label:?}");
        // Every collision time of both runs is listed.
        for r in [&paper, &nc] {
            for e in r.events.iter().filter(|e| e.kind == EventKind::Collision) {
                assert!(svg.contains(&format!("{:.1}", e.time_s)));
            }
        }
    }

    #[test]
    fn slack_and_docking_are_marked() {
        let r = run(150.0, false, TensionForm::Paper);
        let fig = simulation(&[Run {
            name: "fig5",
            result: &r,
            thrust_n: 150.0,
            initial_tug_position_m: 26.0,
        }]);
        let tension = &fig.panels[1];
        assert_eq!(tension.spans.len(), r.summary.slack_intervals.len());
        assert!(!tension.spans.is_empty());
        let d = r.summary.docking.unwrap();
        let docked = fig.panels[0]
            .markers
            .iter()
            .find(|m| m.label.starts_with("docked"))
            .unwrap();
        approx::assert_relative_eq!(docked.x, d.time_s, epsilon = 1e-12);
        assert_readable(&render_svg(&fig).unwrap());
    }

    #[test]
    fn scenario_figure_is_readable() {
        let paper = run(100.0, true, TensionForm::Paper);
        let nc = run(100.0, true, TensionForm::NoCompression);
        let sc = ScenarioRuns {
            name: "nominal".into(),
            initial_tug_position_m: 26.0,
            runs: vec![
                (TensionForm::Paper, &paper),
                (TensionForm::NoCompression, &nc),
            ],
        };
        let fig = scenarios("tether-opt solve: scenarios", &[sc.clone(), sc]);
        assert_eq!(fig.panels.len(), 2);
        assert!(fig.panels[0].y_label.contains("x1 − x2"));
        assert_readable(&render_svg(&fig).unwrap());
    }

    #[test]
    fn at_time_interpolates_linearly() {
        let s = |t: f64, x: f64| Sample {
            time_s: t,
            tug_position_m: x,
            debris_position_m: 0.0,
            tug_velocity_mps: 0.0,
            debris_velocity_mps: 0.0,
            length_m: 0.0,
            tension_n: 0.0,
            kind: tether_sim::SampleKind::Output,
        };
        let traj = [s(0.0, 1.0), s(1.0, 3.0), s(2.0, 7.0)];
        let x = |t| at_time(&traj, t, |s| s.tug_position_m);
        approx::assert_relative_eq!(x(0.25), 1.5, epsilon = 1e-12);
        approx::assert_relative_eq!(x(1.5), 5.0, epsilon = 1e-12);
        approx::assert_relative_eq!(x(-1.0), 1.0, epsilon = 1e-12);
        approx::assert_relative_eq!(x(9.0), 7.0, epsilon = 1e-12);
    }
}
