//! SVG figures: stacked panels of line series, drawn with plotters' SVG backend.
//!
//! A [`Figure`] holds one or more [`Panel`]s, tiled `columns` wide (1 = stacked
//! vertically). Each panel has its own axes, any number of [`Series`], optional
//! horizontal ([`HLine`]) and vertical ([`VLine`]) reference lines, shaded
//! intervals ([`Span`]), labelled points ([`Marker`]) and legend notes.
//! [`render_svg`] turns the figure into an SVG document held in a `String`.
//!
//! Layout notes:
//! - The drawing is made at [`SCALE`] times the nominal size and the root
//!   `<svg>` gets the nominal `width`/`height` with a `viewBox` of the fine size,
//!   so curves are not drawn as 1-px stairs (the SVG backend writes integer
//!   coordinates). Strokes and fonts are scaled with it.
//! - The legend sits in a strip to the right of each panel's plotting area,
//!   top-aligned with it, so it never covers data. The strip is sized to its
//!   text; an entry wider than the strip's cap (32 % of the panel) is wrapped
//!   onto several lines, never cut. Series, horizontal lines and spans with an
//!   empty label are left out of the legend; a panel with nothing to list gets
//!   no legend strip at all.
//! - Legend width and y-label-area width are shared by all panels, so the
//!   plotting areas of stacked panels line up (same x pixel for the same x).
//! - Labels inside the plot (vertical-line labels at the top of the plot,
//!   marker labels next to their marker, unless the marker asks for the legend) are placed where they fit inside the
//!   plotting area without overlapping another label or marker; a label that
//!   fits nowhere is listed in the legend instead. Text widths are estimated
//!   from the font size ([`text_width`]), on the generous side.
//! - Horizontal lines are drawn in distinct styles in order: grey dashed, orange
//!   dotted, purple long-dashed (then repeating), each listed in the legend.
//! - Axis ranges come from the finite data plus reference lines and markers; y
//!   is padded by 5 %, x by 3 % when the panel draws point markers (so markers
//!   at the ends are whole) and not at all otherwise; a constant axis is widened
//!   by ±5 % of its value (±1 around zero). An axis whose span is below 1e-12 is
//!   drawn scaled, with `[×1e-k]` appended to its description.
//! - Series colours cycle through a fixed 10-colour palette (black, blue, red,
//!   green, magenta, orange, teal, brown, purple, olive) in series order, unless
//!   a series names its palette colour ([`Series::color`]).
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
    /// Palette index of the colour (taken modulo the palette's length); `None`:
    /// the series' position in the panel.
    pub color: Option<usize>,
}

impl Series {
    /// A series with the given label, points and style, coloured by its position.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: LineStyle) -> Self {
        Self {
            label: label.into(),
            points,
            style,
            color: None,
        }
    }

    /// The same series drawn in palette colour `index` (builder style).
    pub fn with_color(mut self, index: usize) -> Self {
        self.color = Some(index);
        self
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
    /// Text written at the top of the line where it fits (else in the legend); may be empty.
    pub label: String,
    /// Position of the line, in data units. A non-finite value is ignored.
    pub x: f64,
}

/// A shaded interval of x (e.g. a slack interval of the tether), drawn the full height of
/// the plot in a light tint of a palette colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Legend text (listed once per distinct label); empty for none.
    pub label: String,
    /// Start of the interval, in data units.
    pub start: f64,
    /// End of the interval, in data units. An interval with a non-finite end is ignored.
    pub end: f64,
    /// Palette index of the tint.
    pub color: usize,
}

/// A labelled point (e.g. the peak tension "peak 7012 N at 12.52 s").
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Text written next to the point where it fits (else in the legend); may be empty.
    pub label: String,
    /// Position, in data units. A marker with a non-finite coordinate is ignored.
    pub x: f64,
    /// Position, in data units.
    pub y: f64,
    /// Palette index of the marker's colour.
    pub color: usize,
    /// List the label in the legend (after a ring in the marker's colour) instead of writing it
    /// next to the point: for a label that stands for several points, or crowded panels.
    pub in_legend: bool,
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
    /// Horizontal reference lines (each in its own style, listed in the legend).
    pub hlines: Vec<HLine>,
    /// Vertical reference lines (thin grey, labelled at the top).
    pub vlines: Vec<VLine>,
    /// Shaded intervals of x, drawn under the data.
    pub spans: Vec<Span>,
    /// Labelled points, drawn over the data.
    pub markers: Vec<Marker>,
    /// Extra lines of text at the end of the legend (e.g. a list of event times).
    pub notes: Vec<String>,
}

