//! What a `solve` response carries for its figure: the curves a rigid solve certified (L,
//! dL/dt and T (eq. (10)) of its law at its thrust, at evenly spaced times over [0, t_k]), and
//! for a viscoelastic solve its law simulated in every capture scenario.

use tether_optim::ElasticSettings;
use tether_sim::{LawSpec, LengthLaw, Rigid, SeriesLaw, SimResult, SystemParams, TensionForm};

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

/// One capture scenario simulated under each tension form, for a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioRuns {
    /// Scenario name.
    pub name: String,
    /// x1(0) (m).
    pub tug_position_m: f64,
    /// One run per tension form.
    pub runs: Vec<(TensionForm, SimResult)>,
}

/// Simulates `law` at `thrust` in every scenario × form of `s` with the settings' integrator
/// (the runs a scenario figure draws).
pub fn scenario_runs(
    system: &SystemParams,
    law: &LawSpec,
    thrust: f64,
    s: &ElasticSettings,
) -> Result<Vec<ScenarioRuns>> {
    let base = system.with_thrust(thrust);
    let set = s.sim_settings();
    let mut out = Vec::new();
    for sc in s.scenario_list(system) {
        let p = sc.system(&base);
        let init = sc.initial_state();
        // On the system the law plans with, as the scenario runs of a solve build it.
        let built = LengthLaw::build(&sc.law_spec(law), &base.plan_for(&p), &init)
            .map_err(|e| ApiError::failed(format!("scenario {}: {e}", sc.name)))?;
        let mut runs = Vec::new();
        for form in s.tension.list() {
            let r = tether_sim::simulate(&p.with_tension(form), &built, &init, &set)
                .map_err(|e| ApiError::failed(format!("scenario {}: {e}", sc.name)))?;
            runs.push((form, r));
        }
        out.push(ScenarioRuns {
            name: sc.name.clone(),
            tug_position_m: sc.tug_position_m,
            runs,
        });
    }
    Ok(out)
}
