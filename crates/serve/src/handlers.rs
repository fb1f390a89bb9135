//! The handlers: synchronous `simulate`, `solve` (JSON or its figure as SVG) and `verify`;
//! jobs (submit, list, state, result, cancel, delete); health and metrics. Each answers
//! exactly the CLI's JSON or a problem.

use std::sync::Arc;

use axum::extract::rejection::QueryRejection;
use axum::extract::{Path, Query, Request, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use schemars::JsonSchema;
use serde::Deserialize;
use serde_json::Value;
use tether_api::{ApiError, Config, Document};

use crate::body::json_bytes;
use crate::jobs::store_problem;
use crate::kinds::{self, cli_json, Input};
use crate::metrics::Gauges;
use crate::problem::Problem;
use crate::state::App;
use crate::stream::result_body;

/// The name a request's result carries in its `config` field (the CLI puts the file name
/// there).
#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
pub struct NameQuery {
    /// The config's name in the result (default `request`).
    pub name: Option<String>,
}

/// What `POST /v1/solve` answers with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PlotFormat {
    /// The figure `tether-opt solve --plot` draws, as SVG.
    Svg,
}

/// Query of `POST /v1/solve`.
#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
pub struct SolveQuery {
    /// The config's name in the result (default `request`).
    pub name: Option<String>,
    /// `svg`: answer with the figure instead of the JSON.
    pub plot: Option<PlotFormat>,
}

/// Query of `GET /v1/jobs`.
#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
pub struct ListQuery {
    /// At most this many jobs, newest first (default 100, at most 1000).
    pub limit: Option<u32>,
    /// The last id of the previous page: this page lists the jobs after it (older, smaller
    /// ids). The `Link` header of a full page names the next one.
    pub after: Option<i64>,
}

fn query<T: Default>(q: Result<Query<T>, QueryRejection>) -> Result<T, Problem> {
    q.map(|Query(v)| v).map_err(|e| {
        Problem::new(
            StatusCode::BAD_REQUEST,
            "bad-query",
            "Bad query string",
            e.body_text(),
        )
    })
}

fn name_of(name: Option<String>) -> String {
    name.filter(|n| !n.is_empty())
        .unwrap_or_else(|| "request".into())
}

/// A 200 with a JSON body.
fn json_ok(body: String) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        body,
    )
        .into_response()
}

/// A JSON answer of `v` with `status`.
pub fn json_value<T: serde::Serialize>(status: StatusCode, v: &T) -> Response {
    match cli_json(v) {
        Ok(s) => (status, json_ok(s)).into_response(),
        Err(e) => Problem::internal(e.to_string()).into_response(),
    }
}

/// `POST /v1/simulate`.
pub async fn simulate(
    State(app): State<Arc<App>>,
    q: Result<Query<NameQuery>, QueryRejection>,
    req: Request,
) -> Result<Response, Problem> {
    let name = name_of(query(q)?.name);
    let bytes = json_bytes(req, &app.limits).await?;
    let body = app
        .compute(move |_| {
            let doc = Document::from_bytes(&bytes)?;
            cli_json(&tether_api::simulate(&name, &doc)?)
        })
        .await?;
    Ok(json_ok(body))
}

/// `POST /v1/solve` (`?plot=svg`: the figure).
pub async fn solve(
    State(app): State<Arc<App>>,
    q: Result<Query<SolveQuery>, QueryRejection>,
    req: Request,
) -> Result<Response, Problem> {
    let q = query(q)?;
    let name = name_of(q.name);
    let plot = q.plot.is_some();
    let bytes = json_bytes(req, &app.limits).await?;
    let figure = app.figure;
    let body = app
        .compute(move |obs| {
            let cfg = Config::from_bytes(&bytes)?;
            let r = tether_api::solve(&name, &cfg, obs)?;
            if plot {
                figure(&cfg, &r).map_err(ApiError::failed)
            } else {
                cli_json(&r)
            }
        })
        .await?;
    if plot {
        Ok((
            [(
                header::CONTENT_TYPE,
                HeaderValue::from_static("image/svg+xml"),
            )],
            body,
        )
            .into_response())
    } else {
        Ok(json_ok(body))
    }
}

/// `POST /v1/verify`.
pub async fn verify(
    State(app): State<Arc<App>>,
    q: Result<Query<NameQuery>, QueryRejection>,
    req: Request,
) -> Result<Response, Problem> {
    let name = name_of(query(q)?.name);
    let bytes = json_bytes(req, &app.limits).await?;
    let body = app
        .compute(move |obs| {
            let doc = Document::from_bytes(&bytes)?;
            cli_json(&tether_api::verify(&name, &doc, obs)?)
        })
        .await?;
    Ok(json_ok(body))
}

