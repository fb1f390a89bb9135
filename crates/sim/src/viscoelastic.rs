//! The viscoelastic tether of §IV, eqs. (24)–(28), with the slack switch H_v and two forms of
//! the tension: the paper's (damping may make a taut tether push) and `no_compression`.

use crate::integrate::System;
use crate::law::{LawEval, LengthLaw};
use crate::params::SystemParams;
pub use crate::params::TensionForm;

/// Index of each component of the viscoelastic state vector.
pub mod idx {
    /// Tug position x1 (m).
    pub const X1: usize = 0;
    /// Debris position x2 (m).
    pub const X2: usize = 1;
    /// Tug velocity (m/s).
    pub const V1: usize = 2;
    /// Debris velocity (m/s).
    pub const V2: usize = 3;
    /// Work done by the tether on the two bodies, −∫ T ḋ dt (J).
    pub const W_TETHER: usize = 4;
    /// Work of the winch on the bodies and the tether's elastic energy, ∫ −EA L̇ (ε + ε²/2) dt
    /// while taut (J); with C = 0 and F = 0 it balances the mechanical energy exactly.
    pub const W_WINCH: usize = 5;
}

/// Number of state components: x1, x2, v1, v2 and two work quadratures.
pub const STATE_LEN: usize = 6;

/// The tether force at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherForce {
    /// Tension T (N), positive pulling the bodies together.
    pub tension: f64,
    /// Whether the tether is taut (|x1 − x2| > L, the switch H_v of eq. (24)).
    pub taut: bool,
    /// Strain ε of eq. (27).
    pub strain: f64,
    /// Strain rate ε̇ of eq. (28).
    pub strain_rate: f64,
}

/// The viscoelastic two-body system, eqs. (24)–(28), under a commanded length law.
#[derive(Debug, Clone)]
pub struct Viscoelastic {
    /// System parameters (masses, thrust, EA, C and the tension form, `tether.tension`).
    pub params: SystemParams,
    /// The commanded unstretched length L(t).
    pub law: LengthLaw,
}

/// Below this length (m) the strain's division by L is guarded; runs end well above it at the
/// length floor.
const L_GUARD: f64 = 1e-12;

impl Viscoelastic {
    /// Tension, switch and strain at state `y` with the law evaluated at the same instant; the
    /// switch H_v of eq. (24) is decided by the state (|x1 − x2| > L).
    #[inline]
    pub fn force(&self, u: &LawEval, y: &[f64; STATE_LEN]) -> TetherForce {
        let taut = (y[idx::X1] - y[idx::X2]).abs() > u.l.max(L_GUARD);
        self.force_in(u, y, taut)
    }

    /// The same with the switch given: `taut = true` applies the taut tension formula even a
    /// little past the slack boundary. Integrators hold the switch fixed over a step (a mode)
    /// and cut the step where the boundary is crossed, so each step sees a smooth right-hand
    /// side.
    #[inline]
    pub fn force_in(&self, u: &LawEval, y: &[f64; STATE_LEN], taut: bool) -> TetherForce {
        Coefficients::new(&self.params).force(u, y, taut)
    }

    /// The right-hand side of eqs. (24)–(28) with the switch given (see [`Self::force_in`]).
    #[inline]
    pub fn rhs_in(&self, u: &LawEval, y: &[f64; STATE_LEN], taut: bool) -> [f64; STATE_LEN] {
        Coefficients::new(&self.params).rhs(u, y, taut)
    }

    /// Mechanical energy: kinetic energy plus the tether's elastic energy EA·L·ε²/2 while taut.
    pub fn energy(&self, u: &LawEval, y: &[f64; STATE_LEN]) -> f64 {
        let p = &self.params;
        let fo = self.force(u, y);
        let ke =
            0.5 * p.tug_mass_kg * y[idx::V1].powi(2) + 0.5 * p.debris_mass_kg * y[idx::V2].powi(2);
        let pe = if fo.taut {
            0.5 * p.tether.stiffness_n * u.l * fo.strain * fo.strain
        } else {
            0.0
        };
        ke + pe
    }
}

impl System<STATE_LEN> for Viscoelastic {
    /// x1, x2, v1, v2: the work quadratures only accumulate.
    const READS: usize = 4;
    type Inputs = LawEval;

    #[inline]
    fn inputs(&self, t: f64) -> LawEval {
        self.law.eval(t)
    }

    /// The right-hand side with the switch decided by the state (discontinuous at |d| = L).
    #[inline]
    fn rhs(&self, _t: f64, u: &LawEval, y: &[f64; STATE_LEN]) -> [f64; STATE_LEN] {
        let taut = (y[idx::X1] - y[idx::X2]).abs() > u.l.max(L_GUARD);
        self.rhs_in(u, y, taut)
    }
}

