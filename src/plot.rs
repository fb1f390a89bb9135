//! SVG figures: stacked panels of line series, drawn with plotters' SVG backend.
//!
//! A [`Figure`] holds one or more [`Panel`]s, tiled `columns` wide (1 = stacked
//! vertically). Each panel has its own axes, any number of [`Series`], and
//! optional horizontal ([`HLine`]) and vertical ([`VLine`]) reference lines.
//! [`render_svg`] turns the figure into an SVG document held in a `String`.
//!
//! Layout notes:
//! - The legend sits in a strip to the right of each panel's plotting area,
//!   top-aligned with it, so it never covers data. Series and horizontal lines
//!   with an empty label are left out of the legend; a panel with no labelled
//!   entries gets no legend strip at all.
//! - Legend width and y-label-area width are shared by all panels, so the
//!   plotting areas of stacked panels line up (same x pixel for the same x).
//! - Vertical-line labels are written at the top of the plot, next to the line,
//!   in up to three staggered rows; the y range gets extra headroom so that they
//!   sit above the data. A label that cannot be placed without overlapping is
//!   left out (the line is still drawn).
//! - Axis ranges come from the finite data plus reference lines; y is padded by
//!   5 %, a constant axis is widened by ±5 % of its value (±1 around zero).
//!   An axis whose span is below 1e-12 is drawn scaled, with `[×1e-k]` appended
//!   to its description.
//! - Series colours cycle through a fixed 10-colour palette (black, blue, red,
//!   green, magenta, orange, teal, brown, purple, olive) in series order.
//! - Non-finite points are skipped, and a line series is broken at them (a gap),
//!   so a `NaN` can be used to mark missing data.
//! - Text uses the generic `sans-serif` family; the SVG backend writes `<text>`
//!   elements and the viewer picks the actual font, so no font files are needed.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::{DashedPathElement, DottedPathElement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One line on a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    /// Data points `(x, y)`, drawn in the order given. Non-finite points are
    /// skipped and break the line.
    pub points: Vec<(f64, f64)>,
    /// How the series is drawn.
    pub style: LineStyle,
}

impl Series {
    /// A series with the given label, points and style.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: LineStyle) -> Self {
        Self {
            label: label.into(),
            points,
            style,
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// A continuous line.
    #[default]
    Solid,
    /// A dashed line.
    Dashed,
    /// A line of small dots.
    Dotted,
    /// A small filled circle at each point, no connecting line.
    Markers,
}

/// A horizontal reference line (e.g. "T_min = 1 N", or a bound).
#[derive(Debug, Clone, PartialEq)]
pub struct HLine {
    /// Legend text; an empty label keeps the line out of the legend.
    pub label: String,
    /// Height of the line, in data units. A non-finite value is ignored.
    pub y: f64,
}

/// A vertical reference line (e.g. an event time: "collision 13.2 s").
#[derive(Debug, Clone, PartialEq)]
pub struct VLine {
    /// Text written at the top of the line; may be empty.
    pub label: String,
    /// Position of the line, in data units. A non-finite value is ignored.
    pub x: f64,
}

/// One panel (a chart with its own axes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Caption above the panel.
    pub title: String,
    /// Description of the x axis.
    pub x_label: String,
    /// Description of the y axis.
    pub y_label: String,
    /// The lines to draw; each gets the next colour of a fixed palette.
    pub series: Vec<Series>,
    /// Horizontal reference lines (dashed grey, listed in the legend).
    pub hlines: Vec<HLine>,
    /// Vertical reference lines (thin grey, labelled at the top).
    pub vlines: Vec<VLine>,
}

/// A figure: panels stacked vertically (a `columns` field lets them tile in a grid: 1 = stacked).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title over the whole figure; empty for none.
    pub title: String,
    /// The panels, filled into the grid row by row.
    pub panels: Vec<Panel>,
    /// Number of grid columns; 0 is treated as 1, and more columns than
    /// panels are reduced to the number of panels.
    pub columns: usize,
    /// Width of one panel in pixels (at least [`MIN_PANEL_WIDTH`]).
    pub panel_width: u32,
    /// Height of one panel in pixels (at least [`MIN_PANEL_HEIGHT`]).
    pub panel_height: u32,
}

