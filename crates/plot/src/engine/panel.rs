//! Drawing one panel: axes, spans, reference lines, series, markers, in-plot labels placed
//! where they fit, and the legend.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::format_tick;
use super::axis::Axis;
use super::legend::{draw_legend, LegendEntry, Swatch};
use super::model::{Marker, Panel, VLine, SCALE};
use super::plan::PanelPlan;
use super::series::draw_series;
use super::series::Chart;
use super::style::{
    font, k, kw, palette, series_color, text_width, tint, BBox, CAPTION_FONT, DESC_FONT,
    LABEL_FONT, LINE_EM, MARGIN, MARKER_R, REF_STYLES, SERIES_WIDTH, TICK_FONT, VLINE_GREY,
    X_LABEL_AREA,
};
use crate::error::{draw_err, PlotError};

/// Assigns vertical-line labels to text rows so they do not overlap.
/// `items` are (pixel x, pixel width, right-aligned?) in x order; returns each
/// item's row (`None`: no room in `max_rows` rows) and the number of rows used.
pub(crate) fn assign_label_rows(
    items: &[(i32, i32, bool)],
    max_rows: usize,
) -> (Vec<Option<usize>>, usize) {
    let max_rows = max_rows.max(1);
    let mut row_end: Vec<i32> = Vec::new();
    let mut rows = Vec::with_capacity(items.len());
    for &(x, w, right) in items {
        let (start, end) = if right {
            (x - w - 4, x)
        } else {
            (x, x + w + 4)
        };
        let row = match row_end.iter().position(|&e| e < start) {
            Some(r) => r,
            None if row_end.len() < max_rows => {
                row_end.push(i32::MIN);
                row_end.len() - 1
            }
            None => {
                rows.push(None);
                continue;
            }
        };
        row_end[row] = end;
        rows.push(Some(row));
    }
    let used = row_end.len();
    (rows, used)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A marker with its position in drawing pixels.
type Placed<'p> = (&'p Marker, (i32, i32));

/// Draws one panel; `legend_w` and `y_label_area` (nominal pixels) are shared by
/// all panels of the figure so that their plotting areas line up.
pub(crate) fn draw_panel(
    panel: &Panel,
    plan: PanelPlan,
    legend_w: f64,
    y_label_area: f64,
    area: &Area<'_>,
) -> Result<(), PlotError> {
    let PanelPlan {
        mut entries,
        xa,
        mut ya,
        ..
    } = plan;
    let vls = sorted_vlines(panel, &xa);
    add_label_headroom(panel, &vls, &xa, &mut ya, area, legend_w, y_label_area);

    let (chart_area, legend_area) = if legend_w > 0.0 {
        let chart_w = nominal(area).0 - legend_w;
        let (a, b) = area.split_horizontally(k(chart_w));
        (a, Some(b))
    } else {
        (area.clone(), None)
    };
    let mut chart = build_chart(panel, &chart_area, y_label_area, &xa, &ya)?;
    draw_spans(&mut chart, panel, &xa, &ya)?;
    draw_reference_lines(&mut chart, panel, &vls, &xa, &ya)?;
    for (i, s) in panel.series.iter().enumerate() {
        draw_series(&mut chart, s, series_color(i, s), xa.scale, ya.scale)?;
    }
    let markers = draw_markers(&chart, panel, &xa, &ya, area)?;

    // In-plot labels: vertical lines, then markers; what fits nowhere goes to the legend.
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let mut labels = Labels {
        plot: BBox {
            x0: xr.start,
            y0: yr.start,
            x1: xr.end,
            y1: yr.end,
        },
        taken: marker_boxes(&markers),
        texts: Vec::new(),
    };
    place_vline_labels(&chart, &vls, &ya, &mut labels, &mut entries);
    place_marker_labels(&markers, area, &mut labels, &mut entries)?;
    draw_labels(area, labels.texts)?;

    if let Some(legend_area) = legend_area.filter(|_| !entries.is_empty()) {
        let top = (labels.plot.y0 - legend_area.get_base_pixel().1).max(0);
        draw_legend(&legend_area, &entries, top, legend_w)?;
    }
    Ok(())
}

/// The area's size in nominal pixels.
fn nominal(area: &Area<'_>) -> (f64, f64) {
    let (w, h) = area.dim_in_pixel();
    (
        f64::from(w) / f64::from(SCALE),
        f64::from(h) / f64::from(SCALE),
    )
}

