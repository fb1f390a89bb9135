//! The figures each command draws, built from results as [`plot::Figure`]s.

use crate::plot::{Figure, HLine, LineStyle, Panel, Series, VLine};
use tether_optim::{Problem, Solution};
use tether_sim::{EventKind, Model, Rigid, SeriesLaw, SimResult};

const STYLES: [LineStyle; 3] = [LineStyle::Solid, LineStyle::Dotted, LineStyle::Dashed];

/// A config path's file stem (`configs/fig4d.json` → `fig4d`), for legends.
pub fn stem(path: &str) -> String {
    std::path::Path::new(path)
        .file_stem()
        .map_or_else(|| path.to_string(), |s| s.to_string_lossy().into_owned())
}

/// The figure that fits a set of simulation runs (one per config, overlaid): with the rigid
/// model, L and T against t (the paper's Figs. 2–3); with the viscoelastic model, x1 and x2
/// against t (Figs. 4–5) with the tension below. Collisions are marked.
pub fn simulation(runs: &[(String, SimResult)]) -> Figure {
    let short: Vec<(String, &SimResult)> = runs.iter().map(|(n, r)| (stem(n), r)).collect();
    let runs = &short[..];
    let rigid = runs.iter().all(|(_, r)| r.summary.model == Model::Rigid);
    let style = |i: usize| STYLES[i % STYLES.len()];
    let tag = |name: &str, what: &str| {
        if runs.len() == 1 {
            what.to_string()
        } else {
            format!("{what} ({name})")
        }
    };
    let mut vlines = Vec::new();
    for (name, r) in runs.iter() {
        for e in r.events.iter().filter(|e| e.kind == EventKind::Collision) {
            let label = if runs.len() == 1 {
                format!("collision {:.1} s", e.time_s)
            } else {
                format!("{name}: collision {:.1} s", e.time_s)
            };
            vlines.push(VLine { label, x: e.time_s });
        }
    }
    let series = |f: &dyn Fn(&tether_sim::Sample) -> f64, what: &str| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(i, (name, r))| Series {
                label: tag(name, what),
                points: r.trajectory.iter().map(|s| (s.time_s, f(s))).collect(),
                style: style(i),
            })
            .collect()
    };
    if rigid {
        let length = Panel {
            title: "Tether length control law L(t)".into(),
            x_label: "t, s".into(),
            y_label: "L, m".into(),
            series: series(&|s| s.length_m, "L"),
            ..Panel::default()
        };
        let tension = Panel {
            title: "Tension force T(t), rigid tether (eq. 10)".into(),
            x_label: "t, s".into(),
            y_label: "T, N".into(),
            series: series(&|s| s.tension_n, "T"),
            hlines: vec![HLine {
                label: "T = 0".into(),
                y: 0.0,
            }],
            vlines: vlines.clone(),
        };
        Figure::new("tether-opt simulate: rigid tether")
            .panel(length)
            .panel(tension)
    } else {
        let mut pos = series(&|s| s.tug_position_m, "x1 (tug)");
        let mut deb = series(&|s| s.debris_position_m, "x2 (debris)");
        for s in &mut deb {
            s.style = LineStyle::Dashed;
        }
        pos.append(&mut deb);
        let positions = Panel {
            title: "Coordinates x1 (tug) and x2 (debris)".into(),
            x_label: "t, s".into(),
            y_label: "x, m".into(),
            series: pos,
            hlines: vec![],
            vlines: vlines.clone(),
        };
        let tension = Panel {
            title: "Tether tension".into(),
            x_label: "t, s".into(),
            y_label: "T, N".into(),
            series: series(&|s| s.tension_n, "T"),
            hlines: vec![HLine {
                label: "T = 0".into(),
                y: 0.0,
            }],
            vlines,
        };
        Figure::new("tether-opt simulate: viscoelastic tether")
            .panel(positions)
            .panel(tension)
    }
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
        y_label: "L, m".into(),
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
        y_label: "dL/dt, m/s".into(),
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
            label: format!("physical lower bound on the peak {b:.2} N"),
            y: b,
        });
    }
    let mut vlines = Vec::new();
    if let (Some(pk), Some(t)) = (sol.peak_tension_n, sol.peak_tension_time_s) {
        vlines.push(VLine {
            label: format!("peak {pk:.2} N"),
            x: t,
        });
    }
    if let (Some(m), Some(t)) = (sol.min_tension_n, sol.min_tension_time_s) {
        vlines.push(VLine {
            label: format!("min {m:.2} N"),
            x: t,
        });
    }
    let tension = Panel {
        title: format!("Tension T(t), rigid tether (eq. 10), F = {thrust:.3} N"),
        x_label: "t, s".into(),
        y_label: "T, N".into(),
        series: vec![curve("T", &|t| rigid.tension(t))],
        hlines,
        vlines,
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
        y_label: "peak T, N".into(),
        series: vec![
            Series {
                label: "certified optimum".into(),
                points: pts(&|s| s.peak_tension_n),
                style: LineStyle::Markers,
            },
            Series {
                label: "physical lower bound".into(),
                points: pts(&|s| s.lower_bound_peak_tension_n),
                style: LineStyle::Dashed,
            },
        ],
        ..Panel::default()
    };
    Figure::new("tether-opt pareto").panel(panel)
}