/// Smallest accepted [`Figure::panel_width`], in pixels.
pub const MIN_PANEL_WIDTH: u32 = 200;
/// Smallest accepted [`Figure::panel_height`], in pixels.
pub const MIN_PANEL_HEIGHT: u32 = 150;
/// Largest accepted width or height of the whole figure, in pixels.
pub const MAX_FIGURE_SIZE: u32 = 30_000;

impl Figure {
    /// A figure with defaults (1 column, 800x320 per panel) and no panels yet.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            panels: Vec::new(),
            columns: 1,
            panel_width: 800,
            panel_height: 320,
        }
    }

    /// Appends a panel (builder style).
    pub fn panel(mut self, p: Panel) -> Self {
        self.panels.push(p);
        self
    }
}

/// Error from drawing: what went wrong, in words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plot error: {}", self.0)
    }
}

impl std::error::Error for PlotError {}

/// Colours given to series in order (cycled when a panel has more series).
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 0, 0),      // black
    RGBColor(0, 70, 230),   // blue
    RGBColor(220, 0, 0),    // red
    RGBColor(0, 150, 0),    // green
    RGBColor(200, 0, 200),  // magenta
    RGBColor(255, 140, 0),  // orange
    RGBColor(0, 160, 170),  // teal
    RGBColor(140, 80, 20),  // brown
    RGBColor(110, 40, 170), // purple
    RGBColor(120, 120, 0),  // olive
];
const REF_GREY: RGBColor = RGBColor(120, 120, 120);
const FONT: &str = "sans-serif";
// plotters' SVG backend writes font-size = size / 1.24, so these are ~12/11/15/19 px.
const LEGEND_FONT: f64 = 15.0;
const TICK_FONT: f64 = 14.0;
const DESC_FONT: f64 = 17.0;
const CAPTION_FONT: f64 = 22.0;
const FIG_TITLE_FONT: f64 = 28.0;
/// Rough width of one character of legend / label text, in pixels.
const CHAR_W: f64 = 7.0;
const LEGEND_ROW_H: i32 = 17;
const VLABEL_ROW_H: i32 = 14;
const MARGIN: u32 = 10;
const X_LABEL_AREA: u32 = 45;
const SERIES_WIDTH: u32 = 2;
/// Legend swatch width and padding, in pixels.
const SWATCH: i32 = 28;
const PAD: i32 = 8;

/// Renders the figure to an SVG document in memory.
///
/// Fails with a [`PlotError`] when the figure has no panels, the panel size is
/// out of bounds, a data range is too wide to represent (e.g. `-1e308..1e308`),
/// or plotters reports a drawing error. Degenerate data (no points, one point,
/// constant values, non-finite values) is drawn, not rejected.
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    if fig.panels.is_empty() {
        return Err(PlotError("figure has no panels".into()));
    }
    if fig.panel_width < MIN_PANEL_WIDTH || fig.panel_height < MIN_PANEL_HEIGHT {
        return Err(PlotError(format!(
            "panel size {}x{} is below the minimum {}x{}",
            fig.panel_width, fig.panel_height, MIN_PANEL_WIDTH, MIN_PANEL_HEIGHT
        )));
    }
    let n = fig.panels.len();
    let cols = fig.columns.clamp(1, n);
    let rows = n.div_ceil(cols);
    let title_h: u32 = if fig.title.is_empty() { 0 } else { 40 };
    let too_big = || PlotError("figure is too large".into());
    let width = u32::try_from(cols)
        .ok()
        .and_then(|c| c.checked_mul(fig.panel_width))
        .filter(|w| *w <= MAX_FIGURE_SIZE)
        .ok_or_else(too_big)?;
    let height = u32::try_from(rows)
        .ok()
        .and_then(|r| r.checked_mul(fig.panel_height))
        .and_then(|h| h.checked_add(title_h))
        .filter(|h| *h <= MAX_FIGURE_SIZE)
        .ok_or_else(too_big)?;

    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err("background"))?;
        let body = if fig.title.is_empty() {
            root.clone()
        } else {
            root.titled(&fig.title, (FONT, FIG_TITLE_FONT))
                .map_err(draw_err("figure title"))?
        };
        let areas = body.split_evenly((rows, cols));
        let in_panel =
            |i: usize| move |e: PlotError| PlotError(format!("panel {}: {}", i + 1, e.0));
        let plans = fig
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| plan_panel(p, fig.panel_width as i32).map_err(in_panel(i)))
            .collect::<Result<Vec<_>, _>>()?;
        let legend_w = plans.iter().map(|p| p.legend_w).max().unwrap_or(0);
        let y_label_area = plans.iter().map(|p| p.y_label_area).max().unwrap_or(40);
        for (i, ((panel, plan), area)) in fig.panels.iter().zip(plans).zip(areas.iter()).enumerate()
        {
            draw_panel(panel, plan, legend_w, y_label_area, area).map_err(in_panel(i))?;
        }
        root.present().map_err(draw_err("finishing the SVG"))?;
    }
    Ok(buf)
}