/// Reads a job request `{"kind", "config", "points"}` strictly.
fn job_request(bytes: &[u8]) -> Result<(&'static kinds::Kind, Input), ApiError> {
    let Value::Object(mut map) = tether_api::parse::document(bytes)? else {
        return Err(ApiError::invalid("", "expected a JSON object"));
    };
    if let Some(k) = map
        .keys()
        .find(|k| !["kind", "config", "points"].contains(&k.as_str()))
    {
        return Err(ApiError::invalid(
            k.as_str(),
            "unknown field: a job has `kind`, `config` and (for pareto) `points`",
        ));
    }
    let kind = match map.remove("kind") {
        Some(Value::String(s)) => kinds::find(&s).ok_or_else(|| {
            ApiError::invalid(
                "kind",
                format!("unknown kind \"{s}\": expected one of {:?}", kinds::names()),
            )
        })?,
        Some(other) => {
            return Err(ApiError::invalid(
                "kind",
                format!("must be a string, got {other}"),
            ))
        }
        None => {
            return Err(ApiError::invalid(
                "kind",
                format!("missing: one of {:?}", kinds::names()),
            ))
        }
    };
    let config = match map.remove("config") {
        None => Value::Object(serde_json::Map::new()),
        Some(v @ Value::Object(_)) => v,
        Some(other) => {
            return Err(ApiError::invalid(
                "config",
                format!("must be an object, got {other}"),
            ))
        }
    };
    let points = match map.remove("points") {
        None => None,
        Some(v) => Some(
            v.as_u64()
                .and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| {
                    ApiError::invalid("points", format!("must be a whole number, got {v}"))
                })?,
        ),
    };
    if points.is_some() && kind.points.is_none() {
        return Err(ApiError::invalid(
            "points",
            format!("a `{}` job takes no `points`", kind.name),
        ));
    }
    Ok((kind, Input { config, points }))
}

/// Runs store work (SQLite writes wait for the disk) off the async threads.
async fn blocking<T: Send + 'static>(
    app: &Arc<App>,
    f: impl FnOnce(&App) -> Result<T, Problem> + Send + 'static,
) -> Result<T, Problem> {
    let a = Arc::clone(app);
    tokio::task::spawn_blocking(move || f(&a))
        .await
        .unwrap_or_else(|_| Err(Problem::internal("the store call panicked (a bug)")))
}

/// `POST /v1/jobs`: 202 with `Location`.
pub async fn create_job(State(app): State<Arc<App>>, req: Request) -> Result<Response, Problem> {
    let bytes = json_bytes(req, &app.limits).await?;
    let (id, view) = blocking(&app, move |app| {
        let (kind, input) = job_request(&bytes).map_err(|e| Problem::from_api(&e))?;
        let id = app.jobs.submit(kind, &input)?;
        Ok((id, app.jobs.get(id)?))
    })
    .await?;
    let mut r = json_value(StatusCode::ACCEPTED, &view);
    if let Ok(v) = HeaderValue::from_str(&format!("/v1/jobs/{id}")) {
        r.headers_mut().insert(header::LOCATION, v);
    }
    Ok(r)
}

fn job_id(raw: &str) -> Result<i64, Problem> {
    raw.parse::<i64>()
        .map_err(|_| Problem::not_found(format!("no job {raw}")))
}

/// The most jobs one page of `GET /v1/jobs` lists.
const MAX_PAGE: u32 = 1000;

/// `GET /v1/jobs`: summaries, newest first, a page at a time (`Link: rel="next"` while a page
/// is full).
pub async fn list_jobs(
    State(app): State<Arc<App>>,
    q: Result<Query<ListQuery>, QueryRejection>,
) -> Result<Response, Problem> {
    let q = query(q)?;
    let limit = q.limit.unwrap_or(100).clamp(1, MAX_PAGE);
    let after = q.after;
    let jobs = blocking(&app, move |app| app.jobs.list(after, limit as usize)).await?;
    let next = jobs
        .last()
        .filter(|_| jobs.len() == limit as usize)
        .map(|j| format!("</v1/jobs?limit={limit}&after={}>; rel=\"next\"", j.id));
    let mut r = json_value(StatusCode::OK, &jobs);
    if let Some(v) = next.and_then(|n| HeaderValue::from_str(&n).ok()) {
        r.headers_mut().insert(header::LINK, v);
    }
    Ok(r)
}

/// `GET /v1/jobs/{id}`.
pub async fn get_job(
    State(app): State<Arc<App>>,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let id = job_id(&id)?;
    let view = blocking(&app, move |app| app.jobs.get(id)).await?;
    Ok(json_value(StatusCode::OK, &view))
}

