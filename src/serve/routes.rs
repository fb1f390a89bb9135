//! The route table: every route's method, path, types and handler in one list, from which both
//! the router and the OpenAPI document are built, so the document describes what the server
//! does.

use std::sync::Arc;

use axum::routing::{delete, get, post, MethodRouter};
use axum::Router;
use schemars::{JsonSchema, Schema, SchemaGenerator};
use tower_http::catch_panic::CatchPanicLayer;

use super::handlers::{self, Health, ListQuery, NameQuery, SolveQuery};
use super::jobs::JobView;
use super::state::App;
use super::{auth, metrics, page};

/// A schema from a generator (`$ref` into the document's components).
pub type SchemaFn = fn(&mut SchemaGenerator) -> Schema;

/// The schema of `T`.
pub fn schema<T: JsonSchema>(g: &mut SchemaGenerator) -> Schema {
    g.subschema_for::<T>()
}

/// A request document: a config, or a `solve` result read back.
#[derive(JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
pub enum DocumentSchema {
    /// A config.
    Config(Box<tether_api::Config>),
    /// A `solve` result.
    Result(tether_api::SolveResponse),
}

/// A job request: `kind`, `config`, and `points` for a front.
pub fn job_request(g: &mut SchemaGenerator) -> Schema {
    let doc = g.subschema_for::<DocumentSchema>();
    let kinds = super::kinds::names();
    let descr: Vec<String> = super::kinds::KINDS
        .iter()
        .map(|k| format!("`{}`: {}", k.name, k.summary))
        .collect();
    schemars::json_schema!({
        "type": "object",
        "description": "A job: its kind, its config (default: Table 1) and for `pareto` the number of points.",
        "properties": {
            "kind": {"type": "string", "enum": kinds, "description": descr.join("; ")},
            "config": doc,
            "points": {"type": "integer", "minimum": 2, "maximum": tether_api::limits::MAX_PARETO_POINTS,
                       "description": "Points on the front (pareto only; default 20)."}
        },
        "required": ["kind"],
        "additionalProperties": false
    })
}

/// A list of jobs.
pub type JobList = Vec<JobView>;

/// An SVG image.
pub fn svg(_: &mut SchemaGenerator) -> Schema {
    schemars::json_schema!({"type": "string", "description": "An SVG document."})
}

/// Text.
pub fn text(_: &mut SchemaGenerator) -> Schema {
    schemars::json_schema!({"type": "string"})
}

/// One route.
pub struct Route {
    /// `get`, `post` or `delete`.
    pub method: &'static str,
    /// Its path (axum's and OpenAPI's `{param}` syntax).
    pub path: &'static str,
    /// Its OpenAPI operation id.
    pub id: &'static str,
    /// What it does.
    pub summary: &'static str,
    /// Whether it is under `/v1` (the token applies).
    pub v1: bool,
    /// The request body's schema (JSON), if it takes one.
    pub body: Option<SchemaFn>,
    /// The query's schema (an object whose properties are the parameters).
    pub query: Option<SchemaFn>,
    /// The success status and its content types with schemas.
    pub ok: (u16, &'static [(&'static str, SchemaFn)]),
    /// The problem statuses it may answer.
    pub problems: &'static [u16],
    /// The handler.
    pub handler: fn() -> MethodRouter<Arc<App>>,
}

const JSON: &str = "application/json";
/// Problems every JSON-body route may answer.
const BODY_PROBLEMS: &[u16] = &[400, 401, 413, 415, 422, 503, 504];

