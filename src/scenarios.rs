//! The figure of a law over capture scenarios: one panel per scenario with the separation
//! x1 − x2 under each tension form and the commanded length, collisions marked.

use tether_api::ScenarioRuns;

use crate::plot::{Figure, HLine, LineStyle, Panel, Series, VLine};

/// One panel per scenario from the runs `tether_api::scenario_runs` made.
pub fn figure(title: &str, scenarios: &[ScenarioRuns]) -> Figure {
    let mut fig = Figure::new(title);
    fig.columns = 2;
    fig.panel_width = 560;
    fig.panel_height = 300;
    for sc in scenarios {
        let mut panel = Panel {
            title: format!("scenario {}: x1(0) = {} m", sc.name, sc.tug_position_m),
            x_label: "t, s".into(),
            y_label: "separation x1 - x2, L (m)".into(),
            hlines: vec![HLine {
                label: "contact".into(),
                y: 0.0,
            }],
            ..Panel::default()
        };
        for (k, (form, r)) in sc.runs.iter().enumerate() {
            let style = if k == 0 {
                LineStyle::Solid
            } else {
                LineStyle::Dotted
            };
            panel.series.push(Series::new(
                format!("x1 - x2 ({})", form.name()),
                r.trajectory
                    .iter()
                    .map(|x| (x.time_s, x.tug_position_m - x.debris_position_m))
                    .collect(),
                style,
            ));
            if k == 0 {
                panel.series.push(Series::new(
                    "L (commanded)",
                    r.trajectory
                        .iter()
                        .map(|x| (x.time_s, x.length_m))
                        .collect(),
                    LineStyle::Dashed,
                ));
            }
            for e in r
                .events
                .iter()
                .filter(|e| e.kind == tether_sim::EventKind::Collision)
            {
                panel.vlines.push(VLine {
                    label: format!("collision {:.1} s ({})", e.time_s, form.name()),
                    x: e.time_s,
                });
            }
        }
        fig = fig.panel(panel);
    }
    fig
}
