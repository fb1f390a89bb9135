//! Verification of a given law over the whole manoeuvre with exact extrema (roots of the
//! derivative in x = cos ωt): boundary conditions (4), T > T_min (eq. (10), (17)), no
//! collision (15), and the reel limits if given.

use crate::basis::Scales;
use crate::error::{OptimError, Result};
use crate::series::{multiply, u_to_t};
use crate::validate::{finite, positive};
use serde::{Deserialize, Serialize};
use tether_sim::chebyshev::{self, eval_t};
use tether_sim::law::BOUNDARY_TOLERANCE;
use tether_sim::{LawSpec, SeriesLaw, SimError, SystemParams};

/// What a law must satisfy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Requirements {
    /// The tension must stay strictly above this (N) on all of [0, t_k]; default 0, i.e. the
    /// tether never goes slack (T > 0, condition (17)).
    pub min_tension_n: f64,
    /// Require L̇ ≤ 0 throughout; default false.
    pub reel_in_only: bool,
    /// Optional limit on |L̇| (m/s).
    pub max_reel_speed_mps: Option<f64>,
    /// Optional limit on |L̈| (m/s²).
    pub max_reel_accel_mps2: Option<f64>,
}

impl Default for Requirements {
    fn default() -> Self {
        Self {
            min_tension_n: 0.0,
            reel_in_only: false,
            max_reel_speed_mps: None,
            max_reel_accel_mps2: None,
        }
    }
}

/// What a solve was asked to meet, to verify its answer with: the same T_min, reel-in and
/// reel limits (the verifier's check is T > T_min; the certified solve meets T ≥ T_min + δ).
///
/// ```
/// use tether_optim::{solve, verify, Problem, Requirements};
/// let p = Problem::table1();
/// let s = solve(&p)?;
/// let system = p.system.with_thrust(s.thrust_n.unwrap());
/// let v = verify(&system, s.law.as_ref().unwrap(), &Requirements::from(&p.settings))?;
/// assert!(v.ok);
/// # Ok::<(), tether_optim::OptimError>(())
/// ```
impl From<&crate::problem::OptimiseSettings> for Requirements {
    fn from(s: &crate::problem::OptimiseSettings) -> Self {
        Self {
            min_tension_n: s.min_tension_n,
            reel_in_only: s.reel_in_only,
            max_reel_speed_mps: s.max_reel_speed_mps,
            max_reel_accel_mps2: s.max_reel_accel_mps2,
        }
    }
}

/// Which requirement a [`Check`] is, so a report can say in words what was compared (the
/// collision check's `value` is a time, the others' a length, tension or rate).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CheckKind {
    /// L(0) = L0.
    StartLength,
    /// L(t_k) = 0.
    EndLength,
    /// T(t) > T_min.
    Tension,
    /// L(t) > 0 before t_k.
    Collision,
    /// L̇(t) ≤ 0.
    ReelIn,
    /// |L̇(t)| ≤ v_max.
    ReelSpeed,
    /// |L̈(t)| ≤ a_max.
    ReelAccel,
    /// A check read back from JSON, whose kind is not stored.
    #[default]
    Unknown,
}

/// One requirement's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Check {
    /// Which requirement (not serialised: `requirement` says it in words).
    #[serde(skip)]
    pub kind: CheckKind,
    /// The requirement in words.
    pub requirement: String,
    /// Met?
    pub ok: bool,
    /// The worst value over the manoeuvre (for the collision check: the first time L ≤ 0, or
    /// t_k if none).
    pub value: f64,
    /// The limit it is compared with.
    pub limit: f64,
    /// When the worst value occurs (s).
    pub time_s: f64,
    /// When the requirement first fails (s), if it does.
    pub first_failure_s: Option<f64>,
}

/// The outcome of [`verify`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Verification {
    /// Every check passed.
    pub ok: bool,
    /// Failing checks first, ordered by the time they first fail; then the passing ones.
    pub checks: Vec<Check>,
    /// The earliest failing check.
    pub first_violation: Option<Check>,
}

fn time_of(x: f64, omega: f64) -> f64 {
    x.clamp(-1.0, 1.0).acos() / omega
}

