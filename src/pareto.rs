//! `tether-opt pareto`: the front of peak tension against work (thrust), solved point by point
//! in parallel, with a progress bar on stderr and an SVG plot.

use crate::exit::{self, say, status_exit, Exit};
use crate::input::{api_exit, load_config};
use crate::output::{self, Output};
use crate::progress::{bar, Bar};

/// Runs `pareto` and returns the exit code: 0 when every point is optimal, 3 when the problem
/// is infeasible, 1 when some point did not converge.
pub fn run(
    config: Option<&str>,
    points: usize,
    out: Option<String>,
    plot: Option<String>,
) -> anyhow::Result<u8> {
    output::check_targets(&[("--out", out.as_deref()), ("--plot", plot.as_deref())])?;
    let (name, cfg) = load_config(config)?;
    let observer = Bar(bar("pareto {bar:40} {pos}/{len} points {elapsed}"));
    let front = tether_api::pareto(&name, &cfg, points, &observer).map_err(|e| {
        // The point count is a flag, not a config field.
        if e.path().is_some_and(|p| *p == "points") {
            Exit::input(format!("--points: {}", e.message()))
        } else {
            api_exit(&name, e)
        }
    })?;
    drop(observer);
    let mut outputs = vec![Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(&front)?,
    }];
    if let Some(path) = plot {
        let svg = tether_plot::pareto_svg(&front).map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    output::write_all(&outputs)?;
    let code = match front.status() {
        tether_api::Status::Optimal => 0,
        tether_api::Status::Infeasible => {
            let s = front
                .points
                .iter()
                .find(|s| s.status == tether_api::Status::Infeasible);
            status_exit(
                &name,
                tether_api::Status::Infeasible,
                s.and_then(|s| s.message.as_deref()),
            )
        }
        _ => {
            say(format_args!(
                "{name}: some points did not converge (see their `message`)"
            ));
            exit::FAILED
        }
    };
    Ok(code)
}
