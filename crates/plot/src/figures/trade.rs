//! The winch trade study's figure: P(collision) with its 95 % interval against the winch's
//! speed limit for each feedback law, the open-loop laws as horizontal lines. It is drawn from
//! the table the trade example writes (`cargo run -p tether-optim --example feedback_trade --
//! --json FILE`), whatever its numbers; docs/feedback.md shows it.

use serde::{Deserialize, Serialize};

use crate::engine::{render_svg, Figure, HLine, LineStyle, Panel, Series};
use crate::error::PlotError;

/// The trade study's table: one row per law (and winch limit), as the example writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TradeTable {
    /// Dispersion samples behind every row.
    pub samples: u64,
    /// The samples' seed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Captures each feedback design was made over.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design_scenarios: Option<u64>,
    /// The knot times of a scheduled k_T (s); empty for constant gains.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub schedule_s: Vec<f64>,
    /// The config sections of the samples judged: `system`, `initial_state`, `dispersion`
    /// (not drawn; `scripts/trade_check.py` runs the rows' laws on them again).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub system: Option<serde_json::Value>,
    /// See `system`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_state: Option<serde_json::Value>,
    /// See `system`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<serde_json::Value>,
    /// The rows, in the table's order.
    pub rows: Vec<TradeRow>,
    /// The example's replay of the captures that defeat each design (not drawn).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub evidence: Vec<serde_json::Value>,
}

/// One law of the trade study on the table's samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TradeRow {
    /// The law (`law (8)`, `feedback, designed`, …): rows of one name form one curve.
    pub law: String,
    /// The winch's speed limit (m/s) of a feedback law; `null` for an open-loop law.
    pub winch_speed_mps: Option<f64>,
    /// Its acceleration limit (m/s²); `null` for an open-loop law.
    pub winch_accel_mps2: Option<f64>,
    /// Samples that collide.
    pub collisions: u64,
    /// collisions / samples.
    pub p_collision: f64,
    /// Its two-sided 95 % Clopper–Pearson interval [lower, upper].
    pub ci95: [f64; 2],
    /// A note (the designed gains, the design's status and time).
    pub note: String,
    /// The designed law of a feedback row (not drawn).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub designed_law: Option<serde_json::Value>,
}

/// The figure of `table`: for each law with winch limits, P(collision) against the speed limit
/// (markers joined by a line) and its interval (a vertical bar at each limit); each open-loop
/// law as a dashed horizontal line at its P(collision), its interval in the legend.
pub fn trade(table: &TradeTable) -> Figure {
    let mut series = Vec::new();
    let mut names: Vec<&str> = Vec::new();
    for r in table.rows.iter().filter(|r| r.winch_speed_mps.is_some()) {
        if !names.contains(&r.law.as_str()) {
            names.push(&r.law);
        }
    }
    for (c, name) in names.iter().enumerate() {
        let rows: Vec<(f64, &TradeRow)> = table
            .rows
            .iter()
            .filter(|r| r.law == *name)
            .filter_map(|r| Some((r.winch_speed_mps?, r)))
            .collect();
        let points = rows.iter().map(|(v, r)| (*v, r.p_collision)).collect();
        series.push(Series::new(*name, points, LineStyle::Solid).with_color(c));
        series.push(
            Series::new(
                "",
                rows.iter().map(|(v, r)| (*v, r.p_collision)).collect(),
                LineStyle::Markers,
            )
            .with_color(c),
        );
        for (v, r) in &rows {
            series.push(
                Series::new("", vec![(*v, r.ci95[0]), (*v, r.ci95[1])], LineStyle::Solid)
                    .with_color(c),
            );
        }
    }
    let hlines = table
        .rows
        .iter()
        .filter(|r| r.winch_speed_mps.is_none())
        .map(|r| HLine {
            label: format!(
                "{}: {:.4} [{:.4}, {:.4}]",
                r.law, r.p_collision, r.ci95[0], r.ci95[1]
            ),
            y: r.p_collision,
        })
        .collect();
    let panel = Panel {
        title: format!(
            "P(collision) against the winch limits, {} samples",
            table.samples
        ),
        x_label: "winch speed limit, m/s".into(),
        y_label: "P(collision), 95 % Clopper–Pearson".into(),
        series,
        hlines,
        ..Panel::default()
    };
    Figure::new("tether-opt feedback trade study").panel(panel)
}

/// [`trade`] as SVG text.
pub fn trade_svg(table: &TradeTable) -> Result<String, PlotError> {
    render_svg(&trade(table))
}