/// A figure: panels stacked vertically (a `columns` field lets them tile in a grid: 1 = stacked).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title over the whole figure; empty for none. Wrapped when wider than the figure.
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
/// Factor between the drawing's resolution and the nominal size: the SVG's `viewBox` is
/// `SCALE` times its `width` and `height`.
pub const SCALE: i32 = 8;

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
/// Styles of horizontal lines in order: colour, dash length, gap (nominal px).
const REF_STYLES: [(RGBColor, f64, f64); 3] = [
    (RGBColor(110, 110, 110), 8.0, 5.0),
    (RGBColor(215, 100, 0), 2.0, 3.0),
    (RGBColor(120, 50, 170), 14.0, 4.0),
];
const VLINE_GREY: RGBColor = RGBColor(130, 130, 130);
const FONT: &str = "sans-serif";
// Font sizes in nominal CSS pixels (the `font-size` the viewer sees, divided by SCALE).
const LEGEND_FONT: f64 = 12.0;
const TICK_FONT: f64 = 11.5;
const LABEL_FONT: f64 = 11.0;
const DESC_FONT: f64 = 13.0;
const CAPTION_FONT: f64 = 15.0;
const FIG_TITLE_FONT: f64 = 18.0;
/// Estimated width of one character, in ems (generous for common sans-serif fonts).
pub const CHAR_EM: f64 = 0.62;
/// Height of a line of text, in ems.
const LINE_EM: f64 = 1.25;
const MARGIN: f64 = 10.0;
const X_LABEL_AREA: f64 = 45.0;
const SERIES_WIDTH: f64 = 1.6;
/// Legend swatch width and padding, nominal pixels.
const SWATCH: f64 = 26.0;
const PAD: f64 = 8.0;
/// Radius of a [`Marker`], nominal pixels.
const MARKER_R: f64 = 4.5;

/// Nominal pixels to drawing pixels.
fn k(v: f64) -> i32 {
    (v * f64::from(SCALE)).round() as i32
}

/// A stroke width in drawing pixels (at least 1).
fn kw(v: f64) -> u32 {
    k(v).max(1) as u32
}

/// A plotters font of `px` nominal CSS pixels (the SVG backend writes size / 1.24).
fn font(px: f64) -> FontDesc<'static> {
    (FONT, px * 1.24 * f64::from(SCALE)).into_font()
}

/// Estimated width of `text` in nominal pixels at a font size of `px` nominal pixels.
pub fn text_width(text: &str, px: f64) -> f64 {
    text.chars().count() as f64 * CHAR_EM * px
}

/// Splits `text` into lines at most `max_w` nominal pixels wide at font size `px`: at spaces
/// where it can, inside a word only when the word alone is too wide. Nothing is dropped.
fn wrap(text: &str, max_w: f64, px: f64) -> Vec<String> {
    let max_chars = ((max_w / (CHAR_EM * px)).floor() as usize).max(4);
    let mut lines = Vec::new();
    let mut cur = String::new();
    for word in text.split(' ') {
        let mut word: Vec<char> = word.chars().collect();
        let cur_len = cur.chars().count();
        if !cur.is_empty() && cur_len + 1 + word.len() <= max_chars {
            cur.push(' ');
            cur.extend(word.iter());
            continue;
        }
        if !cur.is_empty() {
            lines.push(std::mem::take(&mut cur));
        }
        while word.len() > max_chars {
            lines.push(word.drain(..max_chars).collect());
        }
        cur = word.into_iter().collect();
    }
    if !cur.is_empty() || lines.is_empty() {
        lines.push(cur);
    }
    lines
}

/// An axis-aligned box in drawing pixels: `x0 <= x < x1`, `y0 <= y < y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BBox {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

impl BBox {
    fn overlaps(&self, o: &BBox) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    fn inside(&self, o: &BBox) -> bool {
        self.x0 >= o.x0 && self.x1 <= o.x1 && self.y0 >= o.y0 && self.y1 <= o.y1
    }
}