/// `GET /v1/jobs/{id}/result`: the result streamed from the store, one chunk at a time.
pub async fn job_result(
    State(app): State<Arc<App>>,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let id = job_id(&id)?;
    let view = blocking(&app, move |app| app.jobs.get(id)).await?;
    let Some(bytes) = view.result_bytes else {
        return Err(Problem::not_found(format!(
            "job {id} has no result: it is {}",
            view.state.as_str()
        )));
    };
    // The first chunk is read before answering, so that a store failure is a 503.
    let a = Arc::clone(&app);
    let first = tokio::task::spawn_blocking(move || a.jobs.result_chunk(id, 0))
        .await
        .unwrap_or_else(|_| Ok(None))
        .map_err(|e| store_problem(&e))?;
    let Some(first) = first else {
        return Err(Problem::not_found(format!("job {id} has no result")));
    };
    let mut r = Response::new(result_body(Arc::clone(&app.jobs), id, first));
    let h = r.headers_mut();
    h.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    h.insert(header::CONTENT_LENGTH, HeaderValue::from(bytes));
    Ok(r)
}

/// `POST /v1/jobs/{id}/cancel`: 202 with the job (its state becomes `cancelled` within a
/// second; a finished job is left as it is).
pub async fn cancel_job(
    State(app): State<Arc<App>>,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let id = job_id(&id)?;
    let view = blocking(&app, move |app| app.jobs.cancel(id)).await?;
    Ok(json_value(StatusCode::ACCEPTED, &view))
}

/// `DELETE /v1/jobs/{id}`: 204 once a finished job and its result are removed; 409 while it
/// is queued or running.
pub async fn delete_job(
    State(app): State<Arc<App>>,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let id = job_id(&id)?;
    blocking(&app, move |app| app.jobs.delete(id)).await?;
    Ok(StatusCode::NO_CONTENT.into_response())
}

/// The answer of `/livez` and `/readyz`.
#[derive(Debug, Clone, serde::Serialize, JsonSchema)]
pub struct Health {
    /// `ok`, or what is wrong.
    pub status: String,
    /// Tasks waiting for a worker.
    pub queue_depth: usize,
    /// Tasks that may wait.
    pub queue_capacity: usize,
}

fn health(app: &App, status: &str) -> Health {
    Health {
        status: status.into(),
        queue_depth: app.pool.depth(),
        queue_capacity: app.pool.capacity(),
    }
}

/// `GET /livez`: the process answers.
pub async fn livez(State(app): State<Arc<App>>) -> Response {
    json_value(StatusCode::OK, &health(&app, "ok"))
}

/// `GET /readyz`: 503 while the store is unavailable or the queue full.
pub async fn readyz(State(app): State<Arc<App>>) -> Response {
    let a = Arc::clone(&app);
    let store_ok = tokio::task::spawn_blocking(move || a.jobs.store_healthy())
        .await
        .unwrap_or(false);
    let why = if !store_ok {
        Some("the job store is unavailable")
    } else if app.pool.is_full() {
        Some("the queue is full")
    } else {
        None
    };
    match why {
        None => json_value(StatusCode::OK, &health(&app, "ok")),
        Some(w) => {
            let mut p = Problem::new(StatusCode::SERVICE_UNAVAILABLE, "not-ready", "Not ready", w);
            p.retry_after = Some(1);
            p.into_response()
        }
    }
}

/// `GET /metrics`.
pub async fn metrics(State(app): State<Arc<App>>) -> Response {
    let a = Arc::clone(&app);
    let text = tokio::task::spawn_blocking(move || {
        a.metrics.render(&Gauges {
            queue_depth: a.pool.depth(),
            queue_capacity: a.pool.capacity(),
            busy: a.pool.busy(),
            workers: a.pool.workers(),
            connections: a.metrics.connections(),
            jobs: a.jobs.counts().ok(),
            replica: a.jobs.replica(),
        })
    })
    .await
    .unwrap_or_default();
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
        )],
        text,
    )
        .into_response()
}

/// Anything else: 404 as a problem.
pub async fn fallback(req: Request) -> Problem {
    Problem::not_found(format!("no route {} {}", req.method(), req.uri().path()))
}

/// A known path with another method: 405 as a problem.
pub async fn method_not_allowed(req: Request) -> Problem {
    Problem::new(
        StatusCode::METHOD_NOT_ALLOWED,
        "method-not-allowed",
        "Method not allowed",
        format!("{} does not take {}", req.uri().path(), req.method()),
    )
}
