//! A viscoelastic capture problem: the system with its `optimise` settings.

use super::capture::Scenario;
use super::settings::ElasticSettings;
use crate::error::{OptimError, Result};
use serde::{Deserialize, Serialize};
use tether_sim::{FieldPath, SystemParams};

/// A viscoelastic capture problem, mirroring [`crate::Problem`]: the system and the
/// `"model": "viscoelastic"` settings. Errors of the calls that take it name `system.…` and
/// `settings.…` (a law passed separately: `law.…`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ElasticProblem {
    /// The two-body system; its `thrust_n` is the thrust [`ElasticProblem::evaluate`] uses.
    pub system: SystemParams,
    /// Scenarios, requirements, thrust range, integrator and design settings.
    #[serde(default)]
    pub settings: ElasticSettings,
}

impl ElasticProblem {
    /// Table 1 with the default settings (the paper's cases (29), the paper's tension form).
    pub fn table1() -> Self {
        Self {
            system: SystemParams::table1(),
            settings: ElasticSettings::default(),
        }
    }

    /// Validates the system (`system.…`) and the settings (`settings.…`).
    ///
    /// ```
    /// let mut p = tether_optim::ElasticProblem::table1();
    /// p.settings.docking_radius_m = 0.0;
    /// let e = p.validate().unwrap_err();
    /// assert_eq!(e.field().unwrap().to_string(), "settings.docking_radius_m");
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.system
            .validate()
            .map_err(|e| OptimError::from(e.within("system")))?;
        self.settings
            .validate(&self.system)
            .map_err(|e| e.within("settings"))
    }

    /// The scenarios checked: the listed ones, or the paper's cases (29).
    pub fn scenarios(&self) -> Vec<Scenario> {
        self.settings.scenario_list(&self.system)
    }
}

/// An error about the settings' own law (`law.…` from `tether-sim`) named `settings.law.…`.
pub(crate) fn settings_law_path(e: OptimError) -> OptimError {
    let law = FieldPath::root().key("law");
    match e.field() {
        Some(f) if f.starts_with(&law) => e.within("settings"),
        _ => e,
    }
}