/// Renders the figure to an SVG document in memory.
///
/// The root `<svg>` has the nominal size (`columns × panel_width` by `rows × panel_height`
/// plus the title) and a `viewBox` [`SCALE`] times finer.
///
/// Fails with a [`PlotError`] when the figure has no panels, the panel size is
/// out of bounds, a data range is too wide to represent (e.g. `-1e308..1e308`),
/// or plotters reports a drawing error. Degenerate data (no points, one point,
/// constant values, non-finite values) is drawn, not rejected.
///
/// ```ignore
/// // (the binary crate's doc examples are not compiled: see `tests` below for runs)
/// let fig = Figure::new("Waves").panel(Panel {
///     series: vec![Series::new("sine", vec![(0.0, 0.0), (1.0, 0.84)], LineStyle::Solid)],
///     ..Panel::default()
/// });
/// assert!(render_svg(&fig)?.starts_with("<svg"));
/// ```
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
    let too_big = || PlotError("figure is too large".into());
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
        let in_panel =
            |i: usize| move |e: PlotError| PlotError(format!("panel {}: {}", i + 1, e.0));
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

/// What a legend entry shows before its text.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Swatch {
    /// A short line in a series' colour and style.
    Line(RGBColor, LineStyle),
    /// A short line in the style of the horizontal line with this index.
    Ref(usize),
    /// A tinted block (a [`Span`]).
    Block(RGBColor),
    /// A marker ring (a [`Marker`] whose label did not fit in the plot).
    Point(RGBColor),
    /// Nothing (a note).
    Blank,
}

/// A legend entry: what to draw as the swatch, and the text.
#[derive(Debug, Clone, PartialEq)]
struct LegendEntry {
    label: String,
    swatch: Swatch,
}

/// Assigns vertical-line labels to text rows so they do not overlap.
/// `items` are (pixel x, pixel width, right-aligned?) in x order; returns each
/// item's row (`None`: no room in `max_rows` rows) and the number of rows used.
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

fn series_color(i: usize, s: &Series) -> RGBColor {
    PALETTE[s.color.unwrap_or(i) % PALETTE.len()]
}

fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// The colour a [`Span`] is tinted with: its palette colour, black shown as mid grey.
fn tint(i: usize) -> RGBColor {
    match palette(i) {
        RGBColor(0, 0, 0) => RGBColor(110, 110, 110),
        c => c,
    }
}

/// What a panel needs before drawing: legend entries, axes, and the widths it
/// would like for the legend strip and the y label area (nominal pixels).
struct PanelPlan {
    entries: Vec<LegendEntry>,
    xa: Axis,
    ya: Axis,
    legend_w: f64,
    y_label_area: f64,
}

