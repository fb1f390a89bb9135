//! The tension form(s) every scenario is checked under.

use serde::{Deserialize, Serialize};
use tether_sim::TensionForm;

/// The tension form(s) every scenario is checked under: JSON `"paper"`, `"no_compression"`, or
/// a list such as `["paper", "no_compression"]`.
///
/// Deserialised by hand rather than as an untagged enum, so that a bad form is named
/// (`tension: unknown variant "elastic", expected one of …`).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Forms {
    /// One form.
    One(TensionForm),
    /// Several forms, each checked.
    Many(Vec<TensionForm>),
}

impl Default for Forms {
    fn default() -> Self {
        Self::One(TensionForm::Paper)
    }
}

impl<'de> Deserialize<'de> for Forms {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Forms;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"paper\", \"no_compression\" or a list of them")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<Forms, E> {
                TensionForm::deserialize(serde::de::value::StrDeserializer::<E>::new(v))
                    .map(Forms::One)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> std::result::Result<Forms, A::Error> {
                Vec::<TensionForm>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
                    .map(Forms::Many)
            }
        }
        d.deserialize_any(V)
    }
}

impl Forms {
    /// Both forms: `["paper", "no_compression"]`.
    pub fn both() -> Self {
        Self::Many(vec![TensionForm::Paper, TensionForm::NoCompression])
    }

    /// The forms in the order written.
    pub fn list(&self) -> Vec<TensionForm> {
        match self {
            Self::One(f) => vec![*f],
            Self::Many(v) => v.clone(),
        }
    }
}
