//! The JSON Schema of a config, generated from the config types (schemars), for editors and
//! for validating configs before they are sent.

use std::sync::OnceLock;

use jsonschema::error::{TypeKind, ValidationErrorKind};
use jsonschema::paths::LocationSegment;
use serde_json::Value;
use tether_sim::FieldPath;

use crate::config::Config;
use crate::error::FieldIssue;

/// The JSON Schema (draft 2020-12) of a config.
///
/// ```
/// let s = tether_api::schema();
/// assert!(s["properties"]["system"].is_object());
/// ```
pub fn schema() -> Value {
    let mut s = serde_json::to_value(schemars::schema_for!(Config)).unwrap_or(Value::Null);
    if let Value::Object(m) = &mut s {
        m.insert(
            "$id".into(),
            Value::String("https://example.invalid/tether-opt/config.schema.json".into()),
        );
    }
    s
}

/// Every place where `doc` breaks the config schema, in the order the schema is walked, with paths as the
/// typed reading writes them (`optimise.scenarios[1].name`) and messages in plain words. What
/// the schema cannot say (ranges, relations between fields) is the typed reading's.
pub(crate) fn issues(doc: &Value) -> Vec<FieldIssue> {
    static VALIDATOR: OnceLock<Option<jsonschema::Validator>> = OnceLock::new();
    let Some(v) = VALIDATOR.get_or_init(|| jsonschema::validator_for(&schema()).ok()) else {
        return Vec::new();
    };
    let mut out: Vec<FieldIssue> = Vec::new();
    for e in v.iter_errors(doc) {
        let mut path = FieldPath::root();
        for seg in e.instance_path().iter() {
            path = match seg {
                LocationSegment::Property(k) => path.key(&k),
                LocationSegment::Index(i) => path.index(i),
            };
        }
        for issue in described(path, e.kind()) {
            if !out.contains(&issue) {
                out.push(issue);
            }
        }
    }
    out
}

/// What a schema error says, in words (an unknown key is named at its own path).
fn described(path: FieldPath, kind: &ValidationErrorKind) -> Vec<FieldIssue> {
    let one = |message: String| {
        vec![FieldIssue {
            path: path.clone(),
            message,
        }]
    };
    match kind {
        ValidationErrorKind::AdditionalProperties { unexpected } => unexpected
            .iter()
            .map(|k| FieldIssue {
                path: path.clone().key(k),
                message: "unknown field".into(),
            })
            .collect(),
        ValidationErrorKind::Required { property } => vec![FieldIssue {
            path: path.clone().key(property.as_str().unwrap_or_default()),
            message: "missing field".into(),
        }],
        ValidationErrorKind::Type { kind } => one(format!("expected {}", type_words(kind))),
        ValidationErrorKind::Enum { options } => one(format!("must be one of {options}")),
        ValidationErrorKind::Constant { expected_value } => {
            one(format!("must be {expected_value}"))
        }
        ValidationErrorKind::Minimum { limit } => one(format!("must be >= {limit}")),
        ValidationErrorKind::Maximum { limit } => one(format!("must be <= {limit}")),
        ValidationErrorKind::ExclusiveMinimum { limit } => one(format!("must be > {limit}")),
        ValidationErrorKind::ExclusiveMaximum { limit } => one(format!("must be < {limit}")),
        ValidationErrorKind::MinItems { limit } => one(format!("must hold at least {limit} items")),
        ValidationErrorKind::MaxItems { limit } => one(format!("must hold at most {limit} items")),
        ValidationErrorKind::AnyOf { .. }
        | ValidationErrorKind::OneOfNotValid { .. }
        | ValidationErrorKind::OneOfMultipleValid { .. } => {
            one("matches none of the shapes this field may take".into())
        }
        ValidationErrorKind::FalseSchema => one("unknown field".into()),
        _ => one("not valid here".into()),
    }
}

/// A JSON type in words.
fn type_words(kind: &TypeKind) -> String {
    let word = |t: &str| match t {
        "number" => "a number",
        "integer" => "a whole number",
        "string" => "a string",
        "boolean" => "true or false",
        "object" => "an object",
        "array" => "a list",
        "null" => "null",
        _ => "another type",
    };
    match kind {
        TypeKind::Single(t) => word(&t.to_string()).into(),
        TypeKind::Multiple(set) => set
            .iter()
            .map(|t| word(&t.to_string()))
            .collect::<Vec<_>>()
            .join(" or "),
    }
}

/// Whether `path` names a place the config schema has: each key a property (through
/// references and alternatives, or any key of a map), each index an item of a list.
pub(crate) fn has(path: &FieldPath) -> bool {
    static SCHEMA: OnceLock<Value> = OnceLock::new();
    let root = SCHEMA.get_or_init(schema);
    let mut here: Vec<&Value> = vec![root];
    for seg in path.segments() {
        let mut all = Vec::new();
        for n in here {
            alternatives(root, n, &mut all);
        }
        here = all
            .into_iter()
            .filter_map(|n| match seg {
                tether_sim::Segment::Key(k) => n
                    .get("properties")
                    .and_then(|p| p.get(k.as_str()))
                    .or_else(|| n.get("additionalProperties").filter(|a| a.is_object())),
                tether_sim::Segment::Index(i) => n
                    .get("prefixItems")
                    .and_then(|p| p.get(*i))
                    .or_else(|| n.get("items").filter(|a| a.is_object())),
            })
            .collect();
        if here.is_empty() {
            return false;
        }
    }
    true
}

/// `node`, what it refers to and its alternatives (`anyOf`, `oneOf`, `allOf`), depth-bounded.
fn alternatives<'a>(root: &'a Value, node: &'a Value, out: &mut Vec<&'a Value>) {
    if out.len() > 256 {
        return;
    }
    out.push(node);
    if let Some(r) = node.get("$ref").and_then(Value::as_str) {
        if let Some(d) = root["$defs"].get(r.trim_start_matches("#/$defs/")) {
            alternatives(root, d, out);
        }
    }
    for key in ["anyOf", "oneOf", "allOf"] {
        for n in node
            .get(key)
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            alternatives(root, n, out);
        }
    }
}