fn plan_panel(panel: &Panel, area_w: f64) -> Result<PanelPlan, PlotError> {
    // ---- legend entries and legend strip width ----
    let mut entries: Vec<LegendEntry> = Vec::new();
    for (i, s) in panel.series.iter().enumerate() {
        if !s.label.is_empty() {
            entries.push(LegendEntry {
                label: s.label.clone(),
                swatch: Swatch::Line(series_color(i, s), s.style),
            });
        }
    }
    for (i, h) in panel.hlines.iter().filter(|h| h.y.is_finite()).enumerate() {
        if !h.label.is_empty() {
            entries.push(LegendEntry {
                label: h.label.clone(),
                swatch: Swatch::Ref(i),
            });
        }
    }
    for s in panel
        .spans
        .iter()
        .filter(|s| s.start.is_finite() && s.end.is_finite())
    {
        if !s.label.is_empty() && !entries.iter().any(|e| e.label == s.label) {
            entries.push(LegendEntry {
                label: s.label.clone(),
                swatch: Swatch::Block(tint(s.color)),
            });
        }
    }
    // Markers whose label goes to the legend (listed in order, once per distinct label).
    for m in panel
        .markers
        .iter()
        .filter(|m| m.in_legend && !m.label.is_empty() && m.x.is_finite() && m.y.is_finite())
    {
        entries.push(LegendEntry {
            label: m.label.clone(),
            swatch: Swatch::Point(palette(m.color)),
        });
    }
    for n in &panel.notes {
        entries.push(LegendEntry {
            label: n.clone(),
            swatch: Swatch::Blank,
        });
    }
    // In-plot labels may end up in the legend: leave room for them too.
    let spill = panel
        .vlines
        .iter()
        .map(|v| &v.label)
        .chain(panel.markers.iter().map(|m| &m.label))
        .filter(|l| !l.is_empty());
    // (a panel whose legend would hold only those gets a narrow strip, wrapped as needed)
    let widest = entries
        .iter()
        .map(|e| text_width(&e.label, LEGEND_FONT))
        .fold(0.0, f64::max);
    let legend_w = if entries.is_empty() && spill.count() == 0 {
        0.0
    } else {
        (widest.max(120.0) + SWATCH + 3.0 * PAD + MARGIN).min(area_w * 0.32)
    };

    // ---- axis ranges ----
    let finite_pts = || {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .chain(
                panel
                    .markers
                    .iter()
                    .map(|m| (m.x, m.y))
                    .collect::<Vec<_>>()
                    .iter(),
            )
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .copied()
            .collect::<Vec<_>>()
    };
    let pts = finite_pts();
    let xb = finite_bounds(
        pts.iter()
            .map(|p| p.0)
            .chain(panel.vlines.iter().map(|v| v.x)),
    );
    let yb = finite_bounds(
        pts.iter()
            .map(|p| p.1)
            .chain(panel.hlines.iter().map(|h| h.y)),
    );
    let has_markers = panel.series.iter().any(|s| s.style == LineStyle::Markers);
    let xa = make_axis(xb, if has_markers { 0.03 } else { 0.0 }, "x")?;
    let ya = make_axis(yb, 0.05, "y")?;

    let y_tick_chars = [ya.lo, ya.hi, 0.5 * (ya.lo + ya.hi)]
        .iter()
        .map(|v| format_tick(*v, ya.span(), ya.mag()).chars().count())
        .max()
        .unwrap_or(4);
    let y_desc_room = if panel.y_label.is_empty() && ya.exp == 0 {
        8.0
    } else {
        LINE_EM * DESC_FONT + 10.0
    };
    let y_label_area =
        (y_tick_chars as f64 * CHAR_EM * TICK_FONT + y_desc_room + 12.0).clamp(40.0, 140.0);
    Ok(PanelPlan {
        entries,
        xa,
        ya,
        legend_w,
        y_label_area,
    })
}

