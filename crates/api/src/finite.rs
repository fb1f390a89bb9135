//! The last check of every operation: a response must hold only finite numbers. A serde
//! [`Serializer`](serde::Serializer) walks the response as it would be written and stops at
//! the first NaN or ±inf, naming its JSON path (`summary.peak_tension_n`,
//! `trajectory[12].tension_n`). JSON has no NaN: `serde_json` would silently print `null`.

use std::fmt;

use serde::ser::{self, Serialize};

use crate::error::{ApiError, Result};

/// Checks that `response` serialises with finite numbers only; otherwise a failed run
/// ([`ApiError::Failed`]) naming the path of the first non-finite number.
///
/// ```
/// #[derive(serde::Serialize)]
/// struct Summary { peak_tension_n: f64 }
/// #[derive(serde::Serialize)]
/// struct Response { summary: Summary, trajectory: Vec<f64> }
/// let ok = Response { summary: Summary { peak_tension_n: 90.2 }, trajectory: vec![0.0, 1.0] };
/// assert!(tether_api::finite::check(&ok).is_ok());
/// let bad = Response { summary: Summary { peak_tension_n: f64::NAN }, trajectory: vec![] };
/// let e = tether_api::finite::check(&bad).unwrap_err();
/// assert!(e.to_string().contains("non-finite number (NaN) at summary.peak_tension_n"), "{e}");
/// let bad = Response { summary: Summary { peak_tension_n: 1.0 }, trajectory: vec![0.0, f64::INFINITY] };
/// let e = tether_api::finite::check(&bad).unwrap_err();
/// assert!(e.to_string().contains("at trajectory[1]"), "{e}");
/// ```
pub fn check<T: Serialize + ?Sized>(response: &T) -> Result<()> {
    let mut walker = Walker { path: Vec::new() };
    response.serialize(&mut walker).map_err(|e| {
        ApiError::failed(format!(
            "the run could not complete: {} (the model's numbers overflowed for these inputs; \
             see docs/limits.md for the ranges in which they stay finite)",
            e.0
        ))
    })
}

/// [`check`], then the response itself: `finite::checked(response)` ends an operation.
pub fn checked<T: Serialize>(response: T) -> Result<T> {
    check(&response)?;
    Ok(response)
}

/// Why a walk stopped: a non-finite number at a path, or a serialisation error of the value.
#[derive(Debug)]
pub struct Stop(String);

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Stop {}

impl ser::Error for Stop {
    fn custom<M: fmt::Display>(msg: M) -> Self {
        Self(msg.to_string())
    }
}

/// One step of a JSON path.
#[derive(Debug, Clone)]
enum Step {
    Key(String),
    Index(usize),
}

/// The serializer: it writes nothing, it only keeps the path to the value being serialised.
struct Walker {
    path: Vec<Step>,
}

impl Walker {
    fn path(&self) -> String {
        let mut s = String::new();
        for step in &self.path {
            match step {
                Step::Key(k) => {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(k);
                }
                Step::Index(i) => s.push_str(&format!("[{i}]")),
            }
        }
        if s.is_empty() {
            s.push_str("the top level");
        }
        s
    }

    fn number(&self, v: f64) -> std::result::Result<(), Stop> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(Stop(format!("non-finite number ({v}) at {}", self.path())))
        }
    }

    fn within<T: Serialize + ?Sized>(
        &mut self,
        step: Step,
        value: &T,
    ) -> std::result::Result<(), Stop> {
        self.path.push(step);
        let r = value.serialize(&mut *self);
        self.path.pop();
        r
    }
}

/// A sequence, tuple or map being walked: the next index, and a map's pending key.
struct Compound<'a> {
    walker: &'a mut Walker,
    index: usize,
    key: Option<String>,
}

impl<'a> Compound<'a> {
    fn new(walker: &'a mut Walker) -> Self {
        Self {
            walker,
            index: 0,
            key: None,
        }
    }

    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> std::result::Result<(), Stop> {
        let i = self.index;
        self.index += 1;
        self.walker.within(Step::Index(i), value)
    }
}

type R = std::result::Result<(), Stop>;

