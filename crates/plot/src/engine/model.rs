//! What a figure is made of: panels, series, reference lines, spans, markers; its size limits.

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