/// Draws one panel; `legend_w` and `y_label_area` (nominal pixels) are shared by
/// all panels of the figure so that their plotting areas line up.
fn draw_panel(
    panel: &Panel,
    plan: PanelPlan,
    legend_w: f64,
    y_label_area: f64,
    area: &DrawingArea<SVGBackend, Shift>,
) -> Result<(), PlotError> {
    let (area_w, area_h) = area.dim_in_pixel();
    let (area_w, area_h) = (
        f64::from(area_w) / f64::from(SCALE),
        f64::from(area_h) / f64::from(SCALE),
    );
    let PanelPlan {
        mut entries,
        xa,
        mut ya,
        ..
    } = plan;

    // ---- approximate geometry (nominal pixels), for vline-label headroom ----
    let caption_h = if panel.title.is_empty() {
        0.0
    } else {
        LINE_EM * CAPTION_FONT + 12.0
    };
    let chart_w = area_w - legend_w;
    let plot_w = (chart_w - 2.0 * MARGIN - y_label_area).max(1.0);
    let plot_h = (area_h - 2.0 * MARGIN - caption_h - X_LABEL_AREA).max(1.0);
    let label_row_h = LINE_EM * LABEL_FONT;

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
        let headroom = n_rows as f64 * label_row_h + 8.0;
        if plot_h > headroom + 40.0 {
            let extra = ya.span() * headroom / (plot_h - headroom);
            if (ya.hi + extra).is_finite() {
                ya.hi += extra;
            }
        }
    }

    // ---- chart ----
    let (chart_area, legend_area) = if legend_w > 0.0 {
        let (a, b) = area.split_horizontally(k(chart_w));
        (a, Some(b))
    } else {
        (area.clone(), None)
    };
    let mut builder = ChartBuilder::on(&chart_area);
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
        .label_style(font(TICK_FONT))
        .axis_desc_style(font(DESC_FONT))
        .bold_line_style(RGBColor(215, 215, 215).stroke_width(kw(0.8)))
        .light_line_style(RGBColor(242, 242, 242).stroke_width(kw(0.8)))
        .axis_style(RGBColor(60, 60, 60).stroke_width(kw(1.0)))
        .set_all_tick_mark_size(k(4.0))
        .draw()
        .map_err(draw_err("drawing axes"))?;

    // ---- shaded spans ----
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

    // ---- reference lines ----
    for (_, x) in &vls {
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

    // ---- series ----
    for (i, s) in panel.series.iter().enumerate() {
        draw_series(&mut chart, s, series_color(i, s), xa.scale, ya.scale)?;
    }

    // ---- markers ----
    let markers: Vec<(&Marker, (i32, i32))> = panel
        .markers
        .iter()
        .filter(|m| m.x.is_finite() && m.y.is_finite())
        .map(|m| (m, chart.backend_coord(&(m.x * xa.scale, m.y * ya.scale))))
        .collect();
    let base = area.get_base_pixel();
    let rel = |(x, y): (i32, i32)| (x - base.0, y - base.1);
    let r = k(MARKER_R);
    let mut taken: Vec<BBox> = markers
        .iter()
        .map(|(_, (x, y))| BBox {
            x0: x - r - k(1.0),
            y0: y - r - k(1.0),
            x1: x + r + k(1.0),
            y1: y + r + k(1.0),
        })
        .collect();
    let err = draw_err("drawing marker");
    for (m, p) in &markers {
        let c = palette(m.color);
        area.draw(&Circle::new(rel(*p), r, WHITE.filled()))
            .map_err(&err)?;
        area.draw(&Circle::new(rel(*p), r, c.stroke_width(kw(1.6))))
            .map_err(&err)?;
        area.draw(&Circle::new(rel(*p), k(1.5), c.filled()))
            .map_err(&err)?;
    }

    // ---- in-plot labels: vertical lines, then markers ----
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let plot = BBox {
        x0: xr.start,
        y0: yr.start,
        x1: xr.end,
        y1: yr.end,
    };
    let label_style = TextStyle::from(font(LABEL_FONT))
        .color(&RGBColor(50, 50, 50))
        .pos(Pos::new(HPos::Left, VPos::Top));
    let row_h = k(label_row_h);
    let pad = k(2.0);
    let fits = |b: &BBox, taken: &[BBox]| b.inside(&plot) && !taken.iter().any(|t| t.overlaps(b));
    let mut texts: Vec<(String, BBox)> = Vec::new();
    for (v, x) in vls.iter().filter(|(v, _)| !v.label.is_empty()) {
        let px = chart.backend_coord(&(*x, ya.hi)).0;
        let w = k(text_width(&v.label, LABEL_FONT)) + 2 * pad;
        let spot = (0..3)
            .flat_map(|row| {
                let y = plot.y0 + k(3.0) + row * row_h;
                [(px + k(3.0), y), (px - k(3.0) - w, y)]
            })
            .map(|(x0, y0)| BBox {
                x0,
                y0,
                x1: x0 + w,
                y1: y0 + row_h,
            })
            .find(|b| fits(b, &taken));
        match spot {
            Some(b) => {
                taken.push(b);
                texts.push((v.label.clone(), b));
            }
            None => entries.push(LegendEntry {
                label: v.label.clone(),
                swatch: Swatch::Blank,
            }),
        }
    }
    let gap = r + k(3.0);
    for (m, (mx, my)) in markers
        .iter()
        .filter(|(m, _)| !m.in_legend && !m.label.is_empty())
    {
        let w = k(text_width(&m.label, LABEL_FONT)) + 2 * pad;
        let spot = (0..12)
            .flat_map(|step| {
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
            })
            .find(|b| fits(b, &taken));
        match spot {
            Some(b) => {
                taken.push(b);
                // A leader line when the label had to move away from its marker.
                let near_y = if b.y1 <= *my { b.y1 } else { b.y0 };
                let near_x = if b.x0 >= *mx { b.x0 } else { b.x1 };
                if (near_y - my).abs() > gap + row_h / 2 {
                    area.draw(&PathElement::new(
                        vec![rel((*mx, *my)), rel((near_x, near_y))],
                        palette(m.color).mix(0.6).stroke_width(kw(0.8)),
                    ))
                    .map_err(draw_err("drawing label leader"))?;
                }
                texts.push((m.label.clone(), b));
            }
            None => entries.push(LegendEntry {
                label: m.label.clone(),
                swatch: Swatch::Point(palette(m.color)),
            }),
        }
    }
    let err = draw_err("drawing label");
    for (text, b) in texts {
        // The background covers the text's likely width, not the generous estimate.
        let likely = k(text.chars().count() as f64 * 0.56 * LABEL_FONT) + 2 * pad;
        area.draw(&Rectangle::new(
            [rel((b.x0, b.y0)), rel(((b.x0 + likely).min(b.x1), b.y1))],
            WHITE.mix(0.65).filled(),
        ))
        .map_err(&err)?;
        area.draw(&Text::new(
            text,
            rel((b.x0 + pad, b.y0 + k(1.0))),
            label_style.clone(),
        ))
        .map_err(&err)?;
    }

    // ---- legend ----
    if let Some(legend_area) = legend_area.filter(|_| !entries.is_empty()) {
        let top = (plot.y0 - legend_area.get_base_pixel().1).max(0);
        draw_legend(&legend_area, &entries, top, legend_w)?;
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

/// Draws the legend box at the top of the legend strip, `legend_w` nominal pixels wide;
/// entries wider than the box are wrapped.
fn draw_legend(
    area: &DrawingArea<SVGBackend, Shift>,
    entries: &[LegendEntry],
    top: i32,
    legend_w: f64,
) -> Result<(), PlotError> {
    let err = draw_err("drawing legend");
    let (_, h) = area.dim_in_pixel();
    let h = h as i32;
    let left = k(4.0);
    let right = k(legend_w - MARGIN);
    let top = top.min(h - 1);
    let row_h = k(LINE_EM * LEGEND_FONT + 1.5);
    let text_w = (legend_w - SWATCH - 3.0 * PAD - MARGIN).max(1.0);
    let wrapped: Vec<(Vec<String>, Swatch)> = entries
        .iter()
        .map(|e| {
            let lines = match e.swatch {
                Swatch::Blank => wrap(&e.label, text_w + SWATCH + PAD, LEGEND_FONT),
                _ => wrap(&e.label, text_w, LEGEND_FONT),
            };
            (lines, e.swatch)
        })
        .collect();
    let avail_rows = ((h - top - k(2.0 * MARGIN + 8.0)) / row_h).max(1) as usize;
    let total: usize = wrapped.iter().map(|(l, _)| l.len()).sum();
    let mut shown = wrapped.len();
    if total > avail_rows {
        // Keep whole entries that fit, and one row saying how many are left out.
        let mut used = 0;
        shown = 0;
        for (lines, _) in &wrapped {
            if used + lines.len() + 1 > avail_rows {
                break;
            }
            used += lines.len();
            shown += 1;
        }
    }
    let hidden = wrapped.len() - shown;
    // The box fits its widest line (the strip is shared with the other panels).
    let widest = wrapped
        .iter()
        .take(shown)
        .map(|(lines, sw)| {
            let indent = if *sw == Swatch::Blank {
                0.0
            } else {
                SWATCH + PAD
            };
            lines
                .iter()
                .map(|l| indent + text_width(l, LEGEND_FONT))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    let right = right.min(left + k(widest + 2.0 * PAD));
    let rows: usize = wrapped
        .iter()
        .take(shown)
        .map(|(l, _)| l.len())
        .sum::<usize>()
        + usize::from(hidden > 0);
    let bottom = top + k(8.0) + rows as i32 * row_h;
    area.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        WHITE.filled(),
    ))
    .map_err(&err)?;
    area.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        RGBColor(90, 90, 90).stroke_width(kw(0.8)),
    ))
    .map_err(&err)?;
    let font = TextStyle::from(font(LEGEND_FONT))
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let x0 = left + k(PAD);
    let x1 = x0 + k(SWATCH - 4.0);
    let mut row = 0i32;
    for (lines, swatch) in wrapped.iter().take(shown) {
        let y = top + k(4.0) + row * row_h + row_h / 2;
        let text_x = match swatch {
            Swatch::Blank => x0,
            _ => x1 + k(PAD),
        };
        draw_swatch(area, *swatch, x0, x1, y, row_h).map_err(&err)?;
        for (j, line) in lines.iter().enumerate() {
            let yj = y + j as i32 * row_h;
            area.draw(&Text::new(line.clone(), (text_x, yj), font.clone()))
                .map_err(&err)?;
        }
        row += lines.len() as i32;
    }
    if hidden > 0 {
        let y = top + k(4.0) + row * row_h + row_h / 2;
        area.draw(&Text::new(
            format!("(+{hidden} more not shown)"),
            (x0, y),
            font.clone(),
        ))
        .map_err(&err)?;
    }
    Ok(())
}

