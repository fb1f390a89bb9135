//! `tether-opt simulate`: run one or more configs and write the JSON result, CSV and SVG.

use crate::config::load_config;
use crate::exit::Exit;
use crate::output::{self, Output};
use crate::{figures, plot};

/// Runs `simulate` on `configs` (none: the built-in default) and returns the exit code.
pub fn run(
    configs: &[String],
    out: Option<String>,
    csv: Option<String>,
    plot: Option<String>,
) -> anyhow::Result<u8> {
    let paths: Vec<Option<&str>> = if configs.is_empty() {
        vec![None]
    } else {
        configs.iter().map(|s| Some(s.as_str())).collect()
    };
    // Parse and validate every input before running anything.
    let mut inputs = Vec::new();
    for p in paths {
        let (name, cfg) = load_config(p)?;
        let input = cfg
            .sim_input()
            .map_err(|e| Exit::input(format!("{name}: {e}")))?;
        inputs.push((name, input));
    }
    let mut runs = Vec::new();
    for (name, i) in &inputs {
        let r = tether_sim::simulate(&i.params, i.form, &i.law, &i.initial, &i.settings).map_err(
            |e| match e {
                tether_sim::SimError::IntegrationFailed { .. } => {
                    Exit::failed(format!("{name}: {e}"))
                }
                _ => Exit::input(format!("{name}: {e}")),
            },
        )?;
        runs.push((name.clone(), r));
    }
    let mut outputs = Vec::new();
    let docs: Vec<serde_json::Value> = runs
        .iter()
        .zip(&inputs)
        .map(|((name, r), (_, i))| {
            serde_json::json!({
                "config": name,
                "input": {
                    "system": i.params,
                    "tension": i.form,
                    "law": i.law_spec,
                    "initial_state": i.initial,
                    "simulation": i.settings,
                },
                "summary": r.summary,
                "events": r.events,
                "trajectory": r.trajectory,
            })
        })
        .collect();
    let json = if docs.len() == 1 {
        output::json(&docs[0])?
    } else {
        output::json(&docs)?
    };
    outputs.push(Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: json,
    });
    if let Some(path) = csv {
        let header = [
            "run",
            "time_s",
            "tug_position_m",
            "debris_position_m",
            "tug_velocity_mps",
            "debris_velocity_mps",
            "length_m",
            "tension_n",
        ];
        let rows = runs.iter().enumerate().flat_map(|(k, (_, r))| {
            r.trajectory.iter().map(move |s| {
                vec![
                    k as f64,
                    s.time_s,
                    s.tug_position_m,
                    s.debris_position_m,
                    s.tug_velocity_mps,
                    s.debris_velocity_mps,
                    s.length_m,
                    s.tension_n,
                ]
            })
        });
        outputs.push(Output {
            path,
            contents: output::csv(&header, rows),
        });
    }
    if let Some(path) = plot {
        let drawn: Vec<figures::Run> = runs
            .iter()
            .zip(&inputs)
            .map(|((name, r), (_, i))| figures::Run {
                name,
                result: r,
                thrust_n: i.params.thrust_n,
                initial_tug_position_m: i.initial.tug_position_m,
            })
            .collect();
        let svg = plot::render_svg(&figures::simulation(&drawn))
            .map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    output::write_all(&outputs)?;
    Ok(0)
}
