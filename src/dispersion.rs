//! `tether-opt dispersion`: the Monte Carlo dispersion of a law (a summary, or one shard's
//! records with `--shard K/N`), `dispersion merge` of shard files, `--replay` of one sample as
//! a `simulate` config, and the figure.

use std::fmt::Write as _;
use std::str::FromStr;

use tether_api::{
    DispersionOptions, DispersionSummary, FieldPath, ImportanceShard, Segment, SensitivityResult,
    Shard, ShardResult,
};

use crate::exit::{say, Exit};
use crate::input::{api_exit, load_config, name_of, read_source};
use crate::output::{self, Output};
use crate::progress::{bar, Bar};

/// The command-line options of a dispersion run.
pub struct Args {
    /// The config.
    pub config: Option<String>,
    /// `--samples`.
    pub samples: Option<u64>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--method`.
    pub method: Option<String>,
    /// `--shard K/N`.
    pub shard: Option<String>,
    /// `--out`.
    pub out: Option<String>,
    /// `--samples-out` (JSON lines, one per sample).
    pub samples_out: Option<String>,
    /// `--plot`.
    pub plot: Option<String>,
    /// `--replay INDEX`.
    pub replay: Option<u64>,
}

/// One JSON line per sample: its index, drawn values by name, outcome and numbers.
fn samples_jsonl(run: &ShardResult) -> Result<String, Exit> {
    let names = run.settings.parameters.names();
    let mut s = String::new();
    for r in &run.samples {
        let values: serde_json::Map<String, serde_json::Value> = names
            .iter()
            .cloned()
            .zip(r.values.iter().map(|v| serde_json::json!(v)))
            .collect();
        let mut doc = serde_json::to_value(r)
            .map_err(|e| Exit::failed(format!("could not serialise a sample: {e}")))?;
        doc["values"] = serde_json::Value::Object(values);
        doc["failures"] = serde_json::json!(r.failures(&run.settings.requirements));
        let _ = writeln!(s, "{doc}");
    }
    Ok(s)
}

/// The summary's outputs (JSON, samples, figure), and the one-line summary to print once they
/// are written.
fn summary_outputs(
    run: &ShardResult,
    summary: &DispersionSummary,
    out: Option<String>,
    samples_out: Option<String>,
    plot: Option<String>,
) -> Result<(Vec<Output>, String), Exit> {
    let line = tether_plot::figures::summary_line(summary);
    let mut outputs = vec![Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(summary)?,
    }];
    if let Some(path) = samples_out {
        outputs.push(Output {
            path,
            contents: samples_jsonl(run)?,
        });
    }
    if let Some(path) = plot {
        let svg =
            tether_plot::dispersion_svg(run, summary).map_err(|e| Exit::failed(e.to_string()))?;
        outputs.push(Output {
            path,
            contents: svg,
        });
    }
    Ok((outputs, line))
}

/// The Sobol indices as a short table: per output, each parameter's first-order and total
/// index with its interval.
fn sensitivity_table(r: &SensitivityResult) -> String {
    let mut t = format!(
        "Sobol indices (N = {}, {} runs; {:.0} % bootstrap intervals):\n",
        r.samples,
        r.runs,
        100.0 * r.confidence
    );
    let width = r.parameters.iter().map(String::len).max().unwrap_or(0);
    let _ = writeln!(
        t,
        "  {:<18} {:<width$}  {:<24} total",
        "output", "parameter", "first-order"
    );
    for o in &r.outputs {
        let Some(ix) = &o.indices else {
            let why = if o.missing > 0 {
                format!("{} runs did not give it", o.missing)
            } else {
                format!("it does not vary: {} to {}", o.range[0], o.range[1])
            };
            let _ = writeln!(t, "  {:<18} (no indices: {why})", o.output.key());
            continue;
        };
        for (k, name) in r.parameters.iter().enumerate() {
            let cell = |i: &tether_api::SobolIndex| {
                format!(
                    "{:.3} [{:.3}, {:.3}]",
                    i.value, i.interval.lower, i.interval.upper
                )
            };
            let _ = writeln!(
                t,
                "  {:<18} {name:<width$}  {:<24} {}",
                if k == 0 { o.output.key() } else { "" },
                cell(&ix.first[k]),
                cell(&ix.total[k])
            );
        }
    }
    t
}

/// Runs a dispersion (or a replay) and returns the exit code: 0 when the run completes —
/// failures of samples are statistics, not errors.
pub fn run(a: Args) -> anyhow::Result<u8> {
    output::check_targets(&[
        ("--out", a.out.as_deref()),
        ("--samples-out", a.samples_out.as_deref()),
        ("--plot", a.plot.as_deref()),
    ])?;
    let shard = a
        .shard
        .as_deref()
        .map(Shard::from_str)
        .transpose()
        .map_err(|e| Exit::input(format!("--shard: {e}")))?;
    let (name, cfg) = load_config(a.config.as_deref())?;
    let method = a
        .method
        .as_deref()
        .map(tether_api::method_named)
        .transpose()
        .map_err(|e| Exit::input(format!("--method: {}", e.message())))?;
    let opts = DispersionOptions {
        samples: a.samples,
        seed: a.seed,
        shard,
        method,
    };
    if let Some(index) = a.replay {
        let replay = tether_api::dispersion_replay(&cfg, &opts, index).map_err(|e| {
            if e.path().is_some_and(|p| *p == "index") {
                Exit::input(format!("--replay: {}", e.message()))
            } else {
                api_exit(&name, e)
            }
        })?;
        output::write_all(&[Output {
            path: a.out.unwrap_or_else(|| "-".into()),
            contents: output::json(&replay)?,
        }])?;
        return Ok(0);
    }
    if tether_api::is_rare_event(&cfg, &opts) {
        return rare(&name, &cfg, &opts, a.out, a.samples_out, a.plot);
    }
    let observer = Bar(bar(
        "dispersion {bar:40} {pos}/{len} samples {elapsed} {msg}",
    ));
    let run = tether_api::dispersion_run(&cfg, &opts, &observer).map_err(|e| api_exit(&name, e))?;
    drop(observer);
    // Any --shard, 0/1 included, writes a shard file for `dispersion merge`.
    let whole = shard.is_none();
    let mut table = None;
    let (outputs, line) = if whole {
        let observer = Bar(bar("sensitivity {bar:40} {pos}/{len} runs {elapsed} {msg}"));
        let summary = tether_api::dispersion_whole_summary(&cfg, &opts, &run, &observer)
            .map_err(|e| api_exit(&name, e))?;
        drop(observer);
        table = summary.sobol_indices.as_ref().map(sensitivity_table);
        let (outputs, line) = summary_outputs(&run, &summary, a.out, a.samples_out, a.plot)?;
        (outputs, Some(line))
    } else {
        if a.samples_out.is_some() || a.plot.is_some() {
            return Err(Exit::input(
                "--samples-out and --plot go with a whole run or `dispersion merge`, not --shard",
            )
            .into());
        }
        let outputs = vec![Output {
            path: a.out.unwrap_or_else(|| "-".into()),
            contents: output::json(&run)?,
        }];
        (outputs, None)
    };
    output::write_all(&outputs)?;
    if let Some(line) = line {
        say(format_args!("{name}: {line}"));
    }
    if let Some(table) = table {
        eprint!("{table}");
    }
    if !whole {
        say(format_args!(
            "{name}: shard {} done: {} samples",
            run.shard,
            run.samples.len()
        ));
    }
    Ok(0)
}

/// A rare-event dispersion (`dispersion.method` `subset` or `importance`): its result JSON,
/// and one line per failure mode on stderr; with `--shard K/N` (importance sampling only) the
/// shard's document for `dispersion merge`. It has no samples to write or draw.
fn rare(
    name: &str,
    cfg: &tether_api::Config,
    opts: &DispersionOptions,
    out: Option<String>,
    samples_out: Option<String>,
    plot: Option<String>,
) -> anyhow::Result<u8> {
    if samples_out.is_some() || plot.is_some() {
        return Err(Exit::input(
            "--samples-out and --plot go with a run of samples (method monte_carlo, sobol or \
             lhs), not with a rare-event method",
        )
        .into());
    }
    let method = opts
        .method
        .or_else(|| cfg.dispersion.as_ref().map(|s| s.method));
    if let Some(shard) = opts.shard {
        if method != Some(tether_api::Method::Importance) {
            return Err(Exit::input(
                "--shard: subset simulation, a rare-event method, runs level by level and does \
                 not shard; run it whole (importance sampling shards)",
            )
            .into());
        }
        let observer = Bar(bar("dispersion {bar:40} {pos}/{len} {elapsed} {msg}"));
        let part = tether_api::dispersion_importance_shard(cfg, opts, &observer)
            .map_err(|e| api_exit(name, e))?;
        drop(observer);
        output::write_all(&[Output {
            path: out.unwrap_or_else(|| "-".into()),
            contents: output::json(&part)?,
        }])?;
        let finals = part.modes.first().map_or(0, |m| m.margins.len());
        say(format_args!(
            "{name}: shard {shard} done: {finals} final importance samples per mode"
        ));
        return Ok(0);
    }
    let observer = Bar(bar("dispersion {bar:40} {pos}/{len} {elapsed} {msg}"));
    let result =
        tether_api::dispersion_rare(cfg, opts, &observer).map_err(|e| api_exit(name, e))?;
    drop(observer);
    output::write_all(&[Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents: output::json(&result)?,
    }])?;
    for line in tether_plot::figures::rare_summary_lines(&result) {
        say(format_args!("{name}: {line}"));
    }
    Ok(0)
}

/// `dispersion merge FILES…`: the summary of all shards, identical to a single run's; for
/// importance-sampling shards, the rare-event result, identical to the whole run's.
pub fn merge(
    files: &[String],
    out: Option<String>,
    samples_out: Option<String>,
    plot: Option<String>,
) -> anyhow::Result<u8> {
    output::check_targets(&[
        ("--out", out.as_deref()),
        ("--samples-out", samples_out.as_deref()),
        ("--plot", plot.as_deref()),
    ])?;
    let mut docs = Vec::new();
    for f in files {
        let name = name_of(f);
        let bytes = read_source(f)?;
        let v = tether_api::parse::document(&bytes).map_err(|e| api_exit(&name, e))?;
        docs.push((name, v));
    }
    // An importance-sampling shard has `modes` where a shard of samples has `samples`.
    let importance = |v: &serde_json::Value| v.get("modes").is_some();
    if docs.first().is_some_and(|(_, v)| importance(v)) {
        if samples_out.is_some() || plot.is_some() {
            return Err(Exit::input(
                "--samples-out and --plot go with shards of samples, not importance sampling",
            )
            .into());
        }
        let mut shards = Vec::new();
        for (i, (name, v)) in docs.into_iter().enumerate() {
            if !importance(&v) {
                return Err(Exit::input(format!(
                    "shard {i} ({}): must be an importance-sampling shard, as shard 0",
                    files[i]
                ))
                .into());
            }
            let shard: ImportanceShard =
                tether_api::parse::typed(v).map_err(|e| api_exit(&name, e))?;
            shards.push(shard);
        }
        let result =
            tether_api::dispersion_importance_merge(&shards).map_err(|e| merge_exit(files, e))?;
        output::write_all(&[Output {
            path: out.unwrap_or_else(|| "-".into()),
            contents: output::json(&result)?,
        }])?;
        for line in tether_plot::figures::rare_summary_lines(&result) {
            say(format_args!("merge: {line}"));
        }
        return Ok(0);
    }
    let mut shards = Vec::new();
    for (i, (name, v)) in docs.into_iter().enumerate() {
        if importance(&v) {
            return Err(Exit::input(format!(
                "shard {i} ({}): must be a shard of samples, as shard 0",
                files[i]
            ))
            .into());
        }
        let shard: ShardResult = tether_api::parse::typed(v).map_err(|e| api_exit(&name, e))?;
        shards.push(shard);
    }
    let run = tether_api::dispersion_merge(&shards).map_err(|e| merge_exit(files, e))?;
    let summary = tether_api::dispersion_summary(&run);
    let (outputs, line) = summary_outputs(&run, &summary, out, samples_out, plot)?;
    output::write_all(&outputs)?;
    say(format_args!("merge: {line}"));
    Ok(0)
}

/// A merge error about one shard (`shards[2].samples[0].values[0]`) named by its file:
/// `shard 2 (FILE): samples[0].values[0]: …`.
fn merge_exit(files: &[String], e: tether_api::ApiError) -> Exit {
    let shard = e.path().and_then(|p| match p.segments() {
        [Segment::Key(k), Segment::Index(i), rest @ ..] if k == "shards" => Some((*i, rest)),
        _ => None,
    });
    match shard {
        Some((i, rest)) if i < files.len() => {
            let inner = rest.iter().fold(FieldPath::root(), |p, s| match s {
                Segment::Key(k) => p.key(k),
                Segment::Index(j) => p.index(*j),
            });
            let at = if inner.is_root() {
                String::new()
            } else {
                format!("{inner}: ")
            };
            Exit::input(format!("shard {i} ({}): {at}{}", files[i], e.message()))
        }
        _ => api_exit("merge", e),
    }
}