/// The panel's finite vertical lines with their plotted x, in x order.
fn sorted_vlines<'p>(panel: &'p Panel, xa: &Axis) -> Vec<(&'p VLine, f64)> {
    let mut v: Vec<(&VLine, f64)> = panel
        .vlines
        .iter()
        .filter(|v| v.x.is_finite())
        .map(|v| (v, v.x * xa.scale))
        .collect();
    v.sort_by(|a, b| a.1.total_cmp(&b.1));
    v
}

/// Raises the top of the y axis so the rows of vertical-line labels sit above the data,
/// from the panel's approximate geometry (nominal pixels).
fn add_label_headroom(
    panel: &Panel,
    vls: &[(&VLine, f64)],
    xa: &Axis,
    ya: &mut Axis,
    area: &Area<'_>,
    legend_w: f64,
    y_label_area: f64,
) {
    let (area_w, area_h) = nominal(area);
    let caption_h = if panel.title.is_empty() {
        0.0
    } else {
        LINE_EM * CAPTION_FONT + 12.0
    };
    let chart_w = area_w - legend_w;
    let plot_w = (chart_w - 2.0 * MARGIN - y_label_area).max(1.0);
    let plot_h = (area_h - 2.0 * MARGIN - caption_h - X_LABEL_AREA).max(1.0);
    let labelled: Vec<(i32, i32, bool)> = vls
        .iter()
        .filter(|(v, _)| !v.label.is_empty())
        .map(|(v, x)| {
            let px = ((x - xa.lo) / xa.span() * plot_w).round() as i32;
            let w = text_width(&v.label, LABEL_FONT).ceil() as i32 + 6;
            (px, w, f64::from(px + w) > plot_w)
        })
        .collect();
    let (_, n_rows) = assign_label_rows(&labelled, 3);
    if n_rows > 0 {
        let headroom = n_rows as f64 * LINE_EM * LABEL_FONT + 8.0;
        if plot_h > headroom + 40.0 {
            let extra = ya.span() * headroom / (plot_h - headroom);
            if (ya.hi + extra).is_finite() {
                ya.hi += extra;
            }
        }
    }
}

/// The chart with its caption, axes, grid and tick labels.
fn build_chart<'a, 'b>(
    panel: &Panel,
    chart_area: &'a Area<'b>,
    y_label_area: f64,
    xa: &Axis,
    ya: &Axis,
) -> Result<Chart<'a, 'b>, PlotError> {
    let mut builder = ChartBuilder::on(chart_area);
    builder
        .margin(k(MARGIN))
        .x_label_area_size(k(X_LABEL_AREA))
        .y_label_area_size(k(y_label_area));
    if !panel.title.is_empty() {
        builder.caption(&panel.title, font(CAPTION_FONT));
    }
    let mut chart = builder
        .build_cartesian_2d(xa.lo..xa.hi, ya.lo..ya.hi)
        .map_err(draw_err("building chart"))?;

    let (xs, xm, ys, ym) = (xa.span(), xa.mag(), ya.span(), ya.mag());
    let x_fmt = move |v: &f64| format_tick(*v, xs, xm);
    let y_fmt = move |v: &f64| format_tick(*v, ys, ym);
    chart
        .configure_mesh()
        .x_labels(8)
        .y_labels(6)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc(xa.desc(&panel.x_label))
        .y_desc(ya.desc(&panel.y_label))
        .label_style(font(TICK_FONT))
        .axis_desc_style(font(DESC_FONT))
        .bold_line_style(RGBColor(215, 215, 215).stroke_width(kw(0.8)))
        .light_line_style(RGBColor(242, 242, 242).stroke_width(kw(0.8)))
        .axis_style(RGBColor(60, 60, 60).stroke_width(kw(1.0)))
        .set_all_tick_mark_size(k(4.0))
        .draw()
        .map_err(draw_err("drawing axes"))?;
    Ok(chart)
}

