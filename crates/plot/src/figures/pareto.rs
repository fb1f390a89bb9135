//! The `pareto` figure: certified peak tension against work.

use tether_api::{ParetoResponse, Solution, Status};

use crate::engine::{render_svg, Figure, LineStyle, Panel, Series};
use crate::error::PlotError;

/// The `pareto` figure: certified peak tension against work W = (m2/m)·L0·F of the optimal
/// points, with the physical lower bound at each thrust.
pub fn pareto(front: &ParetoResponse) -> Figure {
    let ok: Vec<&Solution> = front
        .points
        .iter()
        .filter(|s| s.status == Status::Optimal)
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

/// [`pareto`] as SVG text.
pub fn pareto_svg(front: &ParetoResponse) -> Result<String, PlotError> {
    render_svg(&pareto(front))
}
