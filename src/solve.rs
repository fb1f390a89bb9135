//! `tether-opt solve`: build the optimisation problem from a config, solve it, and write the
//! result (which `simulate` and `verify` accept back) and its figure.

use serde_json::{json, Value};
use tether_optim::{OptimError, OptimiseSettings, Problem, Solution, Status};

use crate::config::{in_section, load_config, section, Config, SystemSection};
use crate::exit::{self, Exit};
use crate::output::{self, Output};
use crate::{figures, plot};

/// Maps a library error to an exit: bad input (a setting, the system, a law) → 2 naming the
/// config field, the library's `settings.` prefix written as the config's `optimise.`; a run
/// that failed to integrate or a solver failure → 1.
pub fn optim_exit(source: &str, e: OptimError) -> Exit {
    let input = match &e {
        OptimError::InvalidSetting { .. } => true,
        OptimError::Sim(s) => !matches!(s, tether_sim::SimError::IntegrationFailed { .. }),
        _ => false,
    };
    let message = format!(
        "{source}: {}",
        in_section(&e.to_string(), "settings.", "optimise")
    );
    if input {
        Exit::input(message)
    } else {
        Exit::failed(message)
    }
}

/// The rigid-tether problem of a config: its `system` (the thrust there is ignored: the
/// `optimise` section decides it) and its `optimise` section (every key optional).
pub fn rigid_problem(name: &str, cfg: &Config) -> Result<Problem, Exit> {
    let system = cfg
        .system
        .params()
        .map_err(|e| Exit::input(format!("{name}: {e}")))?;
    let settings: OptimiseSettings = section(cfg.optimise.as_ref(), "optimise", name)?;
    let problem = Problem { system, settings };
    problem.validate().map_err(|e| optim_exit(name, e))?;
    Ok(problem)
}

/// The JSON of a solution: every field of [`Solution`] at the top level, then the config
/// name, the `system` (with the solution's thrust, so the file is a valid `simulate` or
/// `verify` input's system) and the `optimise` settings used.
pub fn solution_json(name: &str, cfg: &Config, problem: &Problem, sol: &Solution) -> Value {
    let mut system = cfg.system;
    if let Some(f) = sol.thrust_n {
        system.thrust_n = f;
    }
    let mut doc = serde_json::to_value(sol).unwrap_or(Value::Null);
    if let Value::Object(map) = &mut doc {
        map.insert("config".into(), json!(name));
        map.insert("system".into(), json!(system));
        map.insert("optimise".into(), json!(problem.settings));
    }
    doc
}

/// The exit code of an optimisation's status (0 optimal, 3 infeasible, 1 not converged),
/// printing the reason on stderr when it is not optimal.
pub fn status_exit(name: &str, status: Status, message: Option<&str>) -> u8 {
    let why = message.unwrap_or("no reason given");
    match status {
        Status::Optimal => 0,
        Status::Infeasible => {
            let why = why.strip_prefix("infeasible: ").unwrap_or(why);
            eprintln!("tether-opt: {name}: infeasible: {why}");
            exit::INFEASIBLE
        }
        Status::NotConverged => {
            eprintln!("tether-opt: {name}: not converged: {why}");
            exit::FAILED
        }
        _ => {
            eprintln!("tether-opt: {name}: {why}");
            exit::FAILED
        }
    }
}

/// Runs `solve` and returns the exit code.
pub fn run(config: Option<&str>, out: Option<String>, plot: Option<String>) -> anyhow::Result<u8> {
    let (name, cfg) = load_config(config)?;
    if crate::elastic::is_viscoelastic(cfg.optimise.as_ref()) {
        return crate::elastic::solve(&name, &cfg, out, plot);
    }
    let problem = rigid_problem(&name, &cfg)?;
    let sol = tether_optim::solve(&problem).map_err(|e| optim_exit(&name, e))?;
    let mut outputs = vec![Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(&solution_json(&name, &cfg, &problem, &sol))?,
    }];
    if let Some(path) = plot {
        let fig = figures::solution(&problem, &sol).map_err(|e| Exit::failed(e.to_string()))?;
        let svg = plot::render_svg(&fig).map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    output::write_all(&outputs)?;
    Ok(status_exit(&name, sol.status, sol.message.as_deref()))
}
