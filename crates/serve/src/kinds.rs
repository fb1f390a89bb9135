//! The kinds of job `POST /v1/jobs` accepts — the one place a new kind is added: a name, what
//! it checks at submission, and what it runs on a worker (returning exactly the CLI's JSON).

use serde_json::Value;
use tether_api::{limits, ApiError, Config, Document, Observer};

use crate::json::{self, Refused};

/// A job's input: the config document and, for the kinds that take one, a point count.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The document (a config, or for `simulate`/`verify` a `solve` result).
    pub config: Value,
    /// Points on a front (`pareto`).
    pub points: Option<usize>,
}

/// Why a job gave no result.
#[derive(Debug)]
pub enum RunError {
    /// The library's error (invalid input found when it ran, a failed run, a cancel).
    Api(ApiError),
    /// The result is larger than the store keeps for one job (the limit, bytes).
    TooLarge(usize),
}

impl From<ApiError> for RunError {
    fn from(e: ApiError) -> Self {
        Self::Api(e)
    }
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
    /// The fewest bytes its result can take, where the input tells (a simulation's samples):
    /// a job whose result surely passes the limit is refused at submission.
    /// With the field of the input that decides it (relative to the config).
    pub least_bytes: fn(&Input) -> Option<(u64, &'static str)>,
    /// Runs the job, named `name`, on a worker; the observer hears progress and may cancel.
    /// Its JSON may take at most `limit` bytes.
    pub run: fn(&str, &Input, &dyn Observer, usize) -> Result<String, RunError>,
}

/// Exactly the CLI's JSON (pretty, a trailing newline), as a library error if it fails.
pub fn cli_json<T: serde::Serialize>(v: &T) -> Result<String, ApiError> {
    json::pretty(v).map_err(|e| ApiError::failed(format!("could not serialise the result: {e}")))
}

/// [`cli_json`] within `limit` bytes.
fn result_json<T: serde::Serialize>(v: &T, limit: usize) -> Result<String, RunError> {
    json::pretty_within(v, limit).map_err(|e| match e {
        Refused::TooLarge(n) => RunError::TooLarge(n),
        Refused::Json(e) => RunError::Api(ApiError::failed(format!(
            "could not serialise the result: {e}"
        ))),
    })
}

fn config(i: &Input) -> Result<Config, ApiError> {
    Config::from_value(i.config.clone())
}

fn document(i: &Input) -> Result<Document, ApiError> {
    Document::from_value(i.config.clone())
}

/// The checks a submission gets before it is queued: the document reads, and its system is
/// in range (the rest is checked when the job runs: a failed job then carries the problem).
fn check_config(i: &Input) -> Result<(), ApiError> {
    limits::check_system(&config(i)?.system).map_err(|e| e.within("system"))
}

fn check_document(i: &Input) -> Result<(), ApiError> {
    let system = match document(i)? {
        Document::Config(c) => c.system,
        Document::Result(r) => r.system,
    };
    limits::check_system(&system).map_err(|e| e.within("system"))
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

fn unknown(_: &Input) -> Option<(u64, &'static str)> {
    None
}

/// The bytes of the smallest trajectory sample in the result's JSON (every value 0).
fn least_sample_bytes() -> u64 {
    let zero = tether_api::Sample {
        time_s: 0.0,
        tug_position_m: 0.0,
        debris_position_m: 0.0,
        tug_velocity_mps: 0.0,
        debris_velocity_mps: 0.0,
        length_m: 0.0,
        tension_n: 0.0,
        kind: tether_api::SampleKind::default(),
    };
    serde_json::to_string_pretty(&zero).map_or(0, |s| s.len() as u64)
}

/// A simulation's trajectory: `duration_s / output_step_s` samples at least (the run stops at
/// docking or at `duration_s`; an early collision stop is not known before the run), each
/// at least [`least_sample_bytes`].
fn simulate_bytes(i: &Input) -> Option<(u64, &'static str)> {
    let (duration, step) = match document(i).ok()? {
        Document::Config(c) => (c.system.duration_s, c.simulation.output_step_s),
        Document::Result(r) => (
            r.system.duration_s,
            Config::default().simulation.output_step_s,
        ),
    };
    let samples = duration / step;
    (samples.is_finite() && samples >= 0.0).then(|| {
        let bytes = (samples.floor() as u64).saturating_mul(least_sample_bytes());
        (bytes, "simulation.output_step_s")
    })
}

/// Every kind of job. To add one, add an entry here.
pub const KINDS: &[Kind] = &[
    Kind {
        name: "solve",
        summary: "tether-opt solve: the rigid optimiser, or with optimise.model = \
                  \"viscoelastic\" the capture-scenario threshold (min_thrust) or design \
                  (peak_tension: a feedforward law, or the gains of a tension_feedback law)",
        points: None,
        check: |i| no_points(i).and_then(|()| check_config(i)),
        least_bytes: unknown,
        run: |name, i, obs, limit| result_json(&tether_api::solve(name, &config(i)?, obs)?, limit),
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
        least_bytes: unknown,
        run: |name, i, obs, limit| {
            let front = tether_api::pareto(name, &config(i)?, pareto_points(i), obs)?;
            result_json(&front, limit)
        },
    },
    Kind {
        name: "simulate",
        summary: "tether-opt simulate of one config or solve result",
        points: None,
        check: |i| no_points(i).and_then(|()| check_document(i)),
        least_bytes: simulate_bytes,
        run: |name, i, _, limit| result_json(&tether_api::simulate(name, &document(i)?)?, limit),
    },
    Kind {
        name: "verify",
        summary: "tether-opt verify of one config or solve result",
        points: None,
        check: |i| no_points(i).and_then(|()| check_document(i)),
        least_bytes: unknown,
        run: |name, i, obs, limit| {
            result_json(&tether_api::verify(name, &document(i)?, obs)?, limit)
        },
    },
    Kind {
        name: "dispersion",
        summary: "tether-opt dispersion: the Monte Carlo summary of the config's `dispersion` \
                  section (failure probabilities with Clopper-Pearson intervals, quantiles, \
                  worst samples, sensitivities), or with `method` subset or importance the \
                  rare-event estimate per failure mode and its most probable failure point",
        points: None,
        check: |i| {
            no_points(i)?;
            let cfg = config(i)?;
            tether_api::dispersion_settings(&cfg, &tether_api::DispersionOptions::default())
                .map(|_| ())
        },
        least_bytes: unknown,
        run: |_, i, obs, limit| {
            let cfg = config(i)?;
            let opts = tether_api::DispersionOptions::default();
            if tether_api::is_rare_event(&cfg, &opts) {
                return result_json(&tether_api::dispersion_rare(&cfg, &opts, obs)?, limit);
            }
            let run = tether_api::dispersion_run(&cfg, &opts, obs)?;
            result_json(
                &tether_api::dispersion_whole_summary(&cfg, &opts, &run, obs)?,
                limit,
            )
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
