//! `law_plan`: the system a law plans with when it differs from the one it runs on (a config's
//! `system`). A sample a dispersion replays carries one: its law planned with the nominal
//! masses, thrust, EA and C while the run had the drawn ones.

use crate::error::{ApiError, Result};
use serde::{Deserialize, Serialize};
use tether_sim::named::{deserialize_named, serialize_named, NamedKeys};
use tether_sim::{FieldPath, Param, Section, SimError, SystemParams};

/// The system fields a law plans with and a run may not share: every system field of the
/// registry except L0 and t_k, which define the law's L(t) and are the run's own.
pub fn plan_fields() -> impl Iterator<Item = Param> {
    Param::of(Section::System).filter(|p| !matches!(p, Param::InitialLength | Param::Duration))
}

/// A config's `law_plan`: registry field → the value the law plans with, in the order written.
/// JSON: `{"stiffness_n": 6000, "debris_mass_kg": 1720}`, keys among [`plan_fields`]; a field
/// not given is the system's. Default: none (the law plans with the system it runs on). Read by
/// `simulate`; an elastic feedforward law's planned stretch and a feedback law's T_ref come from
/// it, the run from `system`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LawPlan(pub Vec<(Param, f64)>);

impl LawPlan {
    /// The plan of a law built on `planned` and run on `actual`: the fields of
    /// [`plan_fields`] where they differ; `None` when none does.
    pub fn between(planned: &SystemParams, actual: &SystemParams) -> Option<Self> {
        let init = tether_sim::InitialState::at_rest(actual.initial_length_m);
        let fields: Vec<(Param, f64)> = plan_fields()
            .filter(|p| p.get(planned, &init) != p.get(actual, &init))
            .map(|p| (p, p.get(planned, &init)))
            .collect();
        (!fields.is_empty()).then_some(Self(fields))
    }

    /// Every value inside its registry range; errors name `law_plan.<name>`.
    pub fn validate(&self) -> Result<()> {
        for (p, v) in &self.0 {
            if !p.range().contains(*v) {
                return Err(ApiError::invalid(
                    FieldPath::from("law_plan").key(p.name()),
                    format!("{}{}", p.range().requirement(), got(*v)),
                ));
            }
        }
        Ok(())
    }

    /// The system the law plans with: `system` with these fields.
    pub fn apply(&self, system: &SystemParams) -> SystemParams {
        let (mut sys, mut init) = (*system, tether_sim::InitialState::at_rest(1.0));
        for (p, v) in &self.0 {
            p.set(&mut sys, &mut init, *v);
        }
        sys
    }

    /// A law's build error seen from the config: a system field this plan gives is
    /// `law_plan.<name>`, not `system.…`.
    pub fn place(&self, e: SimError) -> SimError {
        match e {
            SimError::InvalidParameter {
                field,
                value,
                requirement,
            } => {
                let planned = self
                    .0
                    .iter()
                    .find(|(p, _)| field.to_string() == format!("system.{}", p.path()));
                SimError::InvalidParameter {
                    field: planned
                        .map(|(p, _)| FieldPath::from("law_plan").key(p.name()))
                        .unwrap_or(field),
                    value,
                    requirement,
                }
            }
            other => other,
        }
    }
}

fn got(v: f64) -> String {
    format!(", got {}", tether_sim::number(v))
}

impl Serialize for LawPlan {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> std::result::Result<S::Ok, S::Error> {
        serialize_named(&self.0, ser)
    }
}

impl<'de> Deserialize<'de> for LawPlan {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
        let keys = NamedKeys {
            lookup: |name| plan_fields().find(|p| p.name() == name),
            unknown: |name| {
                format!(
                    "unknown field `{name}`: a law plans with {} (L0 and t_k are the run's own)",
                    allowed()
                )
            },
            expecting: "an object from system field names to numbers",
        };
        deserialize_named(de, keys).map(LawPlan)
    }
}

fn allowed() -> String {
    plan_fields()
        .map(|p| p.name())
        .collect::<Vec<_>>()
        .join(", ")
}

impl schemars::JsonSchema for LawPlan {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "LawPlan".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let props: serde_json::Map<String, serde_json::Value> = plan_fields()
            .map(|p| {
                let r = p.range();
                (
                    p.name().to_string(),
                    serde_json::json!({
                        "type": "number",
                        "minimum": r.least,
                        "maximum": r.largest,
                        "description": format!("{} ({}) the law plans with", p.path(), p.unit()),
                    }),
                )
            })
            .collect();
        schemars::json_schema!({
            "type": "object",
            "description": "The system fields a law plans with where they differ from `system` \
                            (the run's): an elastic feedforward law's stretch and a feedback \
                            law's T_ref come from them. Read by simulate.",
            "properties": props,
            "additionalProperties": false,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn plan_fields_are_system_fields_without_l0_and_tk() {
        let fields: Vec<Param> = plan_fields().collect();
        assert_eq!(
            fields,
            [
                Param::TugMass,
                Param::DebrisMass,
                Param::Thrust,
                Param::Stiffness,
                Param::Damping
            ]
        );
        let nominal = SystemParams::table1();
        let mut actual = nominal;
        actual.tether.stiffness_n = 9000.0;
        actual.initial_length_m = 22.0;
        let plan = LawPlan::between(&nominal, &actual).unwrap();
        assert_eq!(plan.0, vec![(Param::Stiffness, 6000.0)]);
        assert_eq!(plan.apply(&actual), nominal.plan_for(&actual));
        assert_eq!(LawPlan::between(&nominal, &nominal), None);
    }
}
