//! `tether-plot`: the SVG figures of tether-opt.
//!
//! Two layers, kept apart (the workspace layering test holds them so):
//! - the engine ([`Figure`], [`Panel`], [`Series`] and marks, drawn by [`render_svg`] with
//!   plotters' SVG backend) takes data series, axes and marks and knows nothing of tethers;
//! - [`figures`] builds each command's figure from its tether-api response, which already
//!   carries what it draws (a trajectory with its marks, a rigid solve's certified curves), so
//!   nothing is simulated or evaluated again to draw it. [`solve_svg`] is the `solve` figure as
//!   SVG text, the shape the HTTP service takes.
//!
//! ```
//! let cfg = tether_api::Config::from_bytes(br#"{"optimise": {"terms": 6, "samples": 200}}"#)?;
//! let r = tether_api::solve("example", &cfg, &tether_api::Silent)?;
//! let svg = tether_plot::solve_svg(&cfg, &r)?;
//! assert!(svg.starts_with("<svg") && svg.contains("Optimal length law"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod engine;
mod error;
pub mod figures;

// The engine: what a figure is made of and how it is drawn.
pub use engine::{
    render_svg, text_width, Figure, HLine, LineStyle, Marker, Panel, Series, Span, VLine, CHAR_EM,
    MAX_FIGURE_SIZE, MIN_PANEL_HEIGHT, MIN_PANEL_WIDTH, SCALE,
};
// Why a figure could not be drawn.
pub use error::PlotError;
// Each command's figure as SVG text, from its response.
pub use figures::{dispersion_svg, pareto_svg, simulation_svg, solve_svg, trade_svg, TradeTable};
