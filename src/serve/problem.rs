//! RFC 9457 problem details (`application/problem+json`): every error answer of the service,
//! including invalid configs with the path of each bad field (as the CLI names them).

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use tether_api::ApiError;

/// One bad field of an invalid request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FieldError {
    /// The JSON path of the bad value (`system.tug_mass_kg`; empty: the document itself).
    pub path: String,
    /// What is wrong with it.
    pub message: String,
}

/// A problem details object (RFC 9457).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Problem {
    /// A URI reference naming the kind of problem (relative: `/problems/invalid-config`).
    #[serde(rename = "type")]
    pub kind: String,
    /// A short summary of the kind.
    pub title: String,
    /// The HTTP status code.
    pub status: u16,
    /// What went wrong with this request.
    pub detail: String,
    /// For an invalid config: each bad field.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<FieldError>,
    /// Seconds to wait before retrying (also sent as `Retry-After`).
    #[serde(skip)]
    pub retry_after: Option<u64>,
    /// A `WWW-Authenticate` challenge to send.
    #[serde(skip)]
    pub challenge: bool,
}

impl Problem {
    /// A problem of a kind (`invalid-config`), a status and a detail.
    pub fn new(status: StatusCode, kind: &str, title: &str, detail: impl Into<String>) -> Self {
        Self {
            kind: format!("/problems/{kind}"),
            title: title.into(),
            status: status.as_u16(),
            detail: detail.into(),
            errors: Vec::new(),
            retry_after: None,
            challenge: false,
        }
    }

    /// 503: every worker busy and the queue full.
    pub fn busy() -> Self {
        let mut p = Self::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "queue-full",
            "Service busy",
            "every worker is busy and the queue is full; retry later",
        );
        p.retry_after = Some(1);
        p
    }

    /// 503: the server is stopping.
    pub fn stopping() -> Self {
        let mut p = Self::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "shutting-down",
            "Shutting down",
            "the server is stopping; retry on its next start",
        );
        p.retry_after = Some(5);
        p
    }

    /// 504: the computation passed the time limit and was cancelled.
    pub fn timeout(limit: std::time::Duration) -> Self {
        Self::new(
            StatusCode::GATEWAY_TIMEOUT,
            "time-limit",
            "Time limit exceeded",
            format!(
                "the computation took longer than the time limit of {:.3} s and was cancelled; \
                 submit it as a job (POST /v1/jobs) instead",
                limit.as_secs_f64()
            ),
        )
    }

    /// 404 for a path or job that does not exist.
    pub fn not_found(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, "not-found", "Not found", detail)
    }

    /// 500: a fault of the server (a caught panic, a store failure), never user input.
    pub fn internal(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "Internal error",
            detail,
        )
    }

    /// 422 for a request document that is not valid JSON of the right shape, with a path.
    pub fn invalid(path: &str, message: &str) -> Self {
        let detail = if path.is_empty() {
            message.to_string()
        } else {
            format!("{path}: {message}")
        };
        let mut p = Self::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-config",
            "Invalid config",
            detail,
        );
        p.errors.push(FieldError {
            path: path.into(),
            message: message.into(),
        });
        p
    }

    /// The answer to a library error: invalid input 422 with its path, a failed run 422
    /// (the input could not be run), a cancelled run 503 (only the server cancels a
    /// synchronous call: on shutdown; a timeout is answered before).
    pub fn from_api(e: &ApiError) -> Self {
        match e {
            ApiError::Invalid { path, message, .. } => {
                let mut p = Self::invalid(&path.to_string(), message);
                // Every offending field of the document, the first being `detail`'s.
                p.errors = e
                    .issues()
                    .into_iter()
                    .map(|i| FieldError {
                        path: i.path.to_string(),
                        message: i.message,
                    })
                    .collect();
                p
            }
            ApiError::Cancelled => Self::stopping(),
            other => Self::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "run-failed",
                "Run failed",
                other.to_string(),
            ),
        }
    }

    /// The status as a `StatusCode`.
    pub fn status_code(&self) -> StatusCode {
        StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR)
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let body = serde_json::to_string(&self).unwrap_or_else(|_| {
            String::from(r#"{"type":"/problems/internal","title":"Internal error","status":500,"detail":""}"#)
        });
        let mut r = (self.status_code(), body).into_response();
        let h = r.headers_mut();
        h.insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/problem+json"),
        );
        if let Some(s) = self.retry_after {
            h.insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        if self.challenge {
            h.insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static("Bearer realm=\"tether-opt\""),
            );
        }
        r
    }
}
