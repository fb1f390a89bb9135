//! The `tether-opt` command line: `simulate`, `solve`, `verify`, `pareto`, `dispersion` and
//! `schema`, a thin shell over `tether-api` (arguments, files, exit codes, plots); `serve`
//! runs the same operations over HTTP.

mod dispersion;
mod exit;
mod input;
mod output;
mod pareto;
mod progress;
mod serve;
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
    /// other and overlaid in the plot; the JSON is then a list. A `solve` result is accepted:
    /// its system and law are run.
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
    /// Check laws over the whole manoeuvre: configs (requirements in their `verify` section)
    /// or `solve` results.
    ///
    /// Exit 0 when every requirement of every file holds, 1 naming each file's first violated
    /// one with its time and value, 2 for invalid input. Meant as a CI gate.
    Verify {
        /// Configs or `solve` results (JSON), or `-` for stdin.
        #[arg(required = true)]
        files: Vec<String>,
        /// Write the report here instead of stdout.
        #[arg(long)]
        out: Option<String>,
        /// Report format.
        #[arg(long, value_enum, default_value_t = verify::Format::Json)]
        format: verify::Format,
    },
    /// The Pareto front of peak tension against work (thrust), progress on stderr.
    Pareto {
        /// Config file (JSON), or `-` for stdin; its `optimise.thrust_n` must be a range.
        config: Option<String>,
        /// Number of points on the front (2 to 1000).
        #[arg(long, default_value_t = 20)]
        points: usize,
        /// Write the JSON result here instead of stdout.
        #[arg(long)]
        out: Option<String>,
        /// Draw the front as SVG.
        #[arg(long)]
        plot: Option<String>,
    },
    /// Monte Carlo dispersion of a law over uncertain parameters (the config's `dispersion`
    /// section): failure probabilities with exact 95 % intervals, quantiles, worst samples.
    ///
    /// `--shard K/N` runs only shard K's samples (with method importance: its final
    /// importance samples) and writes a shard file; `dispersion merge FILES…` gives exactly
    /// the single run's summary. Subset simulation does not shard.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Dispersion {
        #[command(subcommand)]
        merge: Option<DispersionCommand>,
        /// Config file (JSON), or `-` for stdin.
        config: Option<String>,
        /// Number of samples (overrides `dispersion.samples`).
        #[arg(long)]
        samples: Option<u64>,
        /// Seed (overrides `dispersion.seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Method (overrides `dispersion.method`): monte_carlo, sobol, lhs, subset or
        /// importance.
        #[arg(long)]
        method: Option<String>,
        /// Run only shard K of N (`K/N`, 0 <= K < N) and write its records (to `--out`).
        #[arg(long)]
        shard: Option<String>,
        #[command(flatten)]
        outputs: DispersionOutputs,
        /// Print sample INDEX as a `simulate` config instead of running the dispersion.
        #[arg(long)]
        replay: Option<u64>,
    },
    /// Serve simulate, solve, verify and long jobs over HTTP (see docs/service.md).
    Serve(serve::Args),
    /// Print the JSON Schema of a config (for editors and pre-flight validation).
    Schema {
        /// Write it here instead of stdout.
        #[arg(long)]
        out: Option<String>,
    },
}

#[derive(Debug, Subcommand)]
enum DispersionCommand {
    /// Merge shard files into the summary of a single run over all samples.
    Merge {
        /// Shard files written by `dispersion --shard K/N --out FILE`.
        #[arg(required = true)]
        files: Vec<String>,
        #[command(flatten)]
        outputs: DispersionOutputs,
    },
}

/// Where a dispersion's summary, samples and figure go.
#[derive(Debug, clap::Args)]
struct DispersionOutputs {
    /// Write the summary (or, with --shard, the shard file) here instead of stdout.
    #[arg(long)]
    out: Option<String>,
    /// Write every sample as a JSON line (index, drawn values, outcome).
    #[arg(long)]
    samples_out: Option<String>,
    /// Draw histograms of peak tension and docking speed and a scatter of the drivers.
    #[arg(long)]
    plot: Option<String>,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return ExitCode::from(exit::usage(&e)),
    };
    // `serve` handles SIGINT/SIGTERM itself (graceful shutdown) and stages no files.
    if !matches!(cli.command, Command::Serve(_)) {
        output::install_signal_cleanup();
    }
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            let code = e.downcast_ref::<Exit>().map_or(exit::FAILED, |x| x.code);
            // One line per offending field of invalid input, each with the prefix.
            for line in format!("{e:#}").lines() {
                exit::say(line);
            }
            ExitCode::from(code)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<u8> {
    match cli.command {
        Command::Simulate {
            configs,
            out,
            csv,
            plot,
        } => simulate::run(&configs, out, csv, plot),
        Command::Solve { config, out, plot } => solve::run(config.as_deref(), out, plot),
        Command::Verify { files, out, format } => verify::run(&files, out, format),
        Command::Pareto {
            config,
            points,
            out,
            plot,
        } => pareto::run(config.as_deref(), points, out, plot),
        Command::Dispersion {
            merge: Some(DispersionCommand::Merge { files, outputs }),
            ..
        } => dispersion::merge(&files, outputs.out, outputs.samples_out, outputs.plot),
        Command::Dispersion {
            merge: None,
            config,
            samples,
            seed,
            method,
            shard,
            outputs,
            replay,
        } => dispersion::run(dispersion::Args {
            config,
            samples,
            seed,
            method,
            shard,
            out: outputs.out,
            samples_out: outputs.samples_out,
            plot: outputs.plot,
            replay,
        }),
        Command::Serve(args) => serve::run(&args),
        Command::Schema { out } => {
            output::write_all(&[output::Output {
                path: out.unwrap_or_else(|| "-".into()),
                contents: output::json(&tether_api::schema())?,
            }])?;
            Ok(0)
        }
    }
}
