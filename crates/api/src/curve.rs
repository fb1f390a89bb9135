//! The curves a rigid `solve` certified: L, dL/dt and T (eq. (10)) of its law at its thrust,
//! at evenly spaced times over [0, t_k] — what the `solve` figure draws.

use tether_sim::{LawSpec, Rigid, SeriesLaw, SystemParams};

use crate::error::{ApiError, Result};

/// Points of a [`RigidCurve`] (801: 0.0625 s apart on Table 1's 50 s).
pub const RIGID_CURVE_POINTS: usize = 801;

/// A rigid tether's length, reel rate and tension at [`RIGID_CURVE_POINTS`] evenly spaced
/// times over [0, t_k], one entry per time in every column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RigidCurve {
    /// t (s).
    pub time_s: Vec<f64>,
    /// L(t) (m).
    pub length_m: Vec<f64>,
    /// dL/dt (m/s).
    pub reel_rate_mps: Vec<f64>,
    /// T(t) by eq. (10) (N).
    pub tension_n: Vec<f64>,
}

/// The curves of a series `law` on the rigid tether of `system` at `thrust_n` (a failed run
/// when the law is not a series law or the system is out of range: a solve result's law and
/// system are valid by construction).
pub fn rigid_curve(system: &SystemParams, law: &LawSpec, thrust_n: f64) -> Result<RigidCurve> {
    let p = system.with_thrust(thrust_n);
    let fail = |e: tether_sim::SimError| ApiError::failed(format!("the rigid curve: {e}"));
    let series = SeriesLaw::new(law, p.initial_length_m, p.duration_s).map_err(fail)?;
    let rigid = Rigid::new(&p, &series).map_err(fail)?;
    let mut c = RigidCurve::default();
    for i in 0..RIGID_CURVE_POINTS {
        let t = p.duration_s * i as f64 / (RIGID_CURVE_POINTS - 1) as f64;
        let e = series.eval(t);
        c.time_s.push(t);
        c.length_m.push(e.l);
        c.reel_rate_mps.push(e.ldot);
        c.tension_n.push(rigid.tension(t));
    }
    Ok(c)
}