fn draw_err<E: std::fmt::Display>(what: &'static str) -> impl Fn(E) -> PlotError {
    move |e| PlotError(format!("{what}: {e}"))
}

/// One axis: its range in plotted units and the factor from data to plotted units.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    lo: f64,
    hi: f64,
    /// Plotted value = data value * `scale` (a power of ten, 1 unless the span is tiny).
    scale: f64,
    /// `scale == 10^-exp`; 0 when unscaled.
    exp: i32,
}

impl Axis {
    fn span(&self) -> f64 {
        self.hi - self.lo
    }
    fn mag(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }
    fn desc(&self, label: &str) -> String {
        if self.exp == 0 {
            label.to_string()
        } else if label.is_empty() {
            format!("×1e{}", self.exp)
        } else {
            format!("{label}  [×1e{}]", self.exp)
        }
    }
}

/// Min and max of the finite values; `None` if there are none.
fn finite_bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Turns data bounds into a plottable axis: pads by `pad` of the span on both
/// sides, widens a (near-)zero span, and rescales a tiny span by a power of ten
/// (plotters' tick generator loops for very long on spans near 1e-16).
fn make_axis(bounds: Option<(f64, f64)>, pad: f64, what: &str) -> Result<Axis, PlotError> {
    let (lo, hi) = bounds.unwrap_or((0.0, 1.0));
    let span = hi - lo;
    if !span.is_finite() {
        return Err(PlotError(format!(
            "{what} range {lo:e}..{hi:e} is too wide to plot"
        )));
    }
    let mag = lo.abs().max(hi.abs());
    let (mut lo, mut hi) = if span <= mag * 1e-9 || span < 1e-290 {
        let c = 0.5 * lo + 0.5 * hi;
        let half = if c.abs() > 1e-290 {
            c.abs() * 0.05
        } else {
            1.0
        };
        (c - half, c + half)
    } else {
        let (l, h) = (lo - span * pad, hi + span * pad);
        if l.is_finite() && h.is_finite() {
            (l, h)
        } else {
            (lo, hi)
        }
    };
    let span = hi - lo;
    if !span.is_finite() {
        return Err(PlotError(format!("{what} range is too wide to plot")));
    }
    let mut scale = 1.0;
    let mut exp = 0;
    if span < 1e-12 {
        // span >= ~1e-291 here, so exp is in a safe i32 range.
        exp = span.log10().floor() as i32;
        scale = 10f64.powi(-exp);
        lo *= scale;
        hi *= scale;
    }
    Ok(Axis { lo, hi, scale, exp })
}

