//! [`render_svg`]: the figure's size, its title, and its panels tiled in a grid.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::model::{Figure, MAX_FIGURE_SIZE, MIN_PANEL_HEIGHT, MIN_PANEL_WIDTH, SCALE};
use super::panel::draw_panel;
use super::plan::plan_panel;
use super::style::{font, k, wrap, FIG_TITLE_FONT, LINE_EM, MARGIN};
use crate::error::{draw_err, PlotError};

/// plus the title) and a `viewBox` [`SCALE`] times finer.
///
/// Fails with a [`PlotError`] when the figure has no panels, the panel size is
/// out of bounds, a data range is too wide to represent (e.g. `-1e308..1e308`),
/// or plotters reports a drawing error. Degenerate data (no points, one point,
/// constant values, non-finite values) is drawn, not rejected.
///
/// ```
/// use tether_plot::{render_svg, Figure, LineStyle, Panel, Series};
/// let fig = Figure::new("Waves").panel(Panel {
///     series: vec![Series::new("sine", vec![(0.0, 0.0), (1.0, 0.84)], LineStyle::Solid)],
///     ..Panel::default()
/// });
/// assert!(render_svg(&fig)?.starts_with("<svg"));
/// # Ok::<(), tether_plot::PlotError>(())
/// ```
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    if fig.panels.is_empty() {
        return Err(PlotError::NoPanels);
    }
    if fig.panel_width < MIN_PANEL_WIDTH || fig.panel_height < MIN_PANEL_HEIGHT {
        return Err(PlotError::PanelTooSmall {
            width: fig.panel_width,
            height: fig.panel_height,
            min_width: MIN_PANEL_WIDTH,
            min_height: MIN_PANEL_HEIGHT,
        });
    }
    let n = fig.panels.len();
    let cols = fig.columns.clamp(1, n);
    let rows = n.div_ceil(cols);
    let too_big = || PlotError::TooLarge;
    let width = u32::try_from(cols)
        .ok()
        .and_then(|c| c.checked_mul(fig.panel_width))
        .filter(|w| *w <= MAX_FIGURE_SIZE)
        .ok_or_else(too_big)?;
    let title_lines = if fig.title.is_empty() {
        Vec::new()
    } else {
        wrap(&fig.title, f64::from(width) - 2.0 * MARGIN, FIG_TITLE_FONT)
    };
    let title_line_h = LINE_EM * FIG_TITLE_FONT;
    let title_h = if title_lines.is_empty() {
        0
    } else {
        (title_lines.len() as f64 * title_line_h + 12.0).ceil() as u32
    };
    let height = u32::try_from(rows)
        .ok()
        .and_then(|r| r.checked_mul(fig.panel_height))
        .and_then(|h| h.checked_add(title_h))
        .filter(|h| *h <= MAX_FIGURE_SIZE)
        .ok_or_else(too_big)?;
    let (fine_w, fine_h) = (width * SCALE as u32, height * SCALE as u32);

    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (fine_w, fine_h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err("background"))?;
        let body = if title_lines.is_empty() {
            root.clone()
        } else {
            let (head, body) = root.split_vertically(k(f64::from(title_h)));
            let style = TextStyle::from(font(FIG_TITLE_FONT))
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top));
            for (i, line) in title_lines.iter().enumerate() {
                let y = k(6.0 + i as f64 * title_line_h);
                head.draw(&Text::new(
                    line.clone(),
                    (k(f64::from(width) / 2.0), y),
                    &style,
                ))
                .map_err(draw_err("figure title"))?;
            }
            body
        };
        let areas = body.split_evenly((rows, cols));
        let in_panel = |i: usize| {
            move |e: PlotError| PlotError::InPanel {
                panel: i + 1,
                source: Box::new(e),
            }
        };
        let plans = fig
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| plan_panel(p, f64::from(fig.panel_width)).map_err(in_panel(i)))
            .collect::<Result<Vec<_>, _>>()?;
        let legend_w = plans.iter().map(|p| p.legend_w).fold(0.0, f64::max);
        let y_label_area = plans.iter().map(|p| p.y_label_area).fold(40.0, f64::max);
        for (i, ((panel, plan), area)) in fig.panels.iter().zip(plans).zip(areas.iter()).enumerate()
        {
            draw_panel(panel, plan, legend_w, y_label_area, area).map_err(in_panel(i))?;
        }
        root.present().map_err(draw_err("finishing the SVG"))?;
    }
    let fine = format!("<svg width=\"{fine_w}\" height=\"{fine_h}\"");
    let nominal = format!("<svg width=\"{width}\" height=\"{height}\"");
    Ok(buf.replacen(&fine, &nominal, 1))
}
