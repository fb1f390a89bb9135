//! `tether-opt solve`: a config in, the result (which `simulate` and `verify` accept back) and
//! its figure out.

use tether_api::{Optimise, SolveResponse};

use crate::exit::{status_exit, Exit};
use crate::input::{api_exit, load_config};
use crate::output::{self, Output};
use crate::plot::Figure;
use crate::progress::{bar, Bar};
use crate::{figures, plot};

/// The figure of a solve: L, L̇ and T (rigid) or one panel per scenario (viscoelastic); a
/// titled empty figure when there is no law to draw.
pub(crate) fn figure(cfg: &tether_api::Config, r: &SolveResponse) -> Result<Figure, Exit> {
    let none = || {
        Figure::new(format!(
            "tether-opt solve: no law ({})",
            r.message().unwrap_or("no reason given")
        ))
        // One empty panel: a figure needs one to be drawn, and the title says why it is empty.
        .panel(crate::plot::Panel {
            title: "no law to draw".into(),
            ..crate::plot::Panel::default()
        })
    };
    match (r, r.law_and_thrust()) {
        (_, None) => Ok(none()),
        (SolveResponse::Rigid(rs), Some(_)) => {
            let problem = tether_optim::Problem {
                system: cfg.system,
                settings: rs.optimise.clone(),
            };
            figures::solution(&problem, &rs.solution).map_err(|e| Exit::failed(e.to_string()))
        }
        (_, Some((law, f))) => {
            let Some(Optimise::Viscoelastic(s)) = &cfg.optimise else {
                return Ok(none());
            };
            let runs = tether_api::scenario_runs(&cfg.system, law, f, s)
                .map_err(|e| Exit::failed(format!("plot: {e}")))?;
            let what = match r {
                SolveResponse::Threshold(_) => "min_thrust",
                _ => "peak_tension",
            };
            let panels: Vec<figures::ScenarioRuns> = runs
                .iter()
                .map(|sc| figures::ScenarioRuns {
                    name: sc.name.clone(),
                    initial_tug_position_m: sc.tug_position_m,
                    runs: sc.runs.iter().map(|(form, r)| (*form, r)).collect(),
                })
                .collect();
            Ok(figures::scenarios(
                &format!("tether-opt solve: {what} at F = {f:.2} N"),
                &panels,
            ))
        }
    }
}

/// Runs `solve` and returns the exit code.
pub fn run(config: Option<&str>, out: Option<String>, plot: Option<String>) -> anyhow::Result<u8> {
    output::check_targets(&[("--out", out.as_deref()), ("--plot", plot.as_deref())])?;
    let (name, cfg) = load_config(config)?;
    let observer = Bar(bar("{spinner} {elapsed} {pos}/{len} {msg}"));
    let r = tether_api::solve(&name, &cfg, &observer).map_err(|e| api_exit(&name, e))?;
    drop(observer);
    let mut outputs = vec![Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(&r)?,
    }];
    if let Some(path) = plot {
        let svg = plot::render_svg(&figure(&cfg, &r)?).map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    output::write_all(&outputs)?;
    Ok(status_exit(&name, r.status(), r.message()))
}