/// Draws a legend swatch between x0 and x1 at height y.
fn draw_swatch(
    area: &DrawingArea<SVGBackend, Shift>,
    swatch: Swatch,
    x0: i32,
    x1: i32,
    y: i32,
    row_h: i32,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    match swatch {
        Swatch::Line(color, style) => {
            let line = color.stroke_width(kw(SERIES_WIDTH));
            let dot = color.filled();
            match style {
                LineStyle::Solid => area.draw(&PathElement::new(vec![(x0, y), (x1, y)], line)),
                LineStyle::Dashed => area.draw(&DashedPathElement::new(
                    vec![(x0, y), (x1, y)],
                    kw(7.0),
                    kw(4.0),
                    line,
                )),
                LineStyle::Dotted => area.draw(&DottedPathElement::new(
                    vec![(x0, y), (x1, y)],
                    0,
                    kw(4.0),
                    move |c| Circle::new(c, k(1.1), dot),
                )),
                LineStyle::Markers => area.draw(&Circle::new(((x0 + x1) / 2, y), k(3.5), dot)),
            }
        }
        Swatch::Ref(i) => {
            let (color, dash, gap) = REF_STYLES[i % REF_STYLES.len()];
            area.draw(&DashedPathElement::new(
                vec![(x0, y), (x1, y)],
                kw(dash),
                kw(gap),
                color.stroke_width(kw(SERIES_WIDTH)),
            ))
        }
        Swatch::Block(color) => area.draw(&Rectangle::new(
            [(x0, y - row_h * 2 / 5), (x1, y + row_h * 2 / 5)],
            color.mix(0.22).filled(),
        )),
        Swatch::Point(color) => {
            let c = ((x0 + x1) / 2, y);
            area.draw(&Circle::new(c, k(MARKER_R), color.stroke_width(kw(1.6))))?;
            area.draw(&Circle::new(c, k(1.5), color.filled()))
        }
        Swatch::Blank => Ok(()),
    }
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
                ..Panel::default()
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
                ..Panel::default()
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
    fn long_legend_entries_are_wrapped_not_cut() {
        let long = "physical lower bound on the peak tension of the optimal law: 34.61 N";
        let fig = Figure::new("t").panel(Panel {
            series: vec![Series::new("T", wave(f64::sin), LineStyle::Solid)],
            hlines: vec![HLine {
                label: long.into(),
                y: 0.5,
            }],
            ..Panel::default()
        });
        let svg = render_svg(&fig).unwrap();
        assert!(!svg.contains('…'));
        // Every word of the label is written, in order, over one or more lines.
        let texts: Vec<&str> = svg
            .split("<text")
            .skip(1)
            .filter_map(|p| p.split('>').nth(1))
            .map(|b| b.trim_end_matches("</text").trim())
            .collect();
        let joined = texts.join(" ");
        assert!(joined.contains(long), "{joined}");
        assert!(texts
            .iter()
            .all(|t| t.chars().count() < long.chars().count()));
    }

    #[test]
    fn wrap_keeps_every_character() {
        for text in ["", "a", "one two three four five six", &"x".repeat(50)] {
            let lines = wrap(text, 60.0, 12.0);
            assert!(!lines.is_empty());
            assert_eq!(lines.join(" ").replace(' ', ""), text.replace(' ', ""));
            assert!(lines
                .iter()
                .all(|l| l.chars().count() <= (60.0 / (CHAR_EM * 12.0)) as usize));
        }
    }

    #[test]
    fn markers_widen_the_x_range_and_viewbox_is_fine() {
        let f = one_series(vec![(0.0, 1.0), (1.0, 2.0)], LineStyle::Markers);
        let plan = plan_panel(&f.panels[0], 800.0).unwrap();
        assert!(plan.xa.lo < 0.0 && plan.xa.hi > 1.0);
        let svg = render_svg(&f).unwrap();
        let expect = format!(
            "<svg width=\"800\" height=\"{}\" viewBox=\"0 0 {} ",
            svg.split('"').nth(3).unwrap(),
            800 * SCALE
        );
        assert!(svg.starts_with(&expect), "{}", &svg[..80]);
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
