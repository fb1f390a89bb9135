//! `tether-opt simulate`: run one or more documents and write the JSON result, CSV and SVG.

use crate::exit::Exit;
use crate::input::{api_exit, load_document};
use crate::output::{self, Output};

/// Runs `simulate` on `configs` (none: the built-in default) and returns the exit code.
pub fn run(
    configs: &[String],
    out: Option<String>,
    csv: Option<String>,
    plot: Option<String>,
) -> anyhow::Result<u8> {
    output::check_targets(&[
        ("--out", out.as_deref()),
        ("--csv", csv.as_deref()),
        ("--plot", plot.as_deref()),
    ])?;
    // Parse and validate every input before running anything.
    let mut docs = Vec::new();
    if configs.is_empty() {
        docs.push((
            "default".to_string(),
            tether_api::Document::Config(Box::default()),
        ));
    }
    for p in configs {
        docs.push(load_document(p)?);
    }
    let mut runs = Vec::new();
    for (name, doc) in &docs {
        runs.push(tether_api::simulate(name, doc).map_err(|e| api_exit(name, e))?);
    }
    let json = if runs.len() == 1 {
        output::json(&runs[0])?
    } else {
        output::json(&runs)?
    };
    let mut outputs = vec![Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: json,
    }];
    if let Some(path) = csv {
        // The columns of a sample are declared once, in tether-sim (Sample::COLUMNS).
        let header: Vec<&str> = std::iter::once("run")
            .chain(tether_api::Sample::COLUMNS)
            .collect();
        let rows = runs.iter().enumerate().flat_map(|(k, r)| {
            r.trajectory.iter().map(move |s| {
                std::iter::once(k as f64)
                    .chain(s.values())
                    .collect::<Vec<f64>>()
            })
        });
        outputs.push(Output {
            path,
            contents: output::csv(&header, rows),
        });
    }
    if let Some(path) = plot {
        let drawn: Vec<&tether_api::SimulateResponse> = runs.iter().collect();
        let svg = tether_plot::simulation_svg(&drawn).map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    output::write_all(&outputs)?;
    Ok(0)
}
