//! One capture scenario: the state of both bodies at capture and the system fields it
//! overrides, through the parameter registry.

use crate::error::{OptimError, Result};
use crate::validate::{finite, non_negative, num, positive};
use serde::{Deserialize, Serialize};
use tether_sim::FieldPath;
use tether_sim::{InitialState, LawSpec, Param, Section, SimError, SystemParams};

/// One capture state: where the bodies are and how they move when the tether is attached, and
/// optionally a variation of the tether and the masses. JSON:
/// `{"name": "d", "tug_position_m": 26, "debris_position_m": 0, "tug_velocity_mps": 0,
/// "debris_velocity_mps": 0, "stiffness_n": 5000}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name shown in results and messages (required, unique).
    pub name: String,
    /// x1(0) (m), required: it cannot be guessed.
    pub tug_position_m: f64,
    /// x2(0) (m), default 0.
    #[serde(default)]
    pub debris_position_m: f64,
    /// ẋ1(0) (m/s), default 0.
    #[serde(default)]
    pub tug_velocity_mps: f64,
    /// ẋ2(0) (m/s), default 0.
    #[serde(default)]
    pub debris_velocity_mps: f64,
    /// EA (N) in this scenario; default `null`: the system's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_n: Option<f64>,
    /// C (N·s) in this scenario; default `null`: the system's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ns: Option<f64>,
    /// m1 (kg) in this scenario; default `null`: the system's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tug_mass_kg: Option<f64>,
    /// m2 (kg) in this scenario; default `null`: the system's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub debris_mass_kg: Option<f64>,
    /// Seed of a feedback law's sensor noise in this scenario (replacing the law's `seed`);
    /// default `null`: the law's. Drawn scenarios carry one of their own, a function of the
    /// uncertainty's seed and the scenario's index alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
}

impl Scenario {
    /// The paper's cases (29) for initial length `l0`: a, b, c, d with x1(0) = L0, 0.85 L0,
    /// 1.15 L0, 1.3 L0, x2(0) = 0 (the paper prints x1(0) = 0: docs/model.md, erratum E5), both at
    /// rest. For Table 1 (L0 = 20 m): 20, 17, 23 and 26 m.
    pub fn paper_cases(l0: f64) -> Vec<Self> {
        [("a", 1.0), ("b", 0.85), ("c", 1.15), ("d", 1.3)]
            .into_iter()
            .map(|(name, factor)| Self::at_rest(name, factor * l0))
            .collect()
    }

    /// A scenario with the tug at `tug_position_m`, the debris at 0, both at rest, and the
    /// system's tether and masses.
    pub fn at_rest(name: &str, tug_position_m: f64) -> Self {
        Self {
            name: name.into(),
            tug_position_m,
            debris_position_m: 0.0,
            tug_velocity_mps: 0.0,
            debris_velocity_mps: 0.0,
            stiffness_n: None,
            damping_ns: None,
            tug_mass_kg: None,
            debris_mass_kg: None,
            noise_seed: None,
        }
    }

    /// The capture state.
    pub fn initial_state(&self) -> InitialState {
        InitialState {
            tug_position_m: self.tug_position_m,
            debris_position_m: self.debris_position_m,
            tug_velocity_mps: self.tug_velocity_mps,
            debris_velocity_mps: self.debris_velocity_mps,
        }
    }

