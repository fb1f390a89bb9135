//! Reading a request document strictly: UTF-8 (a leading byte-order mark is skipped), one JSON
//! object and nothing after it, no key given twice at any depth, then typed sections whose
//! errors carry the JSON path of the bad value.

use std::collections::HashSet;
use std::fmt;

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};
use tether_sim::FieldPath;

use crate::error::{ApiError, Result};
use crate::limits::MAX_DOCUMENT_BYTES;

/// Parses a request document: a JSON object, strictly (see the module docs).
///
/// ```
/// let e = tether_api::parse::document(br#"{"system": {}} trailing"#).unwrap_err();
/// assert!(e.to_string().contains("trailing"), "{e}");
/// let e = tether_api::parse::document(br#"{"system": {"thrust_n": 1, "thrust_n": 2}}"#).unwrap_err();
/// assert_eq!(e.path().unwrap().to_string(), "system.thrust_n");
/// ```
pub fn document(bytes: &[u8]) -> Result<Value> {
    if bytes.len() > MAX_DOCUMENT_BYTES {
        return Err(ApiError::invalid(
            "",
            format!(
                "the document is {} bytes, more than the limit of {MAX_DOCUMENT_BYTES} bytes \
                 (a config is a few kilobytes; see docs/limits.md)",
                bytes.len()
            ),
        ));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let (line, column) = line_column(&bytes[..at]);
        ApiError::invalid(
            "",
            format!(
                "not UTF-8 text: invalid byte 0x{:02x} at line {line}, column {column} \
                 (byte offset {at})",
                bytes[at]
            ),
        )
    })?;
    match text.trim_start().chars().next() {
        Some('{') => {}
        Some(c) => {
            return Err(ApiError::invalid(
                "",
                format!("expected a JSON object at the top level, found `{c}`"),
            ))
        }
        None => {
            return Err(ApiError::invalid(
                "",
                "empty document: expected a JSON object",
            ))
        }
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de)
        .map(|StrictValue(v)| v)
        .map_err(path_error)?;
    de.end().map_err(|e| {
        ApiError::invalid(
            "",
            format!(
                "trailing text after the JSON object at line {}, column {}: a document holds \
                 exactly one object",
                e.line(),
                e.column()
            ),
        )
    })?;
    Ok(value)
}

/// Deserialises `value` into `T`, naming the JSON path of a bad key or value relative to
/// `value`.
pub fn typed<T: serde::de::DeserializeOwned>(value: Value) -> Result<T> {
    serde_path_to_error::deserialize(value).map_err(path_error)
}

/// [`typed`] for a section of a document: paths are prefixed with `section`.
pub fn section<T: serde::de::DeserializeOwned>(value: Value, section: &str) -> Result<T> {
    typed(value).map_err(|e| e.within(section))
}

fn path_error<E: fmt::Display>(e: serde_path_to_error::Error<E>) -> ApiError {
    let path = e.path().to_string();
    let inner = e.into_inner().to_string();
    // serde_json appends " at line L column C" to errors read from text; paths say where.
    let message = match inner.rfind(" at line ") {
        Some(i) if inner[i..].contains(" column ") && !path_is_root(&path) => {
            inner[..i].to_string()
        }
        _ => inner,
    };
    let path = if path_is_root(&path) {
        FieldPath::root()
    } else {
        FieldPath::parse(&path)
    };
    ApiError::invalid(path, plain_expected(message))
}

/// serde's `invalid type: …, expected T` / `invalid value: …, expected T` with the Rust type
/// `T` it names in plain words: serde writes a primitive's `Expected` as the type's name and
/// a struct's as `struct Name`, the one place a Rust word reaches a message.
fn plain_expected(message: String) -> String {
    const WORDS: [(&str, &str); 12] = [
        ("f64", "a number"),
        ("f32", "a number"),
        ("usize", "a whole number ≥ 0"),
        ("u64", "a whole number ≥ 0"),
        ("u32", "a whole number ≥ 0"),
        ("u16", "a whole number ≥ 0"),
        ("u8", "a whole number ≥ 0"),
        ("isize", "a whole number"),
        ("i64", "a whole number"),
        ("i32", "a whole number"),
        ("i16", "a whole number"),
        ("i8", "a whole number"),
    ];
    let Some((head, expected)) = message.rsplit_once(", expected ") else {
        return message;
    };
    match WORDS.iter().find(|(rust, _)| *rust == expected) {
        Some((_, words)) => format!("{head}, expected {words}"),
        // A struct's `Expected` is `struct SystemParams`: a JSON object.
        None if expected.starts_with("struct ") => format!("{head}, expected an object"),
        None => message,
    }
}

