//! The kinds of job `POST /v1/jobs` accepts — the one place a new kind is added: a name, what
//! it checks at submission, and what it runs on a worker (returning exactly the CLI's JSON),
//! or for a kind that splits into shards, how many, what one shard runs and how the shards'
//! documents merge into that JSON.

use serde_json::Value;
use tether_api::{limits, ApiError, Config, Document, Observer, Shard};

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
    /// How a job of this kind splits into shards that any worker of any replica runs
    /// (`None`: it always runs whole).
    pub split: Option<&'static Split>,
}

/// A kind's split into shards (docs/service.md, "Shards").
pub struct Split {
    /// The number of shards a job of this input runs as (`None`: this one runs whole).
    pub shards: fn(&Input) -> Option<u32>,
    /// Runs one shard of the job named by the first argument (as [`Kind::run`]): its
    /// document (JSON text), at most `limit` bytes; the observer may cancel.
    pub run: fn(&str, &Input, Shard, &dyn Observer, usize) -> Outcome,
    /// Merges the documents of shards `0..count`, read one at a time by the given function,
    /// into the job's result: exactly the JSON of [`Kind::run`] for the whole job, at most
    /// `limit` bytes.
    pub merge: fn(u32, &mut ShardReader<'_>, usize) -> Outcome,
}

/// A job's JSON, or why it has none.
pub type Outcome = Result<String, RunError>;

/// Reads the document of shard K (for [`Split::merge`]).
pub type ShardReader<'a> = dyn FnMut(u32) -> Outcome + 'a;

/// The samples one dispersion shard runs: a job of `samples` samples is split into
/// ⌈samples / SHARD_SAMPLES⌉ shards, at most [`MAX_SHARDS`].
pub const SHARD_SAMPLES: u64 = 2000;

/// The most shards one job is split into.
pub const MAX_SHARDS: u64 = 256;

/// The dispersion's shard count: [`SHARD_SAMPLES`] per shard, from 1 to [`MAX_SHARDS`]
/// shards; a rare-event dispersion (subset, importance) runs stage by stage and whole.
fn dispersion_shards(i: &Input) -> Option<u32> {
    let cfg = config(i).ok()?;
    let opts = tether_api::DispersionOptions::default();
    if tether_api::is_rare_event(&cfg, &opts) {
        return None;
    }
    let samples = tether_api::dispersion_settings(&cfg, &opts).ok()?.samples;
    let n = samples.div_ceil(SHARD_SAMPLES).clamp(1, MAX_SHARDS);
    u32::try_from(n).ok()
}

/// Shard K/N of a dispersion: the document `tether-opt dispersion CONFIG --shard K/N --out
/// FILE` writes.
fn dispersion_shard(_: &str, i: &Input, shard: Shard, obs: &dyn Observer, limit: usize) -> Outcome {
    let opts = tether_api::DispersionOptions {
        shard: Some(shard),
        ..tether_api::DispersionOptions::default()
    };
    result_json(&tether_api::dispersion_run(&config(i)?, &opts, obs)?, limit)
}

/// The summary of a dispersion's shards, as `tether-opt dispersion merge` prints it (equal,
/// bit for bit, to the summary of the whole run: docs/dispersion.md).
fn dispersion_merge(count: u32, shard: &mut ShardReader<'_>, limit: usize) -> Outcome {
    let mut docs = Vec::new();
    for k in 0..count {
        let v = tether_api::parse::document(shard(k)?.as_bytes())?;
        docs.push(tether_api::parse::typed::<tether_api::ShardResult>(v)?);
    }
    let run = tether_api::dispersion_merge(&docs)?;
    result_json(&tether_api::dispersion_summary(&run), limit)
}

/// The points one shard of a Pareto front solves (each shard also solves the front's two
/// ends again: 2 solves in [`PARETO_SHARD_POINTS`] + 2, more when the work optimum is searched
/// for).
pub const PARETO_SHARD_POINTS: u64 = 50;

/// A front's shard count: [`PARETO_SHARD_POINTS`] points per shard.
fn pareto_shards(i: &Input) -> Option<u32> {
    let n = (pareto_points(i) as u64)
        .div_ceil(PARETO_SHARD_POINTS)
        .clamp(1, MAX_SHARDS);
    u32::try_from(n).ok()
}

/// Shard K/N of a front: its points i ≡ K (mod N).
fn pareto_shard(name: &str, i: &Input, shard: Shard, obs: &dyn Observer, limit: usize) -> Outcome {
    let part = tether_api::pareto_shard(name, &config(i)?, pareto_points(i), shard, obs)?;
    result_json(&part, limit)
}

/// The front of a job's shards: exactly the whole job's.
fn pareto_merge(count: u32, shard: &mut ShardReader<'_>, limit: usize) -> Outcome {
    let mut docs = Vec::new();
    for k in 0..count {
        let v = tether_api::parse::document(shard(k)?.as_bytes())?;
        docs.push(tether_api::parse::typed::<tether_api::ParetoShardResponse>(
            v,
        )?);
    }
    result_json(&tether_api::pareto_merge(&docs)?, limit)
}

/// The Pareto front's split.
const PARETO_SPLIT: Split = Split {
    shards: pareto_shards,
    run: pareto_shard,
    merge: pareto_merge,
};

/// The dispersion's split.
const DISPERSION_SPLIT: Split = Split {
    shards: dispersion_shards,
    run: dispersion_shard,
    merge: dispersion_merge,
};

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

/// The checks a submission gets before it is queued: the document reads, its system is in
/// range, and a `law_plan` only goes to `simulate` (the rest is checked when the job runs: a
/// failed job then carries the problem).
fn check_config(i: &Input, kind: &str) -> Result<(), ApiError> {
    let cfg = config(i)?;
    cfg.refuse_law_plan(kind)?;
    limits::check_system(&cfg.system).map_err(|e| e.within("system"))
}

fn check_document(i: &Input, kind: &str) -> Result<(), ApiError> {
    let system = match document(i)? {
        Document::Config(c) => {
            if kind != "simulate" {
                c.refuse_law_plan(kind)?;
            }
            c.system
        }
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
        check: |i| no_points(i).and_then(|()| check_config(i, "solve")),
        least_bytes: unknown,
        run: |name, i, obs, limit| result_json(&tether_api::solve(name, &config(i)?, obs)?, limit),
        split: None,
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
            check_config(i, "pareto")
        },
        least_bytes: unknown,
        run: |name, i, obs, limit| {
            let front = tether_api::pareto(name, &config(i)?, pareto_points(i), obs)?;
            result_json(&front, limit)
        },
        split: Some(&PARETO_SPLIT),
    },
    Kind {
        name: "simulate",
        summary: "tether-opt simulate of one config or solve result",
        points: None,
        check: |i| no_points(i).and_then(|()| check_document(i, "simulate")),
        least_bytes: simulate_bytes,
        run: |name, i, _, limit| result_json(&tether_api::simulate(name, &document(i)?)?, limit),
        split: None,
    },
    Kind {
        name: "verify",
        summary: "tether-opt verify of one config or solve result",
        points: None,
        check: |i| no_points(i).and_then(|()| check_document(i, "verify")),
        least_bytes: unknown,
        run: |name, i, obs, limit| {
            result_json(&tether_api::verify(name, &document(i)?, obs)?, limit)
        },
        split: None,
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
        split: Some(&DISPERSION_SPLIT),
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