/// Tick label for value `v` on an axis with the given span and magnitude.
fn format_tick(v: f64, span: f64, mag: f64) -> String {
    if !v.is_finite() || span.is_nan() || span <= 0.0 {
        return String::new();
    }
    let step = span / 10.0;
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    if !(1e-3..1e6).contains(&mag) {
        let digits = (mag.log10().floor() - step.log10().floor()).clamp(0.0, 10.0) as usize;
        format!("{v:.digits$e}")
    } else {
        let decimals = (-step.log10().floor()).clamp(0.0, 12.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// Estimated pixel width of `text` at the legend / label font size.
fn text_width(text: &str) -> i32 {
    (text.chars().count() as f64 * CHAR_W).ceil() as i32
}

/// Cuts `text` to at most `max_chars` characters, ending in "…" if cut.
fn truncate(text: &str, max_chars: usize) -> String {
    if text.chars().count() <= max_chars {
        text.to_string()
    } else {
        let mut s: String = text.chars().take(max_chars.saturating_sub(1)).collect();
        s.push('…');
        s
    }
}

/// A legend entry: what to draw as the swatch, and the text.
struct LegendEntry {
    label: String,
    color: RGBColor,
    style: LineStyle,
}

/// Assigns vertical-line labels to text rows so they do not overlap.
/// `items` are (pixel x, pixel width, right-aligned?) in x order; returns each
/// item's row (`None`: no room, the label is left out) and the number of rows used.
fn assign_label_rows(items: &[(i32, i32, bool)], max_rows: usize) -> (Vec<Option<usize>>, usize) {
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

/// What a panel needs before drawing: legend entries, axes, and the widths it
/// would like for the legend strip and the y label area.
struct PanelPlan {
    entries: Vec<LegendEntry>,
    xa: Axis,
    ya: Axis,
    legend_w: i32,
    y_label_area: i32,
}

fn plan_panel(panel: &Panel, area_w: i32) -> Result<PanelPlan, PlotError> {
    // ---- legend entries and legend strip width ----
    let mut entries: Vec<LegendEntry> = Vec::new();
    for (i, s) in panel.series.iter().enumerate() {
        if !s.label.is_empty() {
            entries.push(LegendEntry {
                label: s.label.clone(),
                color: PALETTE[i % PALETTE.len()],
                style: s.style,
            });
        }
    }
    for h in &panel.hlines {
        if !h.label.is_empty() && h.y.is_finite() {
            entries.push(LegendEntry {
                label: h.label.clone(),
                color: REF_GREY,
                style: LineStyle::Dashed,
            });
        }
    }
    let legend_w = if entries.is_empty() {
        0
    } else {
        let max_text = entries
            .iter()
            .map(|e| text_width(&e.label))
            .max()
            .unwrap_or(0);
        (max_text + SWATCH + 3 * PAD + MARGIN as i32).min(area_w * 35 / 100)
    };

    // ---- axis ranges ----
    let finite_pts = || {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let xb = finite_bounds(
        finite_pts()
            .map(|p| p.0)
            .chain(panel.vlines.iter().map(|v| v.x)),
    );
    let yb = finite_bounds(
        finite_pts()
            .map(|p| p.1)
            .chain(panel.hlines.iter().map(|h| h.y)),
    );
    let xa = make_axis(xb, 0.0, "x")?;
    let ya = make_axis(yb, 0.05, "y")?;

    let y_tick_chars = [ya.lo, ya.hi, 0.5 * (ya.lo + ya.hi)]
        .iter()
        .map(|v| format_tick(*v, ya.span(), ya.mag()).chars().count())
        .max()
        .unwrap_or(4);
    let y_desc_room = if panel.y_label.is_empty() && ya.exp == 0 {
        8
    } else {
        28
    };
    let y_label_area = (y_tick_chars as i32 * 7 + y_desc_room + 10).clamp(40, 140);
    Ok(PanelPlan {
        entries,
        xa,
        ya,
        legend_w,
        y_label_area,
    })
}

/// Draws one panel; `legend_w` and `y_label_area` are shared by all panels of
/// the figure so that their plotting areas line up.
fn draw_panel(
    panel: &Panel,
    plan: PanelPlan,
    legend_w: i32,
    y_label_area: i32,
    area: &DrawingArea<SVGBackend, Shift>,
) -> Result<(), PlotError> {
    let (area_w, area_h) = area.dim_in_pixel();
    let (area_w, area_h) = (area_w as i32, area_h as i32);
    let PanelPlan {
        entries,
        xa,
        mut ya,
        ..
    } = plan;
    let max_label_chars = ((legend_w - SWATCH - 3 * PAD - MARGIN as i32).max(CHAR_W as i32) as f64
        / CHAR_W)
        .floor() as usize;

    // ---- approximate geometry, for vline-label headroom ----
    let caption_h = if panel.title.is_empty() { 0 } else { 32 };
    let chart_w = area_w - legend_w;
    let plot_w = (chart_w - 2 * MARGIN as i32 - y_label_area).max(1);
    let plot_h = (area_h - 2 * MARGIN as i32 - caption_h - X_LABEL_AREA as i32).max(1);

    let vls: Vec<(&VLine, f64)> = {
        let mut v: Vec<(&VLine, f64)> = panel
            .vlines
            .iter()
            .filter(|v| v.x.is_finite())
            .map(|v| (v, v.x * xa.scale))
            .collect();
        v.sort_by(|a, b| a.1.total_cmp(&b.1));
        v
    };
    let max_vlabel_chars = ((plot_w as f64 * 0.45) / CHAR_W).floor().max(1.0) as usize;
    let vlabels: Vec<String> = vls
        .iter()
        .map(|(v, _)| truncate(&v.label, max_vlabel_chars))
        .collect();
    let items: Vec<(i32, i32, bool)> = vls
        .iter()
        .zip(vlabels.iter())
        .map(|((_, x), label)| {
            let px = ((x - xa.lo) / xa.span() * plot_w as f64).round() as i32;
            let w = text_width(label);
            (px, w, px + w + 6 > plot_w)
        })
        .collect();
    let labelled: Vec<(i32, i32, bool)> = items
        .iter()
        .zip(vlabels.iter())
        .filter(|(_, l)| !l.is_empty())
        .map(|(it, _)| *it)
        .collect();
    let (label_rows, n_rows) = assign_label_rows(&labelled, 3);
    if n_rows > 0 {
        let headroom = n_rows as i32 * VLABEL_ROW_H + 6;
        if plot_h > headroom + 40 {
            let extra = ya.span() * headroom as f64 / (plot_h - headroom) as f64;
            if (ya.hi + extra).is_finite() {
                ya.hi += extra;
            }
        }
    }

    // ---- chart ----
    let (chart_area, legend_area) = if legend_w > 0 {
        let (a, b) = area.split_horizontally(chart_w);
        (a, Some(b))
    } else {
        (area.clone(), None)
    };
    let mut builder = ChartBuilder::on(&chart_area);
    builder
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(y_label_area as u32);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, (FONT, CAPTION_FONT));
    }
    let mut chart = builder
        .build_cartesian_2d(xa.lo..xa.hi, ya.lo..ya.hi)
        .map_err(draw_err("building chart"))?;

    let (xs, xm, ys, ym) = (xa.span(), xa.mag(), ya.span(), ya.mag());
    let x_fmt = move |v: &f64| format_tick(*v, xs, xm);
    let y_fmt = move |v: &f64| format_tick(*v, ys, ym);
    let x_desc = xa.desc(&panel.x_label);
    let y_desc = ya.desc(&panel.y_label);
    chart
        .configure_mesh()
        .x_labels(8)
        .y_labels(6)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, TICK_FONT))
        .axis_desc_style((FONT, DESC_FONT))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(242, 242, 242))
        .draw()
        .map_err(draw_err("drawing axes"))?;

    // ---- reference lines ----
    for (_, x) in &vls {
        chart
            .draw_series(LineSeries::new(
                [(*x, ya.lo), (*x, ya.hi)],
                REF_GREY.stroke_width(1),
            ))
            .map_err(draw_err("drawing vertical line"))?;
    }
    for h in panel.hlines.iter().filter(|h| h.y.is_finite()) {
        let y = h.y * ya.scale;
        chart
            .draw_series(DashedLineSeries::new(
                [(xa.lo, y), (xa.hi, y)],
                8,
                5,
                REF_GREY.stroke_width(SERIES_WIDTH),
            ))
            .map_err(draw_err("drawing horizontal line"))?;
    }

    // ---- series ----
    for (i, s) in panel.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        draw_series(&mut chart, s, color, xa.scale, ya.scale)?;
    }

    // ---- vertical-line labels ----
    let label_style = TextStyle::from((FONT, TICK_FONT).into_font()).color(&RGBColor(70, 70, 70));
    let mut row_iter = label_rows.into_iter();
    for (((_, x), label), (_, _, right)) in vls.iter().zip(vlabels.iter()).zip(items.iter()) {
        if label.is_empty() {
            continue;
        }
        let Some(row) = row_iter.next().flatten() else {
            continue;
        };
        let row = row as i32;
        let dy = 3 + row * VLABEL_ROW_H;
        let (dx, hpos) = if *right {
            (-3, HPos::Right)
        } else {
            (3, HPos::Left)
        };
        let style = label_style.pos(Pos::new(hpos, VPos::Top));
        let elem = EmptyElement::at((*x, ya.hi)) + Text::new(label.clone(), (dx, dy), style);
        chart
            .draw_series(std::iter::once(elem))
            .map_err(draw_err("drawing vertical line label"))?;
    }

    // ---- legend ----
    if let Some(legend_area) = legend_area.filter(|_| !entries.is_empty()) {
        let plot_top = chart.plotting_area().get_base_pixel().1;
        let top = (plot_top - legend_area.get_base_pixel().1).max(0);
        draw_legend(&legend_area, &entries, top, max_label_chars)?;
    }
    Ok(())
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws one series, split into runs of finite points.
fn draw_series(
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
    let line = color.stroke_width(SERIES_WIDTH);
    let dot = color.filled();
    for run in runs.into_iter().filter(|r| !r.is_empty()) {
        if s.style == LineStyle::Markers || run.len() == 1 {
            let r = if s.style == LineStyle::Markers { 3 } else { 2 };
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
                    .draw_series(DashedLineSeries::new(run, 9, 5, line))
                    .map_err(&err)?;
            }
            LineStyle::Dotted => {
                chart
                    .draw_series(DottedLineSeries::new(run, 0, 5, move |c| {
                        Circle::new(c, 1, dot)
                    }))
                    .map_err(&err)?;
            }
        }
    }
    Ok(())
}

