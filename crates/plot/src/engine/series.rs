//! Drawing one series: lines (solid, dashed, dotted) or point markers, broken at non-finite
//! points.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::model::{LineStyle, Series};
use super::style::{k, kw, SERIES_WIDTH};
use crate::error::{draw_err, PlotError};

/// The chart a panel draws on.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws one series, split into runs of finite points.
pub(crate) fn draw_series(
    chart: &mut Chart<'_, '_>,
    s: &Series,
    color: RGBColor,
    xscale: f64,
    yscale: f64,
) -> Result<(), PlotError> {
    let err = draw_err("drawing series");
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y) in &s.points {
        let p = (x * xscale, y * yscale);
        if p.0.is_finite() && p.1.is_finite() {
            if let Some(run) = runs.last_mut() {
                run.push(p);
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    let line = color.stroke_width(kw(SERIES_WIDTH));
    let dot = color.filled();
    for run in runs.into_iter().filter(|r| !r.is_empty()) {
        if s.style == LineStyle::Markers || run.len() == 1 {
            let r = if s.style == LineStyle::Markers {
                k(3.5)
            } else {
                k(2.0)
            };
            chart
                .draw_series(run.into_iter().map(|p| Circle::new(p, r, dot)))
                .map_err(&err)?;
            continue;
        }
        match s.style {
            LineStyle::Solid | LineStyle::Markers => {
                chart
                    .draw_series(LineSeries::new(run, line))
                    .map_err(&err)?;
            }
            LineStyle::Dashed => {
                chart
                    .draw_series(DashedLineSeries::new(run, kw(8.0), kw(4.0), line))
                    .map_err(&err)?;
            }
            LineStyle::Dotted => {
                chart
                    .draw_series(DottedLineSeries::new(run, 0, kw(4.0), move |c| {
                        Circle::new(c, k(1.1), dot)
                    }))
                    .map_err(&err)?;
            }
        }
    }
    Ok(())
}