/// The earliest t in [0, π/ω] at which the T-series `p` (in x = cos ωt) is positive on an
/// interval, `None` if it never is: t = 0 when p(1) > 0, else the root of p (from the
/// colleague matrix) that opens the first sub-interval between roots with p > 0 at its middle.
/// This is how every "first fails at" time is found.
fn first_time_above(p: &[f64], omega: f64) -> Option<f64> {
    if eval_t(p, 1.0) > 0.0 {
        return Some(0.0);
    }
    let mut ts: Vec<f64> = chebyshev::roots_in_unit_interval(p)
        .into_iter()
        .map(|x| time_of(x, omega))
        .collect();
    ts.sort_by(f64::total_cmp);
    let t_end = std::f64::consts::PI / omega;
    for (i, &t) in ts.iter().enumerate() {
        let next = ts.get(i + 1).copied().unwrap_or(t_end);
        let mid = if next > t { 0.5 * (t + next) } else { t };
        if eval_t(p, (omega * mid).cos()) > 0.0 {
            return Some(t);
        }
    }
    None
}

/// Checks `law` for `system` (with `system.thrust_n`) against `req` over the whole of
/// [0, t_k], using exact extrema of the Chebyshev polynomials in x = cos ωt.
///
/// ```
/// use tether_optim::{verify, Requirements};
/// use tether_sim::{LawSpec, SystemParams};
/// let v = verify(&SystemParams::table1(), &LawSpec::paper_law8(), &Requirements::default())?;
/// assert!(v.ok);
/// # Ok::<(), tether_optim::OptimError>(())
/// ```
pub fn verify(system: &SystemParams, law: &LawSpec, req: &Requirements) -> Result<Verification> {
    check_inputs(system, law, req)?;
    let v = Verifier::new(system, law);
    let mut checks = v.boundary_checks();
    checks.push(v.tension_check(system.thrust_n, req.min_tension_n));
    checks.push(v.collision_check());
    let reel = v.reel();
    if req.reel_in_only {
        checks.push(v.reel_in_check(&reel));
    }
    if let Some(vmax) = req.max_reel_speed_mps {
        checks.push(v.reel_speed_check(&reel, vmax));
    }
    if let Some(amax) = req.max_reel_accel_mps2 {
        checks.push(v.reel_accel_check(&reel, amax));
    }
    Ok(ordered(checks))
}

/// The input errors (as opposed to failed checks): the system, the requirements' numbers, the
/// law's coefficient count and finiteness. A boundary-condition miss is a failed check.
fn check_inputs(system: &SystemParams, law: &LawSpec, req: &Requirements) -> Result<()> {
    system
        .validate()
        .map_err(|e| OptimError::from(e.within("system")))?;
    finite("requirements.min_tension_n", req.min_tension_n, "N")?;
    for (f, v, unit) in [
        (
            "requirements.max_reel_speed_mps",
            req.max_reel_speed_mps,
            "m/s",
        ),
        (
            "requirements.max_reel_accel_mps2",
            req.max_reel_accel_mps2,
            "m/s²",
        ),
    ] {
        if let Some(v) = v {
            positive(f, v, unit)?;
        }
    }
    // Coefficient count and finiteness are input errors; a boundary-condition miss is a
    // failed check.
    match SeriesLaw::new(law, system.initial_length_m, system.duration_s) {
        Ok(_) | Err(SimError::BoundaryCondition { .. }) => Ok(()),
        Err(e) => Err(e.within("law").into()),
    }
}

/// Failing checks first, by the time they first fail (stable for the passing ones), and the
/// verdict.
fn ordered(mut checks: Vec<Check>) -> Verification {
    checks.sort_by(|a, b| match (a.first_failure_s, b.first_failure_s) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    });
    let first_violation = checks.first().filter(|c| !c.ok).cloned();
    Verification {
        ok: checks.iter().all(|c| c.ok),
        checks,
        first_violation,
    }
}

/// One law on one system, as the checks read it: the full cosine coefficients, the length
/// L = (L0/2)·Σ c_k T_k(x) as a T-series, and the scales.
struct Verifier {
    /// The full cosine coefficients c_k.
    c: Vec<f64>,
    /// The law's scales (ω, rate and acceleration units, the tension series).
    sc: Scales,
    /// L0 (m).
    l0: f64,
    /// t_k (s).
    tk: f64,
    /// ω (rad/s).
    w: f64,
    /// L(x) as a T-series (m).
    ls: Vec<f64>,
}

