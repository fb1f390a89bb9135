//! A panel's plan before drawing: its legend entries, axes, and the widths it asks for.

use super::axis::{finite_bounds, format_tick, make_axis, Axis};
use super::legend::{LegendEntry, Swatch};
use super::model::{LineStyle, Panel};
use super::style::{
    palette, series_color, text_width, tint, CHAR_EM, DESC_FONT, LEGEND_FONT, LINE_EM, MARGIN, PAD,
    SWATCH, TICK_FONT,
};
use crate::error::PlotError;

/// What a panel needs before drawing: legend entries, axes, and the widths it
/// would like for the legend strip and the y label area (nominal pixels).
pub(crate) struct PanelPlan {
    pub(crate) entries: Vec<LegendEntry>,
    pub(crate) xa: Axis,
    pub(crate) ya: Axis,
    pub(crate) legend_w: f64,
    pub(crate) y_label_area: f64,
}

pub(crate) fn plan_panel(panel: &Panel, area_w: f64) -> Result<PanelPlan, PlotError> {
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
