//! The route table: every route's method, path, types and handler in one list, from which both
//! the router and the OpenAPI document are built, so the document describes what the server
//! does.

use std::sync::Arc;

use axum::response::Response;
use axum::routing::{delete, get, post};
use axum::Router;
use schemars::{JsonSchema, Schema, SchemaGenerator};
use tower_http::catch_panic::CatchPanicLayer;

use crate::handlers::{self, Health, ListQuery, NameQuery, SolveQuery};
use crate::jobs::JobView;
use crate::route::{any_json, schema, svg, text, Route};
use crate::state::App;
use crate::{auth, metrics, openapi, page};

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
    let kinds = crate::kinds::names();
    let descr: Vec<String> = crate::kinds::KINDS
        .iter()
        .map(|k| format!("`{}`: {}", k.name, k.summary))
        .collect();
    schemars::json_schema!({
        "type": "object",
        "description": "A job: its kind, its config and for `pareto` the number of points. \
                        `config` may be omitted: it is then `{}`, Table 1 with every default.",
        "properties": {
            "kind": {"type": "string", "enum": kinds, "description": descr.join("; ")},
            "config": {"allOf": [doc], "default": {},
                       "description": "The document the job runs (default `{}`: Table 1)."},
            "points": {"type": "integer", "minimum": 2, "maximum": tether_api::limits::MAX_PARETO_POINTS,
                       "description": "Points on the front (pareto only; default 20)."}
        },
        "required": ["kind"],
        "additionalProperties": false
    })
}

/// A list of jobs.
pub type JobList = Vec<JobView>;

const JSON: &str = "application/json";
/// Problems every JSON-body route may answer.
const BODY_PROBLEMS: &[u16] = &[400, 401, 408, 413, 415, 422, 503, 504];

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
        problems: &[401, 408, 413, 415, 422, 503],
        handler: || post(handlers::create_job),
    },
    Route {
        method: "get",
        path: "/v1/jobs",
        id: "listJobs",
        summary: "List jobs (summaries, newest first), a page at a time: `limit`, then `before` \
                  the last id of a page (the `Link: rel=next` header)",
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
        summary: "A job's state, progress, error and result size",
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
        id: "deleteJob",
        summary: "Remove a finished job and its result (409 while it is queued or running)",
        v1: true,
        body: None,
        query: None,
        ok: (204, &[]),
        problems: &[401, 404, 409, 503],
        handler: || delete(handlers::delete_job),
    },
    Route {
        method: "get",
        path: "/v1/jobs/{id}/result",
        id: "getJobResult",
        summary: "A succeeded job's result: exactly the CLI's JSON, streamed from the store \
                  (404 while it has none)",
        v1: true,
        body: None,
        query: None,
        ok: (200, &[(JSON, any_json)]),
        problems: &[401, 404, 503],
        handler: || get(handlers::job_result),
    },
    Route {
        method: "post",
        path: "/v1/jobs/{id}/cancel",
        id: "cancelJob",
        summary: "Cancel a job (a running one stops within a second; a finished one is left as \
                  it is)",
        v1: true,
        body: None,
        query: None,
        ok: (202, &[(JSON, schema::<JobView>)]),
        problems: &[401, 404, 503],
        handler: || post(handlers::cancel_job),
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
        handler: || get(openapi_json),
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

/// The OpenAPI document of [`ROUTES`] as an answer.
fn openapi_answer() -> Response {
    handlers::json_value(axum::http::StatusCode::OK, &openapi::document(ROUTES))
}

/// `GET /openapi.json`.
async fn openapi_json() -> Response {
    openapi_answer()
}

/// A request line longer than the limit: 414 as a problem (the listener checks the first
/// request of a connection before this; here the later ones of a keep-alive connection).
async fn uri_limit(
    axum::extract::State(max): axum::extract::State<usize>,
    req: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    use axum::response::IntoResponse;
    let len = req.uri().path_and_query().map_or(0, |p| p.as_str().len());
    if len > max {
        return crate::problem::Problem::new(
            axum::http::StatusCode::URI_TOO_LONG,
            "uri-too-long",
            "URI too long",
            format!("the request line is longer than {max} bytes"),
        )
        .into_response();
    }
    next.run(req).await
}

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
            app.limits.max_uri_bytes,
            uri_limit,
        ))
        .layer(axum::middleware::from_fn_with_state(
            Arc::clone(&app.metrics),
            metrics::track,
        ))
        .layer(CatchPanicLayer::custom(|_| {
            use axum::response::IntoResponse;
            crate::problem::Problem::internal("the handler panicked (a bug)").into_response()
        }))
        .with_state(app)
}
