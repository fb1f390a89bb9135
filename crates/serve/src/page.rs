//! The page at `/`: one HTML file and one script, embedded in the binary, with the defaults
//! (Table 1 and the default `optimise` settings) filled in when served.

use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde_json::json;

const HTML: &str = include_str!("page/index.html");
const APP_JS: &str = include_str!("page/app.js");

/// The page's HTML with the defaults and the script in place.
pub fn html() -> String {
    let defaults = json!({
        "system": tether_api::Config::default().system,
        "optimise": tether_api::Optimise::Rigid(Default::default()),
    });
    // `</` cannot end the script element early inside JSON once escaped.
    let defaults = defaults.to_string().replace("</", "<\\/");
    HTML.replace("__DEFAULTS__", &defaults)
        .replace("__APP_JS__", APP_JS)
}

/// `GET /`.
pub async fn index() -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/html; charset=utf-8"),
        )],
        html(),
    )
        .into_response()
}
