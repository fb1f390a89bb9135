//! The JSON Schema of a config, generated from the config types (schemars), for editors and
//! for validating configs before they are sent.

use serde_json::Value;

use crate::config::Config;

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