/// Draws the legend box at the top of the legend strip.
fn draw_legend(
    area: &DrawingArea<SVGBackend, Shift>,
    entries: &[LegendEntry],
    top: i32,
    max_chars: usize,
) -> Result<(), PlotError> {
    let err = draw_err("drawing legend");
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let left = 4;
    let right = w - MARGIN as i32;
    let top = top.min(h - 1);
    let avail_rows = ((h - top - 2 * MARGIN as i32 - 8) / LEGEND_ROW_H).max(1) as usize;
    let (shown, hidden) = if entries.len() <= avail_rows {
        (entries.len(), 0)
    } else {
        let s = avail_rows.saturating_sub(1);
        (s, entries.len() - s)
    };
    let rows = shown + usize::from(hidden > 0);
    let bottom = top + 8 + rows as i32 * LEGEND_ROW_H;
    area.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        WHITE.filled(),
    ))
    .map_err(&err)?;
    area.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        RGBColor(90, 90, 90).stroke_width(1),
    ))
    .map_err(&err)?;
    let font = TextStyle::from((FONT, LEGEND_FONT).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let x0 = left + 8;
    let x1 = x0 + 24;
    for (i, e) in entries.iter().take(shown).enumerate() {
        let y = top + 4 + i as i32 * LEGEND_ROW_H + LEGEND_ROW_H / 2;
        let line = e.color.stroke_width(SERIES_WIDTH);
        let dot = e.color.filled();
        match e.style {
            LineStyle::Solid => area
                .draw(&PathElement::new(vec![(x0, y), (x1, y)], line))
                .map_err(&err)?,
            LineStyle::Dashed => area
                .draw(&DashedPathElement::new(vec![(x0, y), (x1, y)], 7, 4, line))
                .map_err(&err)?,
            LineStyle::Dotted => area
                .draw(&DottedPathElement::new(
                    vec![(x0, y), (x1, y)],
                    0,
                    5,
                    move |c| Circle::new(c, 1, dot),
                ))
                .map_err(&err)?,
            LineStyle::Markers => area
                .draw(&Circle::new(((x0 + x1) / 2, y), 3, dot))
                .map_err(&err)?,
        }
        area.draw(&Text::new(
            truncate(&e.label, max_chars),
            (x1 + 8, y),
            font.clone(),
        ))
        .map_err(&err)?;
    }
    if hidden > 0 {
        let y = top + 4 + shown as i32 * LEGEND_ROW_H + LEGEND_ROW_H / 2;
        area.draw(&Text::new(
            format!("… {hidden} more"),
            (x0, y),
            font.clone(),
        ))
        .map_err(&err)?;
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn wave(f: fn(f64) -> f64) -> Vec<(f64, f64)> {
        (0..=200)
            .map(|i| i as f64 * 0.05)
            .map(|t| (t, f(t)))
            .collect()
    }

    fn one_series(points: Vec<(f64, f64)>, style: LineStyle) -> Figure {
        Figure::new("t").panel(Panel {
            title: "p".into(),
            series: vec![Series::new("s", points, style)],
            ..Panel::default()
        })
    }

    fn example() -> Figure {
        Figure::new("Tether length law")
            .panel(Panel {
                title: "Trig & friends".into(),
                x_label: "time [s]".into(),
                y_label: "value [-]".into(),
                series: vec![
                    Series::new("sine", wave(f64::sin), LineStyle::Solid),
                    Series::new("cosine", wave(f64::cos), LineStyle::Dashed),
                    Series::new(
                        "0.5 sin(2t)",
                        wave(|t| 0.5 * (2.0 * t).sin()),
                        LineStyle::Dotted,
                    ),
                    Series::new(
                        "samples",
                        wave(f64::sin).into_iter().step_by(10).collect(),
                        LineStyle::Markers,
                    ),
                ],
                hlines: vec![HLine {
                    label: "T_min = 0.8".into(),
                    y: 0.8,
                }],
                vlines: vec![
                    VLine {
                        label: "release 2.0 s".into(),
                        x: 2.0,
                    },
                    VLine {
                        label: "collision 9.9 s".into(),
                        x: 9.9,
                    },
                ],
            })
            .panel(Panel {
                title: "Tension".into(),
                x_label: "time [s]".into(),
                y_label: "T [N]".into(),
                series: vec![Series::new(
                    "tension",
                    wave(|t| 1e4 * (1.0 + t.cos())),
                    LineStyle::Solid,
                )],
                hlines: vec![HLine {
                    label: "T_max".into(),
                    y: 2.1e4,
                }],
                vlines: vec![],
            })
    }

    #[test]
    fn two_panels_render() {
        let fig = Figure::new("Waves")
            .panel(Panel {
                title: "Sine panel".into(),
                x_label: "t".into(),
                y_label: "y".into(),
                series: vec![Series::new("sine curve", wave(f64::sin), LineStyle::Solid)],
                ..Panel::default()
            })
            .panel(Panel {
                title: "Cosine panel".into(),
                series: vec![Series::new(
                    "cosine curve",
                    wave(f64::cos),
                    LineStyle::Dashed,
                )],
                ..Panel::default()
            });
        let svg = render_svg(&fig).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..50]);
        for s in [
            "sine curve",
            "cosine curve",
            "Sine panel",
            "Cosine panel",
            "Waves",
        ] {
            assert!(svg.contains(s), "missing {s}");
        }
        assert!(svg.contains("sans-serif"));
        assert!(svg.trim_end().ends_with("</svg>"));
    }

    #[test]
    fn example_svg_written() {
        let svg = render_svg(&example()).unwrap();
        assert!(svg.contains("Trig &amp; friends"));
        assert!(svg.contains("collision 9.9 s"));
        assert!(svg.contains("T_min = 0.8"));
        // Set PLOT_EXAMPLE_SVG=/some/path.svg to keep the picture for a look.
        if let Ok(path) = std::env::var("PLOT_EXAMPLE_SVG") {
            std::fs::write(path, svg).unwrap();
        }
    }

    #[test]
    fn zero_panels_is_error() {
        assert!(render_svg(&Figure::new("empty")).is_err());
    }

    #[test]
    fn bad_sizes_are_errors() {
        let mut f = one_series(vec![(0.0, 1.0), (1.0, 2.0)], LineStyle::Solid);
        f.panel_width = 0;
        assert!(render_svg(&f).is_err());
        f.panel_width = 800;
        f.panel_height = 10;
        assert!(render_svg(&f).is_err());
        f.panel_height = u32::MAX;
        assert!(render_svg(&f).is_err());
        f.panel_height = 320;
        f.columns = 0;
        assert!(render_svg(&f).is_ok());
        f.columns = usize::MAX;
        assert!(render_svg(&f).is_ok());
    }

    #[test]
    fn degenerate_inputs_never_panic() {
        let nan = f64::NAN;
        let inf = f64::INFINITY;
        let cases: Vec<Vec<(f64, f64)>> = vec![
            vec![],
            vec![(1.0, 2.0)],
            vec![(nan, nan)],
            vec![(nan, 1.0), (2.0, inf), (-inf, 3.0)],
            vec![(0.0, 5.0), (1.0, 5.0), (2.0, 5.0)],
            vec![(3.0, 0.0), (3.0, 1.0)],
            vec![(0.0, 0.0), (0.0, 0.0)],
            vec![(0.0, 1.0), (1.0, nan), (2.0, 3.0), (3.0, 4.0)],
            vec![(0.0, 1e10), (1.0, 1e10 + 1e-3)],
            vec![(0.0, 1e10), (1.0, 1e10 + 1e-6)],
            vec![(0.0, 1.0), (1.0, 1.0 + 1e-12)],
            vec![(0.0, 0.0), (1.0, 1e-280)],
            vec![(0.0, 0.0), (1.0, 1e-12)],
            vec![(0.0, 1e-310), (1.0, 1e-310)],
            vec![(0.0, -8e307), (1.0, 8e307)],
            vec![(-1e300, 0.0), (1e300, 1.0)],
            vec![(0.0, f64::MIN_POSITIVE), (f64::MIN_POSITIVE, 0.0)],
            vec![(1e9, 1.0), (1e9 + 1.0, 2.0)],
        ];
        for pts in cases {
            for style in [
                LineStyle::Solid,
                LineStyle::Dashed,
                LineStyle::Dotted,
                LineStyle::Markers,
            ] {
                let r = render_svg(&one_series(pts.clone(), style));
                if let Ok(svg) = r {
                    assert!(svg.starts_with("<svg"));
                }
            }
        }
    }

    #[test]
    fn too_wide_range_is_error() {
        let f = one_series(vec![(0.0, -1e308), (1.0, 1e308)], LineStyle::Solid);
        assert!(render_svg(&f).is_err());
        let f = one_series(vec![(-f64::MAX, 0.0), (f64::MAX, 1.0)], LineStyle::Solid);
        assert!(render_svg(&f).is_err());
    }

    #[test]
    fn odd_panels_never_panic() {
        let crowded = Panel {
            series: (0..40)
                .map(|i| {
                    Series::new(
                        format!("series number {i}"),
                        wave(f64::sin),
                        LineStyle::Solid,
                    )
                })
                .collect(),
            hlines: vec![
                HLine {
                    label: "".into(),
                    y: 0.0,
                },
                HLine {
                    label: "nan".into(),
                    y: f64::NAN,
                },
            ],
            vlines: (0..20)
                .map(|i| VLine {
                    label: format!("event {i} with a long name"),
                    x: i as f64 * 0.1,
                })
                .chain([VLine {
                    label: "inf".into(),
                    x: f64::INFINITY,
                }])
                .collect(),
            ..Panel::default()
        };
        let only_refs = Panel {
            hlines: vec![HLine {
                label: "h".into(),
                y: 1.0,
            }],
            vlines: vec![VLine {
                label: "v".into(),
                x: -1.0,
            }],
            ..Panel::default()
        };
        let long_label = Panel {
            series: vec![Series::new(
                "x".repeat(500),
                vec![(0.0, 0.0), (1.0, 1.0)],
                LineStyle::Dotted,
            )],
            vlines: vec![VLine {
                label: "y".repeat(500),
                x: 1.0,
            }],
            ..Panel::default()
        };
        let mut f = Figure::new("")
            .panel(Panel::default())
            .panel(crowded)
            .panel(only_refs)
            .panel(long_label);
        f.columns = 3;
        for (w, h) in [
            (MIN_PANEL_WIDTH, MIN_PANEL_HEIGHT),
            (800, 320),
            (3000, 2000),
        ] {
            f.panel_width = w;
            f.panel_height = h;
            let svg = render_svg(&f).unwrap();
            assert!(svg.starts_with("<svg"));
        }
    }

    #[test]
    fn tick_format() {
        assert_eq!(format_tick(0.5, 2.0, 1.0), "0.5");
        assert_eq!(format_tick(-1e-17, 2.0, 1.0), "0.0");
        assert_eq!(format_tick(20000.0, 2e4, 2e4), "20000");
        assert_eq!(format_tick(1.5e6, 2e6, 2e6), "1.5e6");
        assert_eq!(format_tick(f64::NAN, 1.0, 1.0), "");
    }
}