/// The shaded spans, under everything else.
fn draw_spans(
    chart: &mut Chart<'_, '_>,
    panel: &Panel,
    xa: &Axis,
    ya: &Axis,
) -> Result<(), PlotError> {
    for s in panel
        .spans
        .iter()
        .filter(|s| s.start.is_finite() && s.end.is_finite())
    {
        let a = (s.start.min(s.end) * xa.scale).clamp(xa.lo, xa.hi);
        let b = (s.start.max(s.end) * xa.scale).clamp(xa.lo, xa.hi);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, ya.lo), (b, ya.hi)],
                tint(s.color).mix(0.12).filled(),
            )))
            .map_err(draw_err("drawing span"))?;
    }
    Ok(())
}

/// The vertical lines (thin grey) and the horizontal ones (each in its reference style).
fn draw_reference_lines(
    chart: &mut Chart<'_, '_>,
    panel: &Panel,
    vls: &[(&VLine, f64)],
    xa: &Axis,
    ya: &Axis,
) -> Result<(), PlotError> {
    for (_, x) in vls {
        chart
            .draw_series(LineSeries::new(
                [(*x, ya.lo), (*x, ya.hi)],
                VLINE_GREY.stroke_width(kw(0.8)),
            ))
            .map_err(draw_err("drawing vertical line"))?;
    }
    for (i, h) in panel.hlines.iter().filter(|h| h.y.is_finite()).enumerate() {
        let y = h.y * ya.scale;
        let (color, dash, gap) = REF_STYLES[i % REF_STYLES.len()];
        chart
            .draw_series(DashedLineSeries::new(
                [(xa.lo, y), (xa.hi, y)],
                kw(dash),
                kw(gap),
                color.stroke_width(kw(SERIES_WIDTH)),
            ))
            .map_err(draw_err("drawing horizontal line"))?;
    }
    Ok(())
}

/// Draws the finite markers (white-filled rings with a dot) and returns each with its
/// position in drawing pixels.
fn draw_markers<'p>(
    chart: &Chart<'_, '_>,
    panel: &'p Panel,
    xa: &Axis,
    ya: &Axis,
    area: &Area<'_>,
) -> Result<Vec<Placed<'p>>, PlotError> {
    let markers: Vec<Placed<'_>> = panel
        .markers
        .iter()
        .filter(|m| m.x.is_finite() && m.y.is_finite())
        .map(|m| (m, chart.backend_coord(&(m.x * xa.scale, m.y * ya.scale))))
        .collect();
    let r = k(MARKER_R);
    let err = draw_err("drawing marker");
    for (m, p) in &markers {
        let c = palette(m.color);
        let p = relative(area, *p);
        area.draw(&Circle::new(p, r, WHITE.filled()))
            .map_err(&err)?;
        area.draw(&Circle::new(p, r, c.stroke_width(kw(1.6))))
            .map_err(&err)?;
        area.draw(&Circle::new(p, k(1.5), c.filled()))
            .map_err(&err)?;
    }
    Ok(markers)
}

/// A drawing-pixel position relative to the area's origin.
fn relative(area: &Area<'_>, (x, y): (i32, i32)) -> (i32, i32) {
    let base = area.get_base_pixel();
    (x - base.0, y - base.1)
}

