//! A dispersion's `parameters`: the drawn fields (system, capture state or feedback law) with
//! their distributions, in the order written, and the checks of each one against its field.

use crate::distribution::Distribution;
use crate::error::{OptimError, Result};
use crate::validate::num;
use serde::{Deserialize, Serialize};
use tether_sim::named::{deserialize_named, serialize_named, NamedKeys};
use tether_sim::{Dispersible, FieldPath, Param};

/// The uncertain parameters: registry parameter → distribution, in the order written. The
/// order is kept (not a sorted map) because it is the order in which each sample draws its
/// numbers and the order of every per-parameter list in the results. JSON: an object
/// `{"debris_mass_kg": {"uniform": [1500, 2000]}, …}` whose keys are [`Dispersible`] names —
/// a field of the system or the capture state ([`Param`]) or of a `tension_feedback` law
/// ([`tether_sim::LawParam`]); an unknown name is refused when parsing, with the list of
/// names, and a repeated key is an error. Default: empty (every sample is the nominal system).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Parameters(pub Vec<(Dispersible, Distribution)>);

impl Parameters {
    /// Appends `param` with its distribution.
    pub fn push(&mut self, param: impl Into<Dispersible>, dist: Distribution) {
        self.0.push((param.into(), dist));
    }

    /// The names, in order.
    pub fn names(&self) -> Vec<String> {
        self.0.iter().map(|(p, _)| p.name().to_string()).collect()
    }

    /// How many parameters.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The distribution of `param`, if it is dispersed.
    pub fn get(&self, param: impl Into<Dispersible>) -> Option<&Distribution> {
        let param = param.into();
        self.0.iter().find(|(p, _)| *p == param).map(|(_, d)| d)
    }
}

impl Serialize for Parameters {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> std::result::Result<S::Ok, S::Error> {
        serialize_named(&self.0, ser)
    }
}

impl<'de> Deserialize<'de> for Parameters {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
        let keys = NamedKeys {
            lookup: Dispersible::from_name,
            unknown: Dispersible::unknown,
            expecting: "an object from parameter names to distributions",
        };
        deserialize_named(de, keys).map(Parameters)
    }
}

impl schemars::JsonSchema for Parameters {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "DispersionParameters".into()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let mut schema = <std::collections::BTreeMap<String, Distribution>>::json_schema(generator);
        schema.insert(
            "propertyNames".into(),
            generator.subschema_for::<Dispersible>().into(),
        );
        schema
    }
}

/// One dispersed parameter: the distribution's own numbers, the sign its field needs, and every
/// reachable draw inside the field's registry range.
pub(super) fn check_parameter(param: Dispersible, dist: &Distribution) -> Result<()> {
    let path = FieldPath::from("parameters").key(param.name());
    dist.validate(&path)?;
    let (lo, _) = dist.support();
    let lognormal = matches!(dist, Distribution::Lognormal(_));
    let Dispersible::System(sys_param) = param else {
        return check_range(path, param, dist);
    };
    let requirement = match sys_param {
        Param::TugMass | Param::DebrisMass | Param::InitialLength | Param::Duration => {
            (lo <= 0.0 && !lognormal).then_some(
                "every draw must be > 0: the support reaches <= 0 \
                 (truncate a normal with min > 0, or use a lognormal)",
            )
        }
        Param::Stiffness | Param::Damping => (lo < 0.0).then_some(
            "every draw must be >= 0: the support reaches below 0 \
             (truncate a normal with min >= 0, or use a lognormal)",
        ),
        _ => None,
    };
    if let Some(requirement) = requirement {
        return Err(OptimError::invalid(
            path,
            format!("support from {lo}"),
            requirement,
        ));
    }
    check_range(path, param, dist)
}

/// Every reachable draw of `dist` inside `param`'s registry range.
fn check_range(path: FieldPath, param: Dispersible, dist: &Distribution) -> Result<()> {
    let range = param.range();
    let (lo, hi) = dist.reachable();
    if !(range.contains(lo) && range.contains(hi)) {
        return Err(OptimError::invalid(
            path,
            format!("draws from {} to {}", num(lo), num(hi)),
            format!(
                "every draw {}; narrow or truncate the distribution to the range",
                range.requirement()
            ),
        ));
    }
    Ok(())
}