/// The viscoelastic model with its switch held fixed: the smooth system an integrator steps
/// between two switching events.
#[derive(Debug, Clone, Copy)]
pub struct InMode<'a> {
    /// The model.
    pub model: &'a Viscoelastic,
    /// Whether the taut formula applies.
    pub taut: bool,
}

impl System<STATE_LEN> for InMode<'_> {
    /// x1, x2, v1, v2: the work quadratures only accumulate.
    const READS: usize = 4;
    type Inputs = LawEval;

    #[inline]
    fn inputs(&self, t: f64) -> LawEval {
        self.model.law.eval(t)
    }

    #[inline]
    fn rhs(&self, _t: f64, u: &LawEval, y: &[f64; STATE_LEN]) -> [f64; STATE_LEN] {
        self.model.rhs_in(u, y, self.taut)
    }
}

/// The constants of eqs. (24)–(28) for one system and tension form, with the reciprocal masses
/// precomputed: the one implementation of the tether force and the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Coefficients {
    stiffness: f64,
    damping: f64,
    thrust: f64,
    inv_m1: f64,
    inv_m2: f64,
    no_compression: bool,
}

impl Coefficients {
    /// The constants of `params` under its tension form.
    #[inline]
    pub(crate) fn new(params: &SystemParams) -> Self {
        Self {
            stiffness: params.tether.stiffness_n,
            damping: params.tether.damping_ns,
            thrust: params.thrust_n,
            inv_m1: 1.0 / params.tug_mass_kg,
            inv_m2: 1.0 / params.debris_mass_kg,
            no_compression: params.tether.tension == TensionForm::NoCompression,
        }
    }

    /// Tension T = H_v (EA ε + C ε̇) of eqs. (24)–(26) (clamped at zero for `no_compression`),
    /// strain (27) and strain rate (28), with the switch H_v given as `taut`.
    #[inline(always)]
    pub(crate) fn force(&self, u: &LawEval, y: &[f64; STATE_LEN], taut: bool) -> TetherForce {
        let d = y[idx::X1] - y[idx::X2];
        let ad = d.abs();
        let l = u.l.max(L_GUARD);
        let inv_l = 1.0 / l;
        let strain = ad * inv_l - 1.0;
        let rel_v = y[idx::V1] - y[idx::V2];
        let dd = if ad > 0.0 { d.signum() * rel_v } else { 0.0 };
        let strain_rate = (dd - u.ldot * (1.0 + strain)) * inv_l;
        let mut tension = if taut {
            self.stiffness * strain + self.damping * strain_rate
        } else {
            0.0
        };
        if self.no_compression && tension < 0.0 {
            tension = 0.0;
        }
        TetherForce {
            tension,
            taut,
            strain,
            strain_rate,
        }
    }

    /// The right-hand side of eqs. (24)–(28) and the two work quadratures, with the switch
    /// given as `taut`.
    #[inline(always)]
    pub(crate) fn rhs(&self, u: &LawEval, y: &[f64; STATE_LEN], taut: bool) -> [f64; STATE_LEN] {
        if !taut {
            // H_v = 0: no tension, no winch work; the tug coasts under its thrust.
            return [
                y[idx::V1],
                y[idx::V2],
                self.thrust * self.inv_m1,
                0.0,
                0.0,
                0.0,
            ];
        }
        let rel_v = y[idx::V1] - y[idx::V2];
        let fo = self.force(u, y, true);
        // The tether pulls each body toward the other, whichever side it is on: with x1 > x2
        // (always, before a collision) this is eq. (24) as printed; after the 1-D bodies pass
        // through each other (runs told to continue through collisions) the force follows the
        // line, as the |x1 − x2| in eqs. (27)–(28) implies.
        let d = y[idx::X1] - y[idx::X2];
        let pull = if d >= 0.0 { fo.tension } else { -fo.tension };
        let winch = -self.stiffness * u.ldot * (fo.strain + 0.5 * fo.strain * fo.strain);
        [
            y[idx::V1],
            y[idx::V2],
            (self.thrust - pull) * self.inv_m1,
            pull * self.inv_m2,
            -pull * rel_v,
            winch,
        ]
    }
}

/// The model in one mode with its [`Coefficients`] precomputed, the mode a type parameter so
/// each mode's right-hand side compiles to its own code: what the run's driver steps.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fixed<'a, const TAUT: bool> {
    /// The model (for its law).
    pub model: &'a Viscoelastic,
    /// Its constants.
    pub k: Coefficients,
}

impl<const TAUT: bool> System<STATE_LEN> for Fixed<'_, TAUT> {
    /// x1, x2, v1, v2: the work quadratures only accumulate.
    const READS: usize = 4;
    type Inputs = LawEval;

    #[inline]
    fn inputs(&self, t: f64) -> LawEval {
        self.model.law.eval(t)
    }

    #[inline(always)]
    fn rhs(&self, _t: f64, u: &LawEval, y: &[f64; STATE_LEN]) -> [f64; STATE_LEN] {
        self.k.rhs(u, y, TAUT)
    }
}
