//! The legend strip: entries (swatch and text) wrapped to the strip's width.

use plotters::coord::Shift;
use plotters::element::{DashedPathElement, DottedPathElement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::model::LineStyle;
use super::style::{
    font, k, kw, text_width, wrap, LEGEND_FONT, LINE_EM, MARGIN, MARKER_R, PAD, REF_STYLES,
    SERIES_WIDTH, SWATCH,
};
use crate::error::{draw_err, PlotError};

/// What a legend entry shows before its text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Swatch {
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
pub(crate) struct LegendEntry {
    pub(crate) label: String,
    pub(crate) swatch: Swatch,
}

/// Draws the legend box at the top of the legend strip, `legend_w` nominal pixels wide;
/// entries wider than the box are wrapped.
pub(crate) fn draw_legend(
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
pub(crate) fn draw_swatch(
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
