//! The state of both bodies at capture (t = 0): the `initial_state` section of a config.

use crate::error::{finite, Result, SimError};
use serde::{Deserialize, Serialize};

/// Positions and velocities of both bodies at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// x1(0) (m).
    pub tug_position_m: f64,
    /// x2(0) (m), default 0 (as in all of the paper's cases).
    #[serde(default)]
    pub debris_position_m: f64,
    /// ẋ1(0) (m/s).
    #[serde(default)]
    pub tug_velocity_mps: f64,
    /// ẋ2(0) (m/s).
    #[serde(default)]
    pub debris_velocity_mps: f64,
}

impl InitialState {
    /// The paper's (14) and case (29a): x1 = L0, x2 = 0, both at rest.
    pub fn at_rest(l0: f64) -> Self {
        Self::stretched(l0, 1.0)
    }

    /// The paper's cases (29): x1 = `factor`·L0, x2 = 0, both at rest (a: 1, b: 0.85, c: 1.15,
    /// d: 1.3).
    pub fn stretched(l0: f64, factor: f64) -> Self {
        Self {
            tug_position_m: factor * l0,
            debris_position_m: 0.0,
            tug_velocity_mps: 0.0,
            debris_velocity_mps: 0.0,
        }
    }

    /// Checks the fields: finite, and the tug ahead of the debris (x1 > x2).
    pub fn validate(&self) -> Result<()> {
        finite("tug_position_m", self.tug_position_m)?;
        finite("debris_position_m", self.debris_position_m)?;
        finite("tug_velocity_mps", self.tug_velocity_mps)?;
        finite("debris_velocity_mps", self.debris_velocity_mps)?;
        if self.tug_position_m <= self.debris_position_m {
            return Err(SimError::invalid(
                "tug_position_m",
                self.tug_position_m,
                "must exceed debris_position_m (the tug leads)",
            ));
        }
        Ok(())
    }
}