fn path_is_root(p: &str) -> bool {
    p.is_empty() || p == "." || p == "?"
}

fn line_column(prefix: &[u8]) -> (usize, usize) {
    let line = prefix.iter().filter(|b| **b == b'\n').count() + 1;
    let column = prefix.len()
        - prefix
            .iter()
            .rposition(|b| *b == b'\n')
            .map_or(0, |i| i + 1)
        + 1;
    (line, column)
}

/// A JSON value that rejects a key given twice in any object.
struct StrictValue(Value);

impl<'de> serde::Deserialize<'de> for StrictValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(StrictValue)
    }
}

/// The value of a key seen before: always an error, raised inside the key so that the path
/// names it.
struct Duplicate;

impl<'de> DeserializeSeed<'de> for Duplicate {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, _d: D) -> std::result::Result<(), D::Error> {
        Err(de::Error::custom(
            "duplicate key: given more than once in the same object",
        ))
    }
}

struct StrictVisitor;

impl<'de> Visitor<'de> for StrictVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> std::result::Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Value, E> {
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| E::custom("a number must be finite"))
    }
    fn visit_str<E>(self, v: &str) -> std::result::Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> std::result::Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_some<D: serde::Deserializer<'de>>(self, d: D) -> std::result::Result<Value, D::Error> {
        d.deserialize_any(StrictVisitor)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Value, A::Error> {
        let mut out = Vec::new();
        while let Some(StrictValue(v)) = seq.next_element()? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Value, A::Error> {
        let mut out = Map::new();
        let mut seen = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !seen.insert(key.clone()) {
                map.next_value_seed(Duplicate)?;
                continue;
            }
            let StrictValue(v) = map.next_value()?;
            out.insert(key, v);
        }
        Ok(Value::Object(out))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn err(text: &[u8]) -> ApiError {
        document(text).unwrap_err()
    }

    #[test]
    fn one_object_and_nothing_after_it() {
        assert!(document(b"{\"a\": 1}\n  ").is_ok());
        assert!(err(b"{\"a\": 1}garbage!!")
            .to_string()
            .contains("trailing text"));
        assert!(err(b"{\"a\": 1} {\"b\": 2}")
            .to_string()
            .contains("trailing text"));
        assert!(err(b"[1, 2]")
            .to_string()
            .contains("expected a JSON object"));
        assert!(err(b"   ").to_string().contains("empty"));
    }

    #[test]
    fn duplicate_keys_are_named_at_any_depth() {
        let e = err(br#"{"optimise": {"scenarios": [{"name": "a", "name": "b"}]}}"#);
        assert_eq!(e.path().unwrap().to_string(), "optimise.scenarios[0].name");
        let e = err(br#"{"law": 1, "law": 2}"#);
        assert_eq!(e.path().unwrap().to_string(), "law");
    }

    #[test]
    fn expected_types_in_plain_words() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct T {
            x: f64,
            n: usize,
        }
        let e = typed::<T>(serde_json::json!({"x": "a", "n": 1})).unwrap_err();
        assert_eq!(e.path().unwrap().to_string(), "x");
        assert!(e.message().ends_with(", expected a number"), "{e}");
        let e = typed::<T>(serde_json::json!({"x": 1, "n": -1})).unwrap_err();
        assert!(
            e.message().ends_with(", expected a whole number ≥ 0"),
            "{e}"
        );
        let e = typed::<T>(serde_json::json!({"x": 1, "n": 2.5})).unwrap_err();
        assert!(
            e.message().ends_with(", expected a whole number ≥ 0"),
            "{e}"
        );
        let e = typed::<T>(serde_json::json!(5)).unwrap_err();
        assert!(e.message().ends_with(", expected an object"), "{e}");
    }

    #[test]
    fn encoding_errors_say_where() {
        let e = err(b"{\"a\":\n \"\xff\"}");
        assert!(e.to_string().contains("line 2, column 3"), "{e}");
        let v = document(b"\xEF\xBB\xBF{\"a\": 1}").unwrap();
        assert_eq!(v["a"], 1);
    }
}