/// The boxes the markers occupy, which labels keep clear of.
fn marker_boxes(markers: &[Placed<'_>]) -> Vec<BBox> {
    let r = k(MARKER_R);
    markers
        .iter()
        .map(|(_, (x, y))| BBox {
            x0: x - r - k(1.0),
            y0: y - r - k(1.0),
            x1: x + r + k(1.0),
            y1: y + r + k(1.0),
        })
        .collect()
}

/// The in-plot labels placed so far: the plotting area, the boxes taken, the texts to write.
struct Labels {
    plot: BBox,
    taken: Vec<BBox>,
    texts: Vec<(String, BBox)>,
}

impl Labels {
    /// Takes the first candidate box inside the plot that overlaps nothing taken.
    fn take(&mut self, candidates: impl Iterator<Item = BBox>) -> Option<BBox> {
        let spot = candidates
            .into_iter()
            .find(|b| b.inside(&self.plot) && !self.taken.iter().any(|t| t.overlaps(b)))?;
        self.taken.push(spot);
        Some(spot)
    }
}

/// Padding around a label's text, drawing pixels.
fn label_pad() -> i32 {
    k(2.0)
}

/// Places each labelled vertical line's text at the top of the plot, in one of three rows
/// on either side of the line, or lists it in the legend.
fn place_vline_labels(
    chart: &Chart<'_, '_>,
    vls: &[(&VLine, f64)],
    ya: &Axis,
    labels: &mut Labels,
    entries: &mut Vec<LegendEntry>,
) {
    let row_h = k(LINE_EM * LABEL_FONT);
    let pad = label_pad();
    for (v, x) in vls.iter().filter(|(v, _)| !v.label.is_empty()) {
        let px = chart.backend_coord(&(*x, ya.hi)).0;
        let w = k(text_width(&v.label, LABEL_FONT)) + 2 * pad;
        let y_top = labels.plot.y0;
        let candidates = (0..3)
            .flat_map(move |row| {
                let y = y_top + k(3.0) + row * row_h;
                [(px + k(3.0), y), (px - k(3.0) - w, y)]
            })
            .map(|(x0, y0)| BBox {
                x0,
                y0,
                x1: x0 + w,
                y1: y0 + row_h,
            });
        match labels.take(candidates) {
            Some(b) => labels.texts.push((v.label.clone(), b)),
            None => entries.push(LegendEntry {
                label: v.label.clone(),
                swatch: Swatch::Blank,
            }),
        }
    }
}

/// Places each in-plot marker label beside its marker (above or below, right or left,
/// moving away row by row), with a leader line when it moved, or lists it in the legend.
fn place_marker_labels(
    markers: &[Placed<'_>],
    area: &Area<'_>,
    labels: &mut Labels,
    entries: &mut Vec<LegendEntry>,
) -> Result<(), PlotError> {
    let row_h = k(LINE_EM * LABEL_FONT);
    let pad = label_pad();
    let gap = k(MARKER_R) + k(3.0);
    for (m, (mx, my)) in markers
        .iter()
        .filter(|(m, _)| !m.in_legend && !m.label.is_empty())
    {
        let (mx, my) = (*mx, *my);
        let w = k(text_width(&m.label, LABEL_FONT)) + 2 * pad;
        let candidates = (0..12)
            .flat_map(move |step| {
                let off = step * row_h;
                [
                    (mx + gap, my - gap / 2 - row_h - off),
                    (mx - gap - w, my - gap / 2 - row_h - off),
                    (mx + gap, my + gap / 2 + off),
                    (mx - gap - w, my + gap / 2 + off),
                ]
            })
            .map(|(x0, y0)| BBox {
                x0,
                y0,
                x1: x0 + w,
                y1: y0 + row_h,
            });
        match labels.take(candidates) {
            Some(b) => {
                // A leader line when the label had to move away from its marker.
                let near_y = if b.y1 <= my { b.y1 } else { b.y0 };
                let near_x = if b.x0 >= mx { b.x0 } else { b.x1 };
                if (near_y - my).abs() > gap + row_h / 2 {
                    area.draw(&PathElement::new(
                        vec![relative(area, (mx, my)), relative(area, (near_x, near_y))],
                        palette(m.color).mix(0.6).stroke_width(kw(0.8)),
                    ))
                    .map_err(draw_err("drawing label leader"))?;
                }
                labels.texts.push((m.label.clone(), b));
            }
            None => entries.push(LegendEntry {
                label: m.label.clone(),
                swatch: Swatch::Point(palette(m.color)),
            }),
        }
    }
    Ok(())
}

/// Writes the placed labels, each on a translucent white background.
fn draw_labels(area: &Area<'_>, texts: Vec<(String, BBox)>) -> Result<(), PlotError> {
    let label_style = TextStyle::from(font(LABEL_FONT))
        .color(&RGBColor(50, 50, 50))
        .pos(Pos::new(HPos::Left, VPos::Top));
    let pad = label_pad();
    let err = draw_err("drawing label");
    for (text, b) in texts {
        // The background covers the text's likely width, not the generous estimate.
        let likely = k(text.chars().count() as f64 * 0.56 * LABEL_FONT) + 2 * pad;
        area.draw(&Rectangle::new(
            [
                relative(area, (b.x0, b.y0)),
                relative(area, ((b.x0 + likely).min(b.x1), b.y1)),
            ],
            WHITE.mix(0.65).filled(),
        ))
        .map_err(&err)?;
        area.draw(&Text::new(
            text,
            relative(area, (b.x0 + pad, b.y0 + k(1.0))),
            label_style.clone(),
        ))
        .map_err(&err)?;
    }
    Ok(())
}
