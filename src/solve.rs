//! `tether-opt solve`: a config in, the result (which `simulate` and `verify` accept back) and
//! its figure out.

use crate::exit::{status_exit, Exit};
use crate::input::{api_exit, load_config};
use crate::output::{self, Output};
use crate::progress::{bar, Bar};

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
        let svg = tether_plot::solve_svg(&cfg, &r).map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    output::write_all(&outputs)?;
    Ok(status_exit(&name, r.status(), r.message()))
}
