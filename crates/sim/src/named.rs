//! An object whose keys are registry names, read and written in the order given: a
//! dispersion's `parameters` (field → distribution) and a config's `law_plan` (field → value).
//! An unknown key is refused as its entry's value, so the error's path is the key; a repeated
//! key is an error.

use serde::de::{DeserializeOwned, DeserializeSeed, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserializer, Serialize, Serializer};
use std::fmt;
use std::marker::PhantomData;

/// How the keys of one such object are read.
pub struct NamedKeys<K> {
    /// The key of a name, if it is one.
    pub lookup: fn(&str) -> Option<K>,
    /// The message refusing an unknown name (with the names allowed).
    pub unknown: fn(&str) -> String,
    /// What the object is, for a type error (`an object from parameter names to
    /// distributions`).
    pub expecting: &'static str,
}

/// Reads the entries of an object in order, with `keys` naming them.
pub fn deserialize_named<'de, D, K, V>(de: D, keys: NamedKeys<K>) -> Result<Vec<(K, V)>, D::Error>
where
    D: Deserializer<'de>,
    K: PartialEq + fmt::Display,
    V: DeserializeOwned,
{
    de.deserialize_map(Visit {
        keys,
        _v: PhantomData,
    })
}

/// Writes the entries as an object, in order.
pub fn serialize_named<S, K, V>(entries: &[(K, V)], ser: S) -> Result<S::Ok, S::Error>
where
    S: Serializer,
    K: Serialize,
    V: Serialize,
{
    let mut m = ser.serialize_map(Some(entries.len()))?;
    for (k, v) in entries {
        m.serialize_entry(k, v)?;
    }
    m.end()
}

struct Visit<K, V> {
    keys: NamedKeys<K>,
    _v: PhantomData<V>,
}

impl<'de, K, V> Visitor<'de> for Visit<K, V>
where
    K: PartialEq + fmt::Display,
    V: DeserializeOwned,
{
    type Value = Vec<(K, V)>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.keys.expecting)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut out: Vec<(K, V)> = Vec::new();
        while let Some(name) = map.next_key::<String>()? {
            let Some(k) = (self.keys.lookup)(&name) else {
                // Refused as the entry's value, so that the error's path is the key.
                return map
                    .next_value_seed(Refuse::<K, V>((self.keys.unknown)(&name), PhantomData));
            };
            if out.iter().any(|(n, _)| *n == k) {
                return Err(serde::de::Error::custom(format!("`{k}` is given twice")));
            }
            let v = map.next_value::<V>()?;
            out.push((k, v));
        }
        Ok(out)
    }
}

/// A value that is refused with its message whatever it is: an unknown key's entry.
struct Refuse<K, V>(String, PhantomData<(K, V)>);

impl<'de, K, V> DeserializeSeed<'de> for Refuse<K, V> {
    type Value = Vec<(K, V)>;
    fn deserialize<D: Deserializer<'de>>(self, _: D) -> Result<Self::Value, D::Error> {
        Err(serde::de::Error::custom(self.0))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A key set of two names, standing in for a registry.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Key {
        Thrust,
        Mass,
    }

    impl Key {
        fn name(self) -> &'static str {
            match self {
                Key::Thrust => "thrust_n",
                Key::Mass => "tug_mass_kg",
            }
        }
        fn from_name(n: &str) -> Option<Key> {
            [Key::Thrust, Key::Mass].into_iter().find(|k| k.name() == n)
        }
    }

    impl fmt::Display for Key {
        fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str(self.name())
        }
    }

    impl Serialize for Key {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            s.serialize_str(self.name())
        }
    }

    #[derive(Debug)]
    struct Fields(Vec<(Key, f64)>);

    impl<'de> serde::Deserialize<'de> for Fields {
        fn deserialize<D: Deserializer<'de>>(de: D) -> Result<Self, D::Error> {
            let keys = NamedKeys {
                lookup: Key::from_name,
                unknown: |n| format!("no field `{n}`"),
                expecting: "an object from field names to numbers",
            };
            deserialize_named(de, keys).map(Fields)
        }
    }

    fn read(text: &str) -> Result<Vec<(Key, f64)>, String> {
        serde_json::from_str::<Fields>(text)
            .map(|f| f.0)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn entries_keep_their_order_and_bad_keys_are_refused() {
        let v = read(r#"{"thrust_n": 1, "tug_mass_kg": 2}"#).unwrap();
        assert_eq!(v, [(Key::Thrust, 1.0), (Key::Mass, 2.0)]);
        let mut out = Vec::new();
        serialize_named(&v, &mut serde_json::Serializer::new(&mut out)).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            r#"{"thrust_n":1.0,"tug_mass_kg":2.0}"#
        );
        assert!(read(r#"{"thrust": 1}"#)
            .unwrap_err()
            .contains("no field `thrust`"));
        assert!(read(r#"{"thrust_n": 1, "thrust_n": 2}"#)
            .unwrap_err()
            .contains("`thrust_n` is given twice"));
        assert!(read("[1]")
            .unwrap_err()
            .contains("an object from field names to numbers"));
    }
}
