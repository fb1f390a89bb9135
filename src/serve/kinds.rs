//! The kinds of job `POST /v1/jobs` accepts — the one place a new kind is added: a name, what
//! it checks at submission, and what it runs on a worker (returning exactly the CLI's JSON).

use serde_json::Value;
use tether_api::{limits, ApiError, Config, Document};
use tether_optim::Observer;

/// A job's input: the config document and, for the kinds that take one, a point count.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The document (a config, or for `simulate`/`verify` a `solve` result).
    pub config: Value,
    /// Points on a front (`pareto`).
    pub points: Option<usize>,
}

/// One kind of job.
pub struct Kind {
    /// Its name in `{"kind": ...}`.
    pub name: &'static str,
    /// What it does, for the OpenAPI document.
    pub summary: &'static str,
    /// Whether it takes `points` (and its default).
    pub points: Option<usize>,
    /// Reads the input: invalid input is refused at submission (422) with its path.
    pub check: fn(&Input) -> Result<(), ApiError>,
    /// Runs the job, named `name`, on a worker; the observer hears progress and may cancel.
    pub run: fn(&str, &Input, &dyn Observer) -> Result<String, ApiError>,
}

/// Exactly the CLI's JSON (pretty, a trailing newline).
pub fn cli_json<T: serde::Serialize>(v: &T) -> Result<String, ApiError> {
    crate::output::json(v).map_err(|e| ApiError::failed(e.message))
}

fn config(i: &Input) -> Result<Config, ApiError> {
    Config::from_value(i.config.clone())
}

fn document(i: &Input) -> Result<Document, ApiError> {
    Document::from_value(i.config.clone())
}

/// The checks a submission gets before it is queued: the document reads, and its system is
/// in range (the rest is checked when the job runs: a failed job then carries the problem).
fn check_system(system: &tether_sim::SystemParams) -> Result<(), ApiError> {
    limits::check_system(system).map_err(|e| e.within("system"))
}

fn check_config(i: &Input) -> Result<(), ApiError> {
    check_system(&config(i)?.system)
}

fn check_document(i: &Input) -> Result<(), ApiError> {
    match document(i)? {
        Document::Config(c) => check_system(&c.system),
        Document::Result(r) => check_system(&r.system),
    }
}

fn no_points(i: &Input) -> Result<(), ApiError> {
    match i.points {
        Some(_) => Err(ApiError::invalid(
            "points",
            "only a `pareto` job takes `points`",
        )),
        None => Ok(()),
    }
}

fn pareto_points(i: &Input) -> usize {
    i.points.unwrap_or(20)
}

/// Every kind of job. To add one, add an entry here.
pub const KINDS: &[Kind] = &[
    Kind {
        name: "solve",
        summary: "tether-opt solve: the rigid optimiser, or with optimise.model = \
                  \"viscoelastic\" the capture-scenario threshold (min_thrust) or design \
                  (peak_tension)",
        points: None,
        check: |i| no_points(i).and_then(|()| check_config(i)),
        run: |name, i, obs| cli_json(&tether_api::solve(name, &config(i)?, obs)?),
    },
    Kind {
        name: "pareto",
        summary: "tether-opt pareto: the front of peak tension against work, `points` points \
                  (default 20)",
        points: Some(20),
        check: |i| {
            let n = pareto_points(i);
            if !(2..=limits::MAX_PARETO_POINTS).contains(&n) {
                return Err(ApiError::invalid(
                    "points",
                    format!("must be from 2 to {}, got {n}", limits::MAX_PARETO_POINTS),
                ));
            }
            check_config(i)
        },
        run: |name, i, obs| {
            cli_json(&tether_api::pareto(
                name,
                &config(i)?,
                pareto_points(i),
                obs,
            )?)
        },
    },
    Kind {
        name: "simulate",
        summary: "tether-opt simulate of one config or solve result",
        points: None,
        check: |i| no_points(i).and_then(|()| check_document(i)),
        run: |name, i, _| cli_json(&tether_api::simulate(name, &document(i)?)?),
    },
    Kind {
        name: "verify",
        summary: "tether-opt verify of one config or solve result",
        points: None,
        check: |i| no_points(i).and_then(|()| check_document(i)),
        run: |name, i, obs| cli_json(&tether_api::verify(name, &document(i)?, obs)?),
    },
    Kind {
        name: "dispersion",
        summary: "tether-opt dispersion: the Monte Carlo summary of the config's `dispersion` \
                  section (failure probabilities with Clopper-Pearson intervals, quantiles, \
                  worst samples, sensitivities)",
        points: None,
        check: |i| {
            no_points(i)?;
            let cfg = config(i)?;
            tether_api::dispersion_settings(&cfg, &tether_api::DispersionOptions::default())
                .map(|_| ())
        },
        run: |_, i, obs| {
            let run = tether_api::dispersion_run(
                &config(i)?,
                &tether_api::DispersionOptions::default(),
                obs,
            )?;
            cli_json(&tether_api::dispersion_summary(&run))
        },
    },
];

/// The kind named `name`.
pub fn find(name: &str) -> Option<&'static Kind> {
    KINDS.iter().find(|k| k.name == name)
}

/// The names of every kind, for messages and the schema.
pub fn names() -> Vec<&'static str> {
    KINDS.iter().map(|k| k.name).collect()
}