/// The reel-rate series the reel checks share.
struct Reel {
    /// Q(x), with L̇ = −(L0ω/2) sin ωt Q(x).
    q: Vec<f64>,
    /// L̈(x) as a T-series.
    acc: Vec<f64>,
    /// Where L̇ can be extreme: the roots of L̈, and both ends.
    rate_crit: Vec<f64>,
}

impl Verifier {
    /// The law's series on `system`.
    fn new(system: &SystemParams, law: &LawSpec) -> Self {
        let c = law.full_cosine_coefficients();
        let sc = Scales::new(system);
        let (l0, tk, w) = (system.initial_length_m, system.duration_s, sc.omega);
        let ls: Vec<f64> = c.iter().map(|v| l0 / 2.0 * v).collect();
        Self {
            c,
            sc,
            l0,
            tk,
            w,
            ls,
        }
    }

    /// L(0) = L0 and L(t_k) = 0 within the boundary tolerance (eq. 4).
    fn boundary_checks(&self) -> Vec<Check> {
        let (l0, tk, ls) = (self.l0, self.tk, &self.ls);
        let tol = BOUNDARY_TOLERANCE * l0;
        let l_start = eval_t(ls, 1.0);
        let l_end = eval_t(ls, -1.0);
        vec![
            Check {
                kind: CheckKind::StartLength,
                requirement: "L(0) = L0 (eq. 4)".into(),
                ok: (l_start - l0).abs() <= tol,
                value: l_start,
                limit: l0,
                time_s: 0.0,
                first_failure_s: ((l_start - l0).abs() > tol).then_some(0.0),
            },
            Check {
                kind: CheckKind::EndLength,
                requirement: "L(t_k) = 0 (eq. 4)".into(),
                ok: l_end.abs() <= tol,
                value: l_end,
                limit: 0.0,
                time_s: tk,
                first_failure_s: (l_end.abs() > tol).then_some(tk),
            },
        ]
    }

    /// Tension T = M (F/m1 − L̈) > T_min (eq. 10, 17).
    fn tension_check(&self, thrust_n: f64, min_tension_n: f64) -> Check {
        let w = self.w;
        let ts = self.sc.tension_series(&self.c, thrust_n);
        let (lo, _) = chebyshev::extrema(&ts);
        let tmin_ok = lo.value > min_tension_n;
        let first_t = (!tmin_ok).then(|| {
            // T ≤ T_min ⇔ T_min − T ≥ 0; a mere touch (no interval) fails at the minimum.
            let deficit: Vec<f64> = ts
                .iter()
                .enumerate()
                .map(|(k, v)| if k == 0 { min_tension_n - v } else { -v })
                .collect();
            let at_min = time_of(lo.x, w);
            first_time_above(&deficit, w).map_or(at_min, |t| t.min(at_min))
        });
        Check {
            kind: CheckKind::Tension,
            requirement: format!(
                "tension T(t) > {} N (eq. 10, 17)",
                tether_sim::number(min_tension_n)
            ),
            ok: tmin_ok,
            value: lo.value,
            limit: min_tension_n,
            time_s: time_of(lo.x, w),
            first_failure_s: first_t,
        }
    }

    /// Collision: L(t) ≤ 0 at some t < t_k (condition (15)).
    fn collision_check(&self) -> Check {
        let (tk, w, ls) = (self.tk, self.w, &self.ls);
        let x_end = -1.0 + 1e-9;
        let mut first_hit: Option<f64> = None;
        let mut note = |x: f64| {
            if x > x_end {
                let t = time_of(x, w);
                first_hit = Some(first_hit.map_or(t, |f: f64| f.min(t)));
            }
        };
        for x in chebyshev::roots_in_unit_interval(ls) {
            note(x);
        }
        for x in chebyshev::roots_in_unit_interval(&chebyshev::derivative(ls)) {
            if eval_t(ls, x) <= 0.0 {
                note(x);
            }
        }
        if eval_t(ls, 1.0) <= 0.0 {
            note(1.0);
        }
        let hit = first_hit.unwrap_or(tk);
        Check {
            kind: CheckKind::Collision,
            requirement: "no collision: L(t) > 0 for t < t_k (eq. 15)".into(),
            ok: first_hit.is_none(),
            value: hit,
            limit: tk,
            time_s: hit,
            first_failure_s: first_hit,
        }
    }

