//! The figures each command draws, built from results as [`plot::Figure`]s.

use crate::plot::{Figure, HLine, LineStyle, Panel, Series, VLine};
use tether_sim::{EventKind, Model, SimResult};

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
