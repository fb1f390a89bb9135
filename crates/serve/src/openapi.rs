//! The OpenAPI 3.1 document, generated from the route table and the request and response
//! types' JSON Schemas (schemars): requests in the deserialising contract, responses in the
//! serialising one (a name both use with different schemas gets an `Output` suffix on the
//! response side).

use schemars::generate::SchemaSettings;
use schemars::SchemaGenerator;
use serde_json::{json, Map, Value};

use crate::problem::Problem;
use crate::route::Route;

const PREFIX: &str = "#/components/schemas/";

fn generator(serialize: bool) -> SchemaGenerator {
    let s = SchemaSettings::draft2020_12().with(|s| {
        s.definitions_path = "/components/schemas".into();
    });
    let s = if serialize {
        s.for_serialize()
    } else {
        s.for_deserialize()
    };
    s.into_generator()
}

/// Renames `$ref`s to the definitions in `renamed` (name → new name).
fn rename_refs(v: &mut Value, renamed: &Map<String, Value>) {
    match v {
        Value::Object(m) => {
            if let Some(Value::String(r)) = m.get_mut("$ref") {
                if let Some(new) = r
                    .strip_prefix(PREFIX)
                    .and_then(|n| renamed.get(n))
                    .and_then(Value::as_str)
                {
                    *r = format!("{PREFIX}{new}");
                }
            }
            m.values_mut().for_each(|x| rename_refs(x, renamed));
        }
        Value::Array(a) => a.iter_mut().for_each(|x| rename_refs(x, renamed)),
        _ => {}
    }
}

fn problem_response(status: u16) -> Value {
    let description = axum::http::StatusCode::from_u16(status)
        .ok()
        .and_then(|s| s.canonical_reason())
        .unwrap_or("Problem");
    let mut r = json!({
        "description": description,
        "content": {"application/problem+json": {"schema": {"$ref": format!("{PREFIX}Problem")}}}
    });
    if status == 503 {
        r["headers"] = json!({"Retry-After": {"schema": {"type": "integer"}, "description": "Seconds to wait"}});
    }
    if status == 401 {
        r["headers"] = json!({"WWW-Authenticate": {"schema": {"type": "string"}}});
    }
    r
}

/// Query parameters from an object schema's properties (references resolved).
fn parameters(schema: &Value, defs: &Map<String, Value>) -> Vec<Value> {
    let resolved = schema
        .get("$ref")
        .and_then(Value::as_str)
        .and_then(|r| r.strip_prefix(PREFIX))
        .and_then(|n| defs.get(n))
        .unwrap_or(schema);
    let Some(props) = resolved.get("properties").and_then(Value::as_object) else {
        return Vec::new();
    };
    props
        .iter()
        .map(|(name, s)| {
            let mut s = s.clone();
            let description = s
                .as_object_mut()
                .and_then(|o| o.remove("description"))
                .unwrap_or(Value::Null);
            json!({"name": name, "in": "query", "required": false, "schema": s,
                   "description": description})
        })
        .collect()
}

/// The document of the routes `routes`.
pub fn document(routes: &[Route]) -> Value {
    let mut input = generator(false);
    let mut output = generator(true);
    let mut paths = Map::new();
    for r in routes {
        let mut op = Map::new();
        op.insert("operationId".into(), json!(r.id));
        op.insert("summary".into(), json!(r.summary));
        if let Some(body) = r.body {
            let s = body(&mut input);
            op.insert(
                "requestBody".into(),
                json!({"required": true, "content": {"application/json": {"schema": s}}}),
            );
        }
        let mut params: Vec<Value> = Vec::new();
        if r.path.contains("{id}") {
            params.push(json!({"name": "id", "in": "path", "required": true,
                               "schema": {"type": "string"}, "description": "The job's id."}));
        }
        if let Some(q) = r.query {
            let s = q(&mut input);
            params.extend(parameters(s.as_value(), input.definitions()));
        }
        if !params.is_empty() {
            op.insert("parameters".into(), Value::Array(params));
        }
        let mut responses = Map::new();
        let mut content = Map::new();
        for (ct, f) in r.ok.1 {
            content.insert((*ct).into(), json!({"schema": f(&mut output)}));
        }
        let mut ok = if content.is_empty() {
            json!({"description": "Success"})
        } else {
            json!({"description": "Success", "content": content})
        };
        if r.ok.0 == 202 && r.method == "post" {
            ok["headers"] = json!({"Location": {"schema": {"type": "string"},
                                   "description": "The job's URL"}});
            // The job's own operations take the id this answer carries.
            let own = format!("{}/{{id}}", r.path);
            let links: Map<String, Value> = routes
                .iter()
                .filter(|o| o.path == own || o.path.starts_with(&format!("{own}/")))
                .map(|o| {
                    (
                        o.id.to_string(),
                        json!({"operationId": o.id, "parameters": {"id": "$response.body#/id"}}),
                    )
                })
                .collect();
            ok["links"] = Value::Object(links);
        }
        responses.insert(r.ok.0.to_string(), ok);
        let _ = output.subschema_for::<Problem>();
        for &p in r.problems {
            responses.insert(p.to_string(), problem_response(p));
        }
        responses.insert("500".into(), problem_response(500));
        op.insert("responses".into(), Value::Object(responses));
        if r.v1 {
            op.insert("security".into(), json!([{"bearer": []}, {}]));
        }
        let entry = paths
            .entry(r.path.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
        if let Some(m) = entry.as_object_mut() {
            m.insert(r.method.into(), Value::Object(op));
        }
    }
    let mut schemas = input.take_definitions(true);
    let mut out_defs = output.take_definitions(true);
    let mut renamed = Map::new();
    for (name, s) in &out_defs {
        if schemas.get(name).is_some_and(|i| i != s) {
            renamed.insert(name.clone(), json!(format!("{name}Output")));
        }
    }
    let mut paths = Value::Object(paths);
    // Renaming applies to response schemas only: walk each operation's responses.
    if let Some(ps) = paths.as_object_mut() {
        for item in ps.values_mut().filter_map(Value::as_object_mut) {
            for op in item.values_mut() {
                if let Some(resp) = op.get_mut("responses") {
                    rename_refs(resp, &renamed);
                }
            }
        }
    }
    for s in out_defs.values_mut() {
        rename_refs(s, &renamed);
    }
    for (name, s) in out_defs {
        let key = renamed
            .get(&name)
            .and_then(Value::as_str)
            .map_or(name, str::to_string);
        schemas.insert(key, s);
    }
    json!({
        "openapi": "3.1.0",
        "info": {
            "title": "tether-opt",
            "version": env!("CARGO_PKG_VERSION"),
            "description": "Design and verify tether length-control laws as a service: the CLI's \
                            simulate, solve and verify as requests, long work as jobs. See \
                            docs/service.md."
        },
        "paths": paths,
        "components": {
            "schemas": schemas,
            "securitySchemes": {"bearer": {"type": "http", "scheme": "bearer"}}
        }
    })
}