/// Every route of the service.
pub const ROUTES: &[Route] = &[
    Route {
        method: "post",
        path: "/v1/simulate",
        id: "simulate",
        summary: "Simulate a config or a solve result (tether-opt simulate)",
        v1: true,
        body: Some(schema::<DocumentSchema>),
        query: Some(schema::<NameQuery>),
        ok: (200, &[(JSON, schema::<tether_api::SimulateResponse>)]),
        problems: BODY_PROBLEMS,
        handler: || post(handlers::simulate),
    },
    Route {
        method: "post",
        path: "/v1/solve",
        id: "solve",
        summary: "Optimise a law (tether-opt solve); with ?plot=svg its figure",
        v1: true,
        body: Some(schema::<tether_api::Config>),
        query: Some(schema::<SolveQuery>),
        ok: (
            200,
            &[
                (JSON, schema::<tether_api::SolveResponse>),
                ("image/svg+xml", svg),
            ],
        ),
        problems: BODY_PROBLEMS,
        handler: || post(handlers::solve),
    },
    Route {
        method: "post",
        path: "/v1/verify",
        id: "verify",
        summary: "Verify a law over the whole manoeuvre (tether-opt verify)",
        v1: true,
        body: Some(schema::<DocumentSchema>),
        query: Some(schema::<NameQuery>),
        ok: (200, &[(JSON, schema::<tether_api::VerifyReport>)]),
        problems: BODY_PROBLEMS,
        handler: || post(handlers::verify),
    },
    Route {
        method: "post",
        path: "/v1/jobs",
        id: "createJob",
        summary: "Submit a long job; 202 with Location",
        v1: true,
        body: Some(job_request),
        query: None,
        ok: (202, &[(JSON, schema::<JobView>)]),
        problems: &[401, 413, 415, 422, 503],
        handler: || post(handlers::create_job),
    },
    Route {
        method: "get",
        path: "/v1/jobs",
        id: "listJobs",
        summary: "List jobs, newest first",
        v1: true,
        body: None,
        query: Some(schema::<ListQuery>),
        ok: (200, &[(JSON, schema::<JobList>)]),
        problems: &[400, 401, 503],
        handler: || get(handlers::list_jobs),
    },
    Route {
        method: "get",
        path: "/v1/jobs/{id}",
        id: "getJob",
        summary: "A job's state, progress and result",
        v1: true,
        body: None,
        query: None,
        ok: (200, &[(JSON, schema::<JobView>)]),
        problems: &[401, 404, 503],
        handler: || get(handlers::get_job),
    },
    Route {
        method: "delete",
        path: "/v1/jobs/{id}",
        id: "cancelJob",
        summary: "Cancel a job (it stops within a second)",
        v1: true,
        body: None,
        query: None,
        ok: (202, &[(JSON, schema::<JobView>)]),
        problems: &[401, 404, 503],
        handler: || delete(handlers::cancel_job),
    },
    Route {
        method: "get",
        path: "/livez",
        id: "livez",
        summary: "Liveness",
        v1: false,
        body: None,
        query: None,
        ok: (200, &[(JSON, schema::<Health>)]),
        problems: &[],
        handler: || get(handlers::livez),
    },
    Route {
        method: "get",
        path: "/readyz",
        id: "readyz",
        summary: "Readiness: 503 while the store is unavailable or the queue full",
        v1: false,
        body: None,
        query: None,
        ok: (200, &[(JSON, schema::<Health>)]),
        problems: &[503],
        handler: || get(handlers::readyz),
    },
    Route {
        method: "get",
        path: "/metrics",
        id: "metrics",
        summary: "Prometheus metrics (text exposition format)",
        v1: false,
        body: None,
        query: None,
        ok: (200, &[("text/plain", text)]),
        problems: &[],
        handler: || get(handlers::metrics),
    },
    Route {
        method: "get",
        path: "/openapi.json",
        id: "openapi",
        summary: "This OpenAPI document",
        v1: false,
        body: None,
        query: None,
        ok: (200, &[(JSON, text)]),
        problems: &[],
        handler: || get(handlers::openapi),
    },
    Route {
        method: "get",
        path: "/",
        id: "page",
        summary: "The page: a form to solve and verify in the browser",
        v1: false,
        body: None,
        query: None,
        ok: (200, &[("text/html", text)]),
        problems: &[],
        handler: || get(page::index),
    },
];

/// The service's router: every route of [`ROUTES`], the token on `/v1`, metrics on all, and
/// caught panics answered as 500 problems.
pub fn router(app: Arc<App>) -> Router {
    let mut v1 = Router::new();
    let mut open = Router::new();
    for r in ROUTES {
        if r.v1 {
            v1 = v1.route(r.path, (r.handler)());
        } else {
            open = open.route(r.path, (r.handler)());
        }
    }
    let v1 = v1.route_layer(axum::middleware::from_fn_with_state(
        Arc::clone(&app),
        auth::require_token,
    ));
    open.merge(v1)
        .fallback(handlers::fallback)
        .method_not_allowed_fallback(handlers::method_not_allowed)
        .layer(axum::middleware::from_fn_with_state(
            Arc::clone(&app),
            metrics::track,
        ))
        .layer(CatchPanicLayer::custom(|_| {
            use axum::response::IntoResponse;
            super::problem::Problem::internal("the handler panicked (a bug)").into_response()
        }))
        .with_state(app)
}
