//! Reading a request body: `Content-Type: application/json` (415 otherwise), at most the
//! body limit (413 otherwise) and within the body timeout (408 otherwise). The bytes are
//! parsed later, strictly, by `tether-api`.

use axum::body::Bytes;
use axum::extract::Request;
use axum::http::{header, StatusCode};

use crate::options::Limits;
use crate::problem::Problem;

/// Whether a `Content-Type` value names JSON (`application/json`, any parameters).
pub fn is_json(value: &str) -> bool {
    let essence = value.split(';').next().unwrap_or("").trim();
    essence.eq_ignore_ascii_case("application/json")
}

fn too_large(limit: usize) -> Problem {
    Problem::new(
        StatusCode::PAYLOAD_TOO_LARGE,
        "body-too-large",
        "Request body too large",
        format!("the request body is larger than the limit of {limit} bytes"),
    )
}

/// 408: the client took longer than the timeout to send its request.
pub fn too_slow(what: &str, limit: std::time::Duration) -> Problem {
    Problem::new(
        StatusCode::REQUEST_TIMEOUT,
        "request-timeout",
        "Request timeout",
        format!(
            "the {what} did not arrive within {} s",
            tether_api::number(limit.as_secs_f64())
        ),
    )
}

/// The body of a JSON request, checked for its type, size and time.
pub async fn json_bytes(req: Request, limits: &Limits) -> Result<Bytes, Problem> {
    let limit = limits.body_limit;
    let ct = req
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    if !is_json(ct) {
        return Err(Problem::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            "Unsupported media type",
            format!(
                "the body must be JSON with `Content-Type: application/json`, got {}",
                if ct.is_empty() { "none" } else { ct }
            ),
        ));
    }
    let declared = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > limit as u64) {
        return Err(too_large(limit));
    }
    let read = axum::body::to_bytes(req.into_body(), limit);
    tokio::time::timeout(limits.body_timeout, read)
        .await
        .map_err(|_| too_slow("request body", limits.body_timeout))?
        .map_err(|e| {
            if std::error::Error::source(&e)
                .is_some_and(|s| s.is::<http_body_util::LengthLimitError>())
            {
                too_large(limit)
            } else {
                Problem::new(
                    StatusCode::BAD_REQUEST,
                    "body-unreadable",
                    "Request body unreadable",
                    format!("could not read the request body: {e}"),
                )
            }
        })
}
