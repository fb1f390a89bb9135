//! Each command's figure, built from its tether-api response: `simulate` (one run or several
//! overlaid), `solve` (the rigid law's curves, or one panel per capture scenario), `pareto`
//! and `dispersion`; and the winch trade study's, from the trade example's table. A response carries what its figure draws; nothing here simulates or
//! evaluates a law.

mod dispersion;
mod format;
mod pareto;
mod simulation;
mod solve;
#[cfg(test)]
mod tests;
mod trade;

// The figures, as [`crate::Figure`]s to adjust or as SVG text.
pub use dispersion::{
    dispersion, dispersion_svg, failure_probability, parameter_label, rare_summary_lines,
    summary_line, MAX_SCATTER_POINTS,
};
pub use pareto::{pareto, pareto_svg};
pub use simulation::{scenarios, simulation, simulation_svg};
pub use solve::{solution, solve, solve_svg};
// The winch trade study's figure, from the trade example's table.
pub use trade::{trade, trade_svg, TradeRow, TradeTable};
// How a config path labels a run in an overlay (`configs/fig4d.json` → `fig4d`).
pub use format::stem;
