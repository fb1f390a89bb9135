//! The closed loop's model: the state of a feedback law's run (x1, x2, v1, v2, L, w and five
//! work quadratures), the tether force, and the right-hand side in one slack/taut mode with the
//! feedback part of the winch command held ([`Loop`]). [`crate::closed_loop`] steps it between
//! the controller's sample instants; [`crate::stability`] linearises it. The model is
//! docs/feedback.md.

use crate::feedback::FeedbackLaw;
use crate::integrate::System;
use crate::params::SystemParams;
use crate::series::LawEval;
use crate::viscoelastic::Coefficients;

/// Index of each component of the closed-loop state.
pub mod cidx {
    /// The bodies' four components, x1, x2, v1, v2 (m, m/s), where the open-loop state has
    /// them.
    pub use crate::viscoelastic::idx::{V1, V2, X1, X2};
    /// Free length L (m).
    pub const L: usize = 4;
    /// Payout rate w = L̇ (m/s).
    pub const W: usize = 5;
    /// −∫ T ḋ dt (J), as the open-loop run's tether work.
    pub const W_TETHER: usize = 6;
    /// ∫ −EA w (ε + ε²/2) dt while taut (J), as the open-loop run's winch work.
    pub const W_WINCH: usize = 7;
    /// ∫ F ẋ1 dt (J).
    pub const W_THRUST: usize = 8;
    /// ∫ C ε̇ ṙ dt while taut (J).
    pub const W_DAMP: usize = 9;
    /// ∫ (T − EA ε − C ε̇) ṙ dt while taut (J): nonzero only where `no_compression` clamps.
    pub const W_CLAMP: usize = 10;
}
use cidx as c;

/// Number of closed-loop state components.
pub const CLOSED_LEN: usize = 11;

/// The closed-loop state.
pub(crate) type State = [f64; CLOSED_LEN];

/// The closed loop in one slack/taut mode with the feedback part of the command held: the
/// smooth system a step integrates.
#[derive(Debug, Clone, Copy)]
pub struct Loop<'a> {
    /// The law (reference, gains, winch).
    pub law: &'a FeedbackLaw,
    /// The system actually run (possibly not the one the law was built for).
    pub params: &'a SystemParams,
    /// The held feedback part c_k of the command (m/s).
    pub correction: f64,
    /// Whether the taut formula applies.
    pub taut: bool,
}

/// Tension, strain and strain rate of the closed loop at `y`, with the tension of the
/// paper's form (EA ε + C ε̇ while taut) beside the applied one (clamped for `no_compression`).
#[derive(Debug, Clone, Copy)]
pub struct LoopForce {
    /// The applied tension (N).
    pub tension: f64,
    /// EA ε + C ε̇ while taut, 0 while slack (N).
    pub formula: f64,
    /// ε.
    pub strain: f64,
    /// ε̇ (1/s).
    pub strain_rate: f64,
}

impl Loop<'_> {
    /// The tether force at `y` (L and w from the state).
    #[inline]
    pub fn force(&self, y: &State) -> LoopForce {
        self.force_with(&Coefficients::new(self.params), y)
    }

    /// [`Self::force`] with the system's coefficients `k` (of `self.params`) given.
    #[inline(always)]
    fn force_with(&self, k: &Coefficients, y: &State) -> LoopForce {
        let u = LawEval {
            l: y[c::L],
            ldot: y[c::W],
            lddot: 0.0,
            jerk: 0.0,
        };
        let sim = [y[c::X1], y[c::X2], y[c::V1], y[c::V2], 0.0, 0.0];
        let fo = k.force(&u, &sim, self.taut);
        let t = &self.params.tether;
        let formula = if self.taut {
            t.stiffness_n * fo.strain + t.damping_ns * fo.strain_rate
        } else {
            0.0
        };
        LoopForce {
            tension: fo.tension,
            formula,
            strain: fo.strain,
            strain_rate: fo.strain_rate,
        }
    }

    /// The rate command u at the reference evaluation `r`.
    #[inline]
    pub fn command(&self, r: &LawEval) -> f64 {
        self.law.feedforward(r) + self.correction
    }

    /// The right-hand side with the system's coefficients `k` (of `self.params`) given.
    #[inline(always)]
    fn rhs_with(&self, k: &Coefficients, r: &LawEval, y: &State) -> State {
        let p = self.params;
        let fo = self.force_with(k, y);
        let d = y[c::X1] - y[c::X2];
        let rel_v = y[c::V1] - y[c::V2];
        let sign = if d >= 0.0 { 1.0 } else { -1.0 };
        let pull = sign * fo.tension;
        let rdot = sign * rel_v;
        let w = y[c::W];
        let ea = p.tether.stiffness_n;
        let (winch, damp) = if self.taut {
            (
                -ea * w * (fo.strain + 0.5 * fo.strain * fo.strain),
                p.tether.damping_ns * fo.strain_rate * rdot,
            )
        } else {
            (0.0, 0.0)
        };
        [
            y[c::V1],
            y[c::V2],
            (p.thrust_n - pull) / p.tug_mass_kg,
            pull / p.debris_mass_kg,
            w,
            self.law.options().winch.accel(self.command(r), w),
            -pull * rel_v,
            winch,
            p.thrust_n * y[c::V1],
            damp,
            (fo.tension - fo.formula) * rdot,
        ]
    }
}

impl System<CLOSED_LEN> for Loop<'_> {
    /// x1, x2, v1, v2, L, w: the five work quadratures only accumulate.
    const READS: usize = 6;
    type Inputs = LawEval;

    #[inline]
    fn inputs(&self, t: f64) -> LawEval {
        self.law.reference_eval(t)
    }

    fn rhs(&self, _t: f64, r: &LawEval, y: &State) -> State {
        self.rhs_with(&Coefficients::new(self.params), r, y)
    }
}

/// The loop as a run steps it: a [`Loop`] with its coefficients computed once per run rather
/// than at every right-hand side (the same numbers).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stepped<'a> {
    /// The loop.
    pub(crate) lp: Loop<'a>,
    /// The coefficients of `lp.params`.
    pub(crate) k: Coefficients,
}

impl Stepped<'_> {
    /// [`Loop::force`].
    #[inline]
    pub(crate) fn force(&self, y: &State) -> LoopForce {
        self.lp.force_with(&self.k, y)
    }
}

impl System<CLOSED_LEN> for Stepped<'_> {
    const READS: usize = <Loop<'static> as System<CLOSED_LEN>>::READS;
    type Inputs = LawEval;

    #[inline]
    fn inputs(&self, t: f64) -> LawEval {
        self.lp.inputs(t)
    }

    #[inline]
    fn rhs(&self, _t: f64, r: &LawEval, y: &State) -> State {
        self.lp.rhs_with(&self.k, r, y)
    }
}
