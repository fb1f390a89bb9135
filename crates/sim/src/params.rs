//! The two-body system's parameters (the paper's Table 1), the tether's tension form, and
//! their validation.

use crate::error::{finite, non_negative, positive, Result};
use serde::{Deserialize, Serialize};

/// The tether's material and its tension form (the `system.tether` section of a config).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Tether {
    /// Tether stiffness EA (N), default 6000 (Table 1).
    pub stiffness_n: f64,
    /// Tether damping C (N·s), default 4000 (Table 1).
    pub damping_ns: f64,
    /// The tension form of eqs. (24)–(26): `paper` (default, as printed: a taut tether may
    /// push) or `no_compression` (clamped at zero). Runs that compare forms pass theirs.
    pub tension: TensionForm,
}

impl Default for Tether {
    fn default() -> Self {
        Self {
            stiffness_n: 6000.0,
            damping_ns: 4000.0,
            tension: TensionForm::Paper,
        }
    }
}

/// Physical parameters of the tug–tether–debris system, named as in Table 1 of the paper.
///
/// Serialized, this is the `system` section of a config: every field defaults to Table 1 and
/// unknown keys are rejected.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SystemParams {
    /// Tug mass m1 (kg).
    pub tug_mass_kg: f64,
    /// Debris mass m2 (kg).
    pub debris_mass_kg: f64,
    /// Tug thrust F along the line (N), constant.
    pub thrust_n: f64,
    /// Initial (unstretched) tether length L0 (m).
    pub initial_length_m: f64,
    /// Manoeuvre duration t_k (s): the length law reaches zero at t_k.
    pub duration_s: f64,
    /// The tether: EA, C and the tension form.
    pub tether: Tether,
}

impl Default for SystemParams {
    fn default() -> Self {
        Self::table1()
    }
}

impl SystemParams {
    /// The paper's Table 1: m1 = 756 kg, m2 = 1720 kg, L0 = 20 m, t_k = 50 s, EA = 6000 N,
    /// C = 4000 N·s, F = 100 N.
    pub fn table1() -> Self {
        Self {
            tug_mass_kg: 756.0,
            debris_mass_kg: 1720.0,
            thrust_n: 100.0,
            initial_length_m: 20.0,
            duration_s: 50.0,
            tether: Tether::default(),
        }
    }

    /// Checks every field: all finite; masses, L0 and t_k > 0; EA, C >= 0. The thrust may have
    /// either sign (a negative thrust is physically odd but well defined).
    ///
    /// ```
    /// let mut p = tether_sim::SystemParams::table1();
    /// p.tug_mass_kg = -3.0;
    /// let e = p.validate().unwrap_err();
    /// assert_eq!(e.to_string(), "tug_mass_kg: must be > 0, got -3");
    /// ```
    pub fn validate(&self) -> Result<()> {
        positive("tug_mass_kg", self.tug_mass_kg)?;
        positive("debris_mass_kg", self.debris_mass_kg)?;
        finite("thrust_n", self.thrust_n)?;
        positive("initial_length_m", self.initial_length_m)?;
        positive("duration_s", self.duration_s)?;
        non_negative("tether.stiffness_n", self.tether.stiffness_n)?;
        non_negative("tether.damping_ns", self.tether.damping_ns)?;
        Ok(())
    }

    /// Total mass m = m1 + m2.
    pub fn total_mass(&self) -> f64 {
        self.tug_mass_kg + self.debris_mass_kg
    }

    /// Reduced mass M = m1 m2 / m (after eq. (10)).
    pub fn reduced_mass(&self) -> f64 {
        self.tug_mass_kg * self.debris_mass_kg / self.total_mass()
    }

    /// ω = π / t_k, eq. (6).
    pub fn omega(&self) -> f64 {
        std::f64::consts::PI / self.duration_s
    }

    /// The system a length law plans with when it runs on `actual`: these (the nominal, the
    /// designer's) masses, thrust, EA and C, with `actual`'s L0, t_k and tension form. L0 and
    /// t_k define the law's L(t) and the winch's encoder knows them; the masses, the thrust
    /// delivered and the tether's EA and C of a capture are not measured. An elastic
    /// feedforward law's planned stretch and a feedback law's T_ref come from this system, so
    /// a dispersion sample or a capture scenario that draws them runs a law that does not
    /// know them.
    ///
    /// ```
    /// let nominal = tether_sim::SystemParams::table1();
    /// let mut actual = nominal;
    /// actual.tether.stiffness_n = 9000.0;
    /// actual.initial_length_m = 21.0;
    /// let plan = nominal.plan_for(&actual);
    /// assert_eq!((plan.tether.stiffness_n, plan.initial_length_m), (6000.0, 21.0));
    /// ```
    #[must_use]
    pub fn plan_for(&self, actual: &SystemParams) -> Self {
        Self {
            initial_length_m: actual.initial_length_m,
            duration_s: actual.duration_s,
            tether: Tether {
                tension: actual.tether.tension,
                ..self.tether
            },
            ..*self
        }
    }

    /// The same system with another thrust.
    #[must_use]
    pub fn with_thrust(mut self, thrust_n: f64) -> Self {
        self.thrust_n = thrust_n;
        self
    }

    /// The same system with another tension form (how a caller runs one system under both
    /// forms: the form is the system's, `tether.tension`).
    #[must_use]
    pub fn with_tension(mut self, form: TensionForm) -> Self {
        self.tether.tension = form;
        self
    }
}

/// How the tension of a taut tether is formed from strain and strain rate.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum TensionForm {
    /// As printed, eqs. (24)–(26): T = H_v (EA ε + C ε̇). When taut, a large negative ε̇ makes T
    /// negative, i.e. the tether pushes. This form reproduces the paper's figures.
    #[default]
    Paper,
    /// T = H_v · max(0, EA ε + C ε̇): a tether cannot push.
    NoCompression,
}

impl TensionForm {
    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::NoCompression => "no_compression",
        }
    }
}
