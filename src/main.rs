//! The `tether-opt` command line: `simulate`, `solve`, `verify` and `pareto`.

mod config;
mod elastic;
mod exit;
mod figures;
mod output;
mod pareto;
mod plot;
mod simulate;
mod solve;
mod verify;

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use exit::Exit;

/// Design and verify tether length-control laws for active space-debris removal.
#[derive(Debug, Parser)]
#[command(name = "tether-opt", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate one or more configs (rigid closed form or viscoelastic tether).
    ///
    /// With no config: the paper's Table 1, case (a). Several configs are run one after the
    /// other and overlaid in the plot; the JSON is then a list.
    Simulate {
        /// Config files (JSON), or `-` for stdin.
        configs: Vec<String>,
        /// Write the JSON result here instead of stdout.
        #[arg(long)]
        out: Option<String>,
        /// Write the trajectory as CSV.
        #[arg(long)]
        csv: Option<String>,
        /// Draw the figure that fits the run as SVG.
        #[arg(long)]
        plot: Option<String>,
    },
    /// Optimise the law coefficients and the thrust (the config's `optimise` section).
    ///
    /// With no config: Table 1, family `cosine` (12 terms), objective `peak_tension`, thrust
    /// free in [0, 500] N, T_min = 1 N. Exit 0 optimal, 3 infeasible (the reason is printed),
    /// 1 not converged, 2 invalid input.
    Solve {
        /// Config file (JSON), or `-` for stdin.
        config: Option<String>,
        /// Write the JSON result here instead of stdout.
        #[arg(long)]
        out: Option<String>,
        /// Draw L, L̇ and T against t (T_min and the bound marked) as SVG.
        #[arg(long)]
        plot: Option<String>,
    },
    /// Check a law over the whole manoeuvre: a simulate config (requirements in its `verify`
    /// section) or a `solve` result.
    ///
    /// Exit 0 when every requirement holds, 1 naming the first violated one with its time and
    /// value, 2 for invalid input. Meant as a CI gate.
    Verify {
        /// A config or a `solve` result (JSON), or `-` for stdin.
        file: String,
        /// Write the JSON report here instead of stdout.
        #[arg(long)]
        out: Option<String>,
    },
    /// The Pareto front of peak tension against work (thrust), progress on stderr.
    Pareto {
        /// Config file (JSON), or `-` for stdin; its `optimise.thrust_n` must be a range.
        config: Option<String>,
        /// Number of points on the front (>= 2).
        #[arg(long, default_value_t = 20)]
        points: usize,
        /// Write the JSON result here instead of stdout.
        #[arg(long)]
        out: Option<String>,
        /// Draw the front as SVG.
        #[arg(long)]
        plot: Option<String>,
    },
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            let code = e.downcast_ref::<Exit>().map_or(exit::FAILED, |x| x.code);
            eprintln!("tether-opt: {e:#}");
            ExitCode::from(code)
        }
    }
}

fn run() -> anyhow::Result<u8> {
    let cli = Cli::parse();
    match cli.command {
        Command::Simulate {
            configs,
            out,
            csv,
            plot,
        } => simulate::run(&configs, out, csv, plot),
        Command::Solve { config, out, plot } => solve::run(config.as_deref(), out, plot),
        Command::Verify { file, out } => verify::run(&file, out),
        Command::Pareto {
            config,
            points,
            out,
            plot,
        } => pareto::run(config.as_deref(), points, out, plot),
    }
}
