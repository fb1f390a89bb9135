//! `tether-opt pareto`: the front of peak tension against work (thrust), solved point by point
//! in parallel, with a progress bar on stderr and an SVG plot.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;
use tether_optim::Status;

use crate::config::load_config;
use crate::exit::Exit;
use crate::output::{self, Output};
use crate::solve::{optim_exit, rigid_problem, status_exit};
use crate::{figures, plot};

/// Most points a front may have (each is a certified solve of a few milliseconds).
pub const MAX_POINTS: usize = 10_000;

/// Runs `pareto` and returns the exit code: 0 when every point is optimal, 3 when the problem
/// is infeasible, 1 when some point did not converge.
pub fn run(
    config: Option<&str>,
    points: usize,
    out: Option<String>,
    plot: Option<String>,
) -> anyhow::Result<u8> {
    let (name, cfg) = load_config(config)?;
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(Exit::input(format!(
            "--points: must be in 2..={MAX_POINTS}, got {points}"
        ))
        .into());
    }
    if crate::elastic::is_viscoelastic(cfg.optimise.as_ref()) {
        return Err(Exit::input(format!(
            "{name}: optimise.model: pareto fronts are computed for the rigid tether; got \"viscoelastic\""
        ))
        .into());
    }
    let problem = rigid_problem(&name, &cfg)?;
    let bar = ProgressBar::with_draw_target(Some(points as u64), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("pareto {bar:40} {pos}/{len} points {elapsed}")
    {
        bar.set_style(style);
    }
    let front = tether_optim::pareto(&problem, points, &crate::elastic::Bar(&bar))
        .map_err(|e| optim_exit(&name, e))?;
    bar.finish_and_clear();
    let work_per_newton = problem.system.debris_mass_kg
        / (problem.system.tug_mass_kg + problem.system.debris_mass_kg)
        * problem.system.initial_length_m;
    let doc = json!({
        "config": name,
        "system": cfg.system,
        "optimise": problem.settings,
        "work_per_newton_j": work_per_newton,
        "points": front,
    });
    let mut outputs = vec![Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(&doc)?,
    }];
    if let Some(path) = plot {
        let svg =
            plot::render_svg(&figures::pareto(&front)).map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    output::write_all(&outputs)?;
    let code = if front.iter().all(|s| s.status == Status::Optimal) {
        0
    } else if let Some(s) = front.iter().find(|s| s.status == Status::Infeasible) {
        status_exit(&name, s.status, s.message.as_deref())
    } else {
        eprintln!("tether-opt: {name}: some points did not converge (see their `message`)");
        crate::exit::FAILED
    };
    Ok(code)
}
