//! The figure engine: stacked panels of line series, drawn with plotters' SVG backend.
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

//!
//! This layer knows nothing of tethers: it takes data series, axes and marks. The figures of
//! the commands (the figures module) are built on it.

mod axis;
mod legend;
mod model;
mod panel;
mod plan;
mod render;
mod series;
mod style;
#[cfg(test)]
mod tests;

// What a figure is made of, and the one call that draws it.
pub use model::{
    Figure, HLine, LineStyle, Marker, Panel, Series, Span, VLine, MAX_FIGURE_SIZE,
    MIN_PANEL_HEIGHT, MIN_PANEL_WIDTH, SCALE,
};
pub use render::render_svg;
// The text-width estimate the layout uses, for callers that size labels the same way.
pub use style::{text_width, CHAR_EM};
