//! The page at `/`: one HTML file and one script, embedded in the binary, with the defaults
//! (Table 1 and the default `optimise` settings) and the choices of every enumerated field
//! (read from the config's JSON Schema) filled in when served.

use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde_json::{json, Map, Value};

const HTML: &str = include_str!("page/index.html");
const APP_JS: &str = include_str!("page/app.js");

/// `node` with a `$ref` into the schema's `$defs` followed.
fn resolve<'a>(root: &'a Value, node: &'a Value) -> &'a Value {
    match node
        .get("$ref")
        .and_then(Value::as_str)
        .and_then(|r| r.strip_prefix("#/$defs/"))
    {
        Some(name) => root["$defs"].get(name).unwrap_or(node),
        None => node,
    }
}

/// The object schemas a node may be (its `anyOf`/`oneOf` branches, or itself).
fn branches<'a>(root: &'a Value, node: &'a Value) -> Vec<&'a Value> {
    let node = resolve(root, node);
    let alts = node
        .get("anyOf")
        .or_else(|| node.get("oneOf"))
        .and_then(Value::as_array);
    match alts {
        Some(a) => a.iter().flat_map(|b| branches(root, b)).collect(),
        None if node.get("properties").is_some() => vec![node],
        None => Vec::new(),
    }
}

/// The string values a leaf's schema allows, when it lists them.
fn choices(root: &Value, node: &Value) -> Option<Vec<String>> {
    let node = resolve(root, node);
    if let Some(e) = node.get("enum").and_then(Value::as_array) {
        return e.iter().map(|v| v.as_str().map(String::from)).collect();
    }
    let alts = node
        .get("oneOf")
        .or_else(|| node.get("anyOf"))?
        .as_array()?;
    alts.iter()
        .map(|a| resolve(root, a).get("const")?.as_str().map(String::from))
        .collect()
}

/// Every enumerated leaf under `path` of `defaults`, with its choices: a field whose schema
/// lists its values, or one that tells the branches of its section apart (`optimise.model`:
/// each branch's default).
fn enums(root: &Value, node: &Value, defaults: &Value, path: &str, out: &mut Map<String, Value>) {
    let Some(fields) = defaults.as_object() else {
        return;
    };
    let bs = branches(root, node);
    for (key, value) in fields {
        let p = format!("{path}.{key}");
        let own: Vec<&Value> = bs
            .iter()
            .filter_map(|b| b.get("properties").and_then(|ps| ps.get(key)))
            .collect();
        let Some(first) = own.first() else { continue };
        if value.is_object() {
            enums(root, first, value, &p, out);
            continue;
        }
        let listed = choices(root, first);
        let tags: Option<Vec<String>> = (own.len() > 1)
            .then(|| {
                own.iter()
                    .map(|s| s.get("default").and_then(Value::as_str).map(String::from))
                    .collect()
            })
            .flatten();
        if let Some(c) = listed.or(tags) {
            out.insert(p, json!(c));
        }
    }
}

/// The page's data: the defaults, and the choices of each enumerated field.
fn page_data() -> Value {
    let system = serde_json::to_value(tether_api::Config::default().system).unwrap_or_default();
    let optimise =
        serde_json::to_value(tether_api::Optimise::Rigid(Default::default())).unwrap_or_default();
    let schema = serde_json::to_value(tether_api::schema()).unwrap_or_default();
    let mut choices = Map::new();
    for (section, defaults) in [("system", &system), ("optimise", &optimise)] {
        if let Some(node) = schema["properties"].get(section) {
            enums(&schema, node, defaults, section, &mut choices);
        }
    }
    json!({"system": system, "optimise": optimise, "choices": choices})
}

/// The page's HTML with the defaults and the script in place.
pub fn html() -> String {
    // `</` cannot end the script element early inside JSON once escaped.
    let data = page_data().to_string().replace("</", "<\\/");
    HTML.replace("__DEFAULTS__", &data)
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
