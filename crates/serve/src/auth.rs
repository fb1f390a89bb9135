//! Optional bearer authentication of the `/v1` routes: the token is compared in constant time;
//! a missing or wrong one gets 401 with `WWW-Authenticate: Bearer`.

use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use subtle::ConstantTimeEq;

use crate::problem::Problem;
use crate::state::App;

/// Whether `given` is the token (constant time in the token's content).
pub fn token_matches(expected: &[u8], given: &[u8]) -> bool {
    expected.ct_eq(given).into()
}

/// The middleware: passes the request on when no token is set or the right one is given.
pub async fn require_token(State(app): State<Arc<App>>, req: Request, next: Next) -> Response {
    let Some(expected) = &app.token else {
        return next.run(req).await;
    };
    let given = req
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| {
            let (scheme, rest) = v.split_once(' ')?;
            scheme.eq_ignore_ascii_case("bearer").then(|| rest.trim())
        });
    match given {
        Some(t) if token_matches(expected, t.as_bytes()) => next.run(req).await,
        other => {
            let mut p = Problem::new(
                StatusCode::UNAUTHORIZED,
                "unauthorized",
                "Unauthorized",
                if other.is_some() {
                    "the bearer token is wrong"
                } else {
                    "this server requires `Authorization: Bearer <token>`"
                },
            );
            p.challenge = true;
            p.into_response()
        }
    }
}