    /// The law this scenario runs: `law` itself, or a feedback law with this scenario's
    /// `noise_seed` as its seed.
    pub fn law_spec<'a>(&self, law: &'a LawSpec) -> std::borrow::Cow<'a, LawSpec> {
        match (law, self.noise_seed) {
            (LawSpec::TensionFeedback { reference, options }, Some(seed)) => {
                let mut options = options.clone();
                options.seed = seed;
                std::borrow::Cow::Owned(LawSpec::TensionFeedback {
                    reference: reference.clone(),
                    options,
                })
            }
            _ => std::borrow::Cow::Borrowed(law),
        }
    }

    /// The system with this scenario's overrides applied.
    pub fn system(&self, base: &SystemParams) -> SystemParams {
        let (mut sys, mut init) = (*base, self.initial_state());
        for (param, v) in self.overrides() {
            if let Some(v) = v {
                param.set(&mut sys, &mut init, v);
            }
        }
        sys
    }

    /// The system fields a scenario may override, with this scenario's values.
    pub fn overrides(&self) -> [(Param, Option<f64>); 4] {
        [
            (Param::Stiffness, self.stiffness_n),
            (Param::Damping, self.damping_ns),
            (Param::TugMass, self.tug_mass_kg),
            (Param::DebrisMass, self.debris_mass_kg),
        ]
    }

    /// Sets a drawn parameter: a field of the capture state, or a system field as this
    /// scenario's override. Returns whether the scenario can carry it (the thrust, L0 and t_k
    /// cannot).
    pub fn set(&mut self, param: Param, v: f64) -> bool {
        let slot = match param {
            Param::Stiffness => &mut self.stiffness_n,
            Param::Damping => &mut self.damping_ns,
            Param::TugMass => &mut self.tug_mass_kg,
            Param::DebrisMass => &mut self.debris_mass_kg,
            _ if param.section() == Section::InitialState => {
                let mut init = self.initial_state();
                param.set(&mut SystemParams::table1(), &mut init, v);
                self.tug_position_m = init.tug_position_m;
                self.debris_position_m = init.debris_position_m;
                self.tug_velocity_mps = init.tug_velocity_mps;
                self.debris_velocity_mps = init.debris_velocity_mps;
                return true;
            }
            _ => return false,
        };
        *slot = Some(v);
        true
    }

    /// Checks the fields; errors name them relative to the scenario (`tug_position_m`).
    /// Every value must also lie in its registry range ([`Param::range`]), as the system's
    /// and a dispersion's draws do.
    pub fn validate(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(OptimError::invalid(
                "name",
                format!("{:?}", self.name),
                "must not be empty",
            ));
        }
        let init = self.initial_state();
        for param in Param::of(Section::InitialState) {
            let v = param.get(&SystemParams::table1(), &init);
            finite(param.name(), v, param.unit())?;
        }
        if self.tug_position_m <= self.debris_position_m {
            return Err(OptimError::invalid(
                "tug_position_m",
                num(self.tug_position_m),
                format!(
                    "must be > debris_position_m ({} m): the tug leads",
                    num(self.debris_position_m)
                ),
            ));
        }
        for (param, v) in self.overrides() {
            if let Some(v) = v {
                match param {
                    Param::TugMass | Param::DebrisMass => positive(param.name(), v, param.unit())?,
                    _ => non_negative(param.name(), v, param.unit())?,
                }
            }
        }
        let values = Param::of(Section::InitialState)
            .map(|p| (p, Some(p.get(&SystemParams::table1(), &init))))
            .chain(self.overrides());
        for (param, v) in values {
            match v {
                Some(v) if !param.range().contains(v) => {
                    return Err(OptimError::invalid(
                        param.name(),
                        num(v),
                        param.range().requirement(),
                    ))
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// A `tether-sim` error raised while building or running this scenario (index `i`), named
    /// relative to an [`ElasticProblem`]: the simulation's `initial_state.x` and the system
    /// fields this scenario overrides are `settings.scenarios[i].x`; other system fields stay
    /// `system.…`, law fields `law.…`.
    pub(super) fn sim_error(&self, i: usize, e: SimError) -> OptimError {
        self.placed_error(i, e, true)
    }

    /// A `tether-sim` error raised while building this scenario's law, named as
    /// [`Self::sim_error`] does except that system fields stay `system.…`: the law is built on
    /// the problem's system, not on this scenario's overrides.
    pub(super) fn build_error(&self, i: usize, e: SimError) -> OptimError {
        self.placed_error(i, e, false)
    }

    fn placed_error(&self, i: usize, e: SimError, overrides: bool) -> OptimError {
        let here = FieldPath::root().key("settings").key("scenarios").index(i);
        let overridden = |key: &str| {
            overrides
                && self
                    .overrides()
                    .iter()
                    .any(|(p, v)| v.is_some() && p.name() == key)
        };
        let rename = |field: &FieldPath| -> Option<FieldPath> {
            let segs = field.segments();
            let key = |j: usize| match segs.get(j) {
                Some(tether_sim::Segment::Key(k)) => Some(k.as_str()),
                _ => None,
            };
            let last = match (key(0), key(1), key(2)) {
                // The simulation settings of a run are this section's own keys.
                (Some("simulation"), Some(k), None) => {
                    return Some(FieldPath::root().key("settings").key(k))
                }
                (Some("initial_state"), Some(k), None) => k,
                (Some("system"), Some("tether"), Some(k)) if overridden(k) => k,
                (Some("system"), Some(k), None) if overridden(k) => k,
                _ => return None,
            };
            Some(here.clone().key(last))
        };
        OptimError::Sim(match e {
            SimError::InvalidParameter {
                field,
                value,
                requirement,
            } => SimError::InvalidParameter {
                field: rename(&field).unwrap_or(field),
                value,
                requirement,
            },
            other => other,
        })
    }
}
