//! [`PlotError`]: why a figure could not be drawn.

use thiserror::Error;

/// Why a figure could not be drawn. Degenerate data (no points, constant or non-finite values)
/// is drawn, never an error; these are figures that cannot be laid out or drawn at all.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlotError {
    /// A figure needs at least one panel.
    #[error("figure has no panels")]
    NoPanels,
    /// A panel is smaller than [`crate::MIN_PANEL_WIDTH`] × [`crate::MIN_PANEL_HEIGHT`].
    #[error("panel size {width}x{height} is below the minimum {min_width}x{min_height}")]
    PanelTooSmall {
        /// The panel width asked for (px).
        width: u32,
        /// The panel height asked for (px).
        height: u32,
        /// The least width (px).
        min_width: u32,
        /// The least height (px).
        min_height: u32,
    },
    /// The whole figure would exceed [`crate::MAX_FIGURE_SIZE`] in width or height.
    #[error("figure is too large")]
    TooLarge,
    /// A data range whose span is not a finite number (e.g. `-1e308..1e308`).
    #[error("{axis} range {lo:e}..{hi:e} is too wide to plot")]
    RangeTooWide {
        /// `x` or `y`.
        axis: &'static str,
        /// The low end of the range.
        lo: f64,
        /// The high end of the range.
        hi: f64,
    },
    /// plotters reported an error while drawing `what`.
    #[error("{what}: {message}")]
    Draw {
        /// What was being drawn.
        what: &'static str,
        /// plotters' message.
        message: String,
    },
    /// An error in one panel (numbered from 1).
    #[error("panel {panel}: {source}")]
    InPanel {
        /// The panel's number, from 1.
        panel: usize,
        /// What went wrong in it.
        source: Box<PlotError>,
    },
    /// The runs a scenario figure draws could not be made.
    #[error("the scenario runs of the figure: {0}")]
    Runs(#[from] tether_api::ApiError),
}

/// A closure turning a plotters error met while drawing `what` into [`PlotError::Draw`]. It
/// lives here, below every engine module, so the modules that draw (render, panel, series,
/// legend) share it without importing each other.
pub(crate) fn draw_err<E: std::fmt::Display>(what: &'static str) -> impl Fn(E) -> PlotError {
    move |e| PlotError::Draw {
        what,
        message: e.to_string(),
    }
}