impl<'a> ser::Serializer for &'a mut Walker {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    fn serialize_bool(self, _: bool) -> R {
        Ok(())
    }
    fn serialize_i8(self, _: i8) -> R {
        Ok(())
    }
    fn serialize_i16(self, _: i16) -> R {
        Ok(())
    }
    fn serialize_i32(self, _: i32) -> R {
        Ok(())
    }
    fn serialize_i64(self, _: i64) -> R {
        Ok(())
    }
    fn serialize_u8(self, _: u8) -> R {
        Ok(())
    }
    fn serialize_u16(self, _: u16) -> R {
        Ok(())
    }
    fn serialize_u32(self, _: u32) -> R {
        Ok(())
    }
    fn serialize_u64(self, _: u64) -> R {
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> R {
        self.number(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> R {
        self.number(v)
    }
    fn serialize_char(self, _: char) -> R {
        Ok(())
    }
    fn serialize_str(self, _: &str) -> R {
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> R {
        Ok(())
    }
    fn serialize_none(self) -> R {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> R {
        value.serialize(self)
    }
    fn serialize_unit(self) -> R {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> R {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> R {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, value: &T) -> R {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> R {
        self.within(Step::Key(variant.to_string()), value)
    }
    fn serialize_seq(self, _: Option<usize>) -> std::result::Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }
    fn serialize_tuple(self, _: usize) -> std::result::Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> std::result::Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> std::result::Result<Compound<'a>, Stop> {
        self.path.push(Step::Key(variant.to_string()));
        Ok(Compound::new(self))
    }
    fn serialize_map(self, _: Option<usize>) -> std::result::Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> std::result::Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> std::result::Result<Compound<'a>, Stop> {
        self.path.push(Step::Key(variant.to_string()));
        Ok(Compound::new(self))
    }
}

impl ser::SerializeSeq for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        self.element(value)
    }
    fn end(self) -> R {
        Ok(())
    }
}

impl ser::SerializeTuple for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        self.element(value)
    }
    fn end(self) -> R {
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        self.element(value)
    }
    fn end(self) -> R {
        Ok(())
    }
}

impl ser::SerializeTupleVariant for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        self.element(value)
    }
    fn end(self) -> R {
        self.walker.path.pop();
        Ok(())
    }
}

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> R {
        // A key is a string or a number in JSON; its text is enough to name the path.
        self.key = Some(match serde_json::to_value(key) {
            Ok(serde_json::Value::String(s)) => s,
            Ok(other) => other.to_string(),
            Err(_) => "?".to_string(),
        });
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        let key = self.key.take().unwrap_or_else(|| "?".to_string());
        self.walker.within(Step::Key(key), value)
    }
    fn end(self) -> R {
        Ok(())
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> R {
        self.walker.within(Step::Key(key.to_string()), value)
    }
    fn end(self) -> R {
        Ok(())
    }
}

impl ser::SerializeStructVariant for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> R {
        self.walker.within(Step::Key(key.to_string()), value)
    }
    fn end(self) -> R {
        self.walker.path.pop();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use serde::Serialize;
    use std::collections::BTreeMap;

    #[derive(Serialize)]
    struct Inner {
        a: f64,
        b: Option<f32>,
    }

    #[derive(Serialize)]
    enum Kind {
        Pair(f64, f64),
        Named { x: f64 },
        Wrapped(Inner),
    }

    #[derive(Serialize)]
    struct Outer {
        name: String,
        #[serde(flatten)]
        inner: Inner,
        list: Vec<Inner>,
        map: BTreeMap<String, f64>,
        kinds: Vec<Kind>,
        tuple: (u8, f64),
    }

    fn outer() -> Outer {
        Outer {
            name: "x".into(),
            inner: Inner { a: 1.0, b: None },
            list: vec![Inner {
                a: 2.0,
                b: Some(3.0),
            }],
            map: BTreeMap::from([("k".to_string(), 4.0)]),
            kinds: vec![
                Kind::Pair(5.0, 6.0),
                Kind::Named { x: 7.0 },
                Kind::Wrapped(Inner { a: 8.0, b: None }),
            ],
            tuple: (1, 9.0),
        }
    }

    fn path_of(o: &Outer) -> String {
        check(o).unwrap_err().to_string()
    }

    #[test]
    fn finite_values_pass() {
        check(&outer()).unwrap();
        assert_eq!(checked(3.5_f64).unwrap().to_bits(), 3.5_f64.to_bits());
    }

    #[test]
    fn every_kind_of_container_names_its_path() {
        let mut o = outer();
        o.inner.a = f64::NAN;
        assert!(path_of(&o).contains("(NaN) at a "), "{}", path_of(&o));
        let mut o = outer();
        o.list[0].b = Some(f32::NEG_INFINITY);
        assert!(
            path_of(&o).contains("(-inf) at list[0].b "),
            "{}",
            path_of(&o)
        );
        let mut o = outer();
        o.map.insert("k".into(), f64::INFINITY);
        assert!(path_of(&o).contains("at map.k "), "{}", path_of(&o));
        let mut o = outer();
        o.kinds[0] = Kind::Pair(0.0, f64::NAN);
        assert!(
            path_of(&o).contains("at kinds[0].Pair[1] "),
            "{}",
            path_of(&o)
        );
        let mut o = outer();
        o.kinds[1] = Kind::Named { x: f64::NAN };
        assert!(
            path_of(&o).contains("at kinds[1].Named.x "),
            "{}",
            path_of(&o)
        );
        let mut o = outer();
        o.kinds[2] = Kind::Wrapped(Inner {
            a: f64::NAN,
            b: None,
        });
        assert!(
            path_of(&o).contains("at kinds[2].Wrapped.a "),
            "{}",
            path_of(&o)
        );
        let mut o = outer();
        o.tuple.1 = f64::NAN;
        assert!(path_of(&o).contains("at tuple[1] "), "{}", path_of(&o));
        assert!(check(&f64::NAN)
            .unwrap_err()
            .to_string()
            .contains("at the top level"));
    }

    #[test]
    fn the_path_is_reset_after_each_container() {
        // A variant's key is popped at its end: the next field's path does not carry it.
        #[derive(Serialize)]
        struct After {
            kinds: Vec<Kind>,
            z: f64,
        }
        let a = After {
            kinds: vec![Kind::Named { x: 1.0 }, Kind::Pair(1.0, 2.0)],
            z: f64::NAN,
        };
        let e = check(&a).unwrap_err().to_string();
        assert!(e.contains("at z "), "{e}");
    }

    #[test]
    fn a_non_finite_number_is_a_failed_run() {
        let mut o = outer();
        o.inner.a = f64::NAN;
        assert!(matches!(check(&o), Err(ApiError::Failed { .. })));
    }
}