    /// The reel rate L̇ = −(L0ω/2) sin ωt Q(x); its extrema in t are where L̈ = 0, plus the
    /// ends.
    fn reel(&self) -> Reel {
        let q = u_to_t(&Scales::reel_u_series(&self.c));
        let acc = self.sc.accel_series(&self.c);
        let mut rate_crit = chebyshev::roots_in_unit_interval(&acc);
        rate_crit.push(1.0);
        rate_crit.push(-1.0);
        Reel { q, acc, rate_crit }
    }

    /// L̇ at x = cos ωt.
    fn rate(&self, reel: &Reel, x: f64) -> f64 {
        -self.sc.rate * (1.0 - x * x).max(0.0).sqrt() * eval_t(&reel.q, x)
    }

    /// The critical point where `f(L̇)` is largest (the first of ties), and that value.
    fn worst_rate(&self, reel: &Reel, f: impl Fn(f64) -> f64) -> (f64, f64) {
        reel.rate_crit
            .iter()
            .map(|&x| (x, f(self.rate(reel, x))))
            .fold(
                (1.0, f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            )
    }

    /// Reel-in only: L̇(t) ≤ 0.
    fn reel_in_check(&self, reel: &Reel) -> Check {
        let w = self.w;
        let (xm, vm) = self.worst_rate(reel, |v| v);
        let ok = vm <= 1e-12 * self.sc.rate;
        // L̇ > 0 inside (0, t_k) ⇔ Q < 0 (sin ωt > 0 there).
        let first = (!ok).then(|| {
            let neg_q: Vec<f64> = reel.q.iter().map(|v| -v).collect();
            let at_worst = time_of(xm, w);
            first_time_above(&neg_q, w).map_or(at_worst, |t| t.min(at_worst))
        });
        Check {
            kind: CheckKind::ReelIn,
            requirement: "reel-in only: L̇(t) ≤ 0".into(),
            ok,
            value: vm,
            limit: 0.0,
            time_s: time_of(xm, w),
            first_failure_s: first,
        }
    }

    /// Reel speed |L̇(t)| ≤ v_max.
    fn reel_speed_check(&self, reel: &Reel, vmax: f64) -> Check {
        let w = self.w;
        let (xm, vm) = self.worst_rate(reel, f64::abs);
        // |L̇| > v_max ⇔ L̇² − v_max² = rate²(1 − x²)Q(x)² − v_max² > 0, a polynomial in x.
        let qs: Vec<f64> = reel.q.iter().map(|v| self.sc.rate * v).collect();
        let mut excess = multiply(&[0.5, 0.0, -0.5], &multiply(&qs, &qs));
        excess[0] -= vmax * vmax;
        Check {
            kind: CheckKind::ReelSpeed,
            requirement: format!("reel speed |L̇(t)| ≤ {} m/s", tether_sim::number(vmax)),
            ok: vm <= vmax,
            value: vm,
            limit: vmax,
            time_s: time_of(xm, w),
            first_failure_s: (vm > vmax)
                .then(|| first_time_above(&excess, w).unwrap_or(time_of(xm, w))),
        }
    }

    /// Reel acceleration |L̈(t)| ≤ a_max.
    fn reel_accel_check(&self, reel: &Reel, amax: f64) -> Check {
        let (w, acc) = (self.w, &reel.acc);
        let (a_lo, a_hi) = chebyshev::extrema(acc);
        let worst = if a_hi.value.abs() >= a_lo.value.abs() {
            a_hi
        } else {
            a_lo
        };
        let vm = worst.value.abs();
        // |L̈| > a_max: L̈ − a_max > 0 or −L̈ − a_max > 0; the earlier crossing counts.
        let first = (vm > amax).then(|| {
            let mut up = acc.clone();
            up[0] -= amax;
            let mut down: Vec<f64> = acc.iter().map(|v| -v).collect();
            down[0] -= amax;
            [first_time_above(&up, w), first_time_above(&down, w)]
                .into_iter()
                .flatten()
                .fold(time_of(worst.x, w), f64::min)
        });
        Check {
            kind: CheckKind::ReelAccel,
            requirement: format!(
                "reel acceleration |L̈(t)| ≤ {} m/s²",
                tether_sim::number(amax)
            ),
            ok: vm <= amax,
            value: vm,
            limit: amax,
            time_s: time_of(worst.x, w),
            first_failure_s: first,
        }
    }
}
