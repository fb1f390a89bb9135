//! Colours, line styles, fonts and the text measure the layout uses; drawing-pixel helpers.

use plotters::prelude::*;

use super::model::{Series, SCALE};

/// Colours given to series in order (cycled when a panel has more series).
pub(crate) const PALETTE: [RGBColor; 10] = [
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
pub(crate) const REF_STYLES: [(RGBColor, f64, f64); 3] = [
    (RGBColor(110, 110, 110), 8.0, 5.0),
    (RGBColor(215, 100, 0), 2.0, 3.0),
    (RGBColor(120, 50, 170), 14.0, 4.0),
];
pub(crate) const VLINE_GREY: RGBColor = RGBColor(130, 130, 130);
pub(crate) const FONT: &str = "sans-serif";
// Font sizes in nominal CSS pixels (the `font-size` the viewer sees, divided by SCALE).
pub(crate) const LEGEND_FONT: f64 = 12.0;
pub(crate) const TICK_FONT: f64 = 11.5;
pub(crate) const LABEL_FONT: f64 = 11.0;
pub(crate) const DESC_FONT: f64 = 13.0;
pub(crate) const CAPTION_FONT: f64 = 15.0;
pub(crate) const FIG_TITLE_FONT: f64 = 18.0;
/// Estimated width of one character, in ems (generous for common sans-serif fonts).
pub const CHAR_EM: f64 = 0.62;
/// Height of a line of text, in ems.
pub(crate) const LINE_EM: f64 = 1.25;
pub(crate) const MARGIN: f64 = 10.0;
pub(crate) const X_LABEL_AREA: f64 = 45.0;
pub(crate) const SERIES_WIDTH: f64 = 1.6;
/// Legend swatch width and padding, nominal pixels.
pub(crate) const SWATCH: f64 = 26.0;
pub(crate) const PAD: f64 = 8.0;
/// Radius of a [`Marker`], nominal pixels.
pub(crate) const MARKER_R: f64 = 4.5;

/// Nominal pixels to drawing pixels.
pub(crate) fn k(v: f64) -> i32 {
    (v * f64::from(SCALE)).round() as i32
}

/// A stroke width in drawing pixels (at least 1).
pub(crate) fn kw(v: f64) -> u32 {
    k(v).max(1) as u32
}

/// A plotters font of `px` nominal CSS pixels (the SVG backend writes size / 1.24).
pub(crate) fn font(px: f64) -> FontDesc<'static> {
    (FONT, px * 1.24 * f64::from(SCALE)).into_font()
}

/// Estimated width of `text` in nominal pixels at a font size of `px` nominal pixels.
pub fn text_width(text: &str, px: f64) -> f64 {
    text.chars().count() as f64 * CHAR_EM * px
}

/// Splits `text` into lines at most `max_w` nominal pixels wide at font size `px`: at spaces
/// where it can, inside a word only when the word alone is too wide. Nothing is dropped.
pub(crate) fn wrap(text: &str, max_w: f64, px: f64) -> Vec<String> {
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
pub(crate) struct BBox {
    pub(crate) x0: i32,
    pub(crate) y0: i32,
    pub(crate) x1: i32,
    pub(crate) y1: i32,
}

impl BBox {
    pub(crate) fn overlaps(&self, o: &BBox) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    pub(crate) fn inside(&self, o: &BBox) -> bool {
        self.x0 >= o.x0 && self.x1 <= o.x1 && self.y0 >= o.y0 && self.y1 <= o.y1
    }
}

/// A series' colour: its own palette index, else its position in the panel.
pub(crate) fn series_color(i: usize, s: &Series) -> RGBColor {
    PALETTE[s.color.unwrap_or(i) % PALETTE.len()]
}

/// Palette colour `i` (cycled).
pub(crate) fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// The colour a [`Span`] is tinted with: its palette colour, black shown as mid grey.
pub(crate) fn tint(i: usize) -> RGBColor {
    match palette(i) {
        RGBColor(0, 0, 0) => RGBColor(110, 110, 110),
        c => c,
    }
}
