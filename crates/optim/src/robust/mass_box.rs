//! Rigid-tether designs certified over a box of masses: [`MassBox`], [`solve_robust`] and the
//! per-corner certificate of its [`RobustSolution`]. The proof that the four corners decide
//! the whole box, and the reduction of the robust problem to certified nominal solves at a
//! fixed thrust, are in `docs/robust.md`, "Rigid tether, masses in a box".

use crate::ThrustSpec;
use crate::{verify, Objective, OptimError, Problem, Requirements, Result, Solution, Status};
use serde::{Deserialize, Serialize};
use tether_sim::{FieldPath, LawSpec, Rigid, SeriesLaw, SystemParams};

/// Bisection and golden-section steps on the thrust stop when the bracket is narrower than
/// this fraction of the thrust range (or of the thrust, if larger).
pub const THRUST_REL_TOL: f64 = 1e-7;

/// Most certified nominal solves one robust solve may run.
pub const MAX_SOLVES: usize = 400;

/// Rounding guard on the corner bounds derived from the reference certificate, in units of
/// f64::EPSILON times the magnitude of the terms (each bound is three products and two sums).
const GUARD_EPS: f64 = 16.0;

/// Uncertain masses: the tug mass m1 and the debris mass m2 each anywhere in a closed
/// interval `[lo, hi]` (kg), 0 < lo ≤ hi. JSON:
/// `{"tug_mass_kg": [700, 800], "debris_mass_kg": [1376, 2064]}` (Table 1's debris ±20 %).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MassBox {
    /// [m1⁻, m1⁺] (kg), required.
    pub tug_mass_kg: [f64; 2],
    /// [m2⁻, m2⁺] (kg), required.
    pub debris_mass_kg: [f64; 2],
}

impl MassBox {
    /// The box `nominal · [1 − rel, 1 + rel]` around each mass of `system` (`rel` in [0, 1)).
    pub fn around(system: &SystemParams, tug_rel: f64, debris_rel: f64) -> Self {
        let (m1, m2) = (system.tug_mass_kg, system.debris_mass_kg);
        Self {
            tug_mass_kg: [m1 * (1.0 - tug_rel), m1 * (1.0 + tug_rel)],
            debris_mass_kg: [m2 * (1.0 - debris_rel), m2 * (1.0 + debris_rel)],
        }
    }

    /// Checks 0 < lo ≤ hi, both finite; errors name `tug_mass_kg[0]` and so on.
    ///
    /// ```
    /// let b = tether_optim::robust::MassBox { tug_mass_kg: [800.0, 700.0], debris_mass_kg: [1.0, 2.0] };
    /// assert_eq!(b.validate().unwrap_err().to_string(),
    ///            "tug_mass_kg[0]: must be <= tug_mass_kg[1] (700), got 800");
    /// ```
    pub fn validate(&self) -> Result<()> {
        for (key, [lo, hi]) in [
            ("tug_mass_kg", self.tug_mass_kg),
            ("debris_mass_kg", self.debris_mass_kg),
        ] {
            for (i, v) in [lo, hi].into_iter().enumerate() {
                if !(v.is_finite() && v > 0.0) {
                    return Err(OptimError::invalid(
                        FieldPath::from(key).index(i),
                        v,
                        "must be finite and > 0",
                    ));
                }
            }
            if lo > hi {
                return Err(OptimError::invalid(
                    FieldPath::from(key).index(0),
                    lo,
                    format!("must be <= {key}[1] ({hi})"),
                ));
            }
        }
        Ok(())
    }

    /// The four corners (m1, m2): (lo, lo), (lo, hi), (hi, lo), (hi, hi).
    pub fn corners(&self) -> [(f64, f64); 4] {
        let [a, b] = self.tug_mass_kg;
        let [c, d] = self.debris_mass_kg;
        [(a, c), (a, d), (b, c), (b, d)]
    }
}

/// One corner of the box: its exact tension extrema for the returned law and thrust (roots of
/// dT/dx), the certified bounds, and the exact verification against the requirements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct CornerCertificate {
    /// m1 (kg).
    pub tug_mass_kg: f64,
    /// m2 (kg).
    pub debris_mass_kg: f64,
    /// Exact min_t T (N), eq. (10) at this corner.
    pub min_tension_n: f64,
    /// Its time (s).
    pub min_tension_time_s: f64,
    /// Exact max_t T (N).
    pub peak_tension_n: f64,
    /// Its time (s).
    pub peak_tension_time_s: f64,
    /// Certified lower bound on T over [0, t_k] (N), ≤ `min_tension_n`.
    pub min_lower_bound_n: f64,
    /// Certified upper bound on T over [0, t_k] (N), ≥ `peak_tension_n`.
    pub peak_upper_bound_n: f64,
    /// `tether_optim::verify` at this corner (T > T_min, eq. (4), (15), the reel limits) passed.
    pub verified: bool,
}

/// The answer of [`solve_robust`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RobustSolution {
    /// `optimal` (certified over the whole box), `infeasible` (no thrust in the range admits a
    /// law of the family for every mass of the box) or `not_converged`.
    pub status: Status,
    /// Why, or a note.
    pub message: Option<String>,
    /// The box.
    pub mass_box: MassBox,
    /// The law.
    pub law: Option<LawSpec>,
    /// Its thrust F (N).
    pub thrust_n: Option<f64>,
    /// Least exact min_t T over the four corners (N): the least tension of any mass in the box.
    pub min_tension_n: Option<f64>,
    /// Largest exact max_t T over the four corners (N): the peak of any mass in the box.
    pub peak_tension_n: Option<f64>,
    /// Certified lower bound on T for every mass of the box and every t (N), ≥ T_min.
    pub min_lower_bound_n: Option<f64>,
    /// Certified upper bound on T for every mass of the box and every t (N).
    pub peak_upper_bound_n: Option<f64>,
    /// Every corner's bounds held and verified; by the monotonicity of eq. (10) in m1 and m2
    /// this certifies the whole box.
    pub certified: bool,
    /// The four corners.
    pub corners: Vec<CornerCertificate>,
    /// The reference corner's certified nominal solve at the chosen thrust, with the adjusted
    /// T_min' (its certificate bounds L̈ for every corner).
    pub reference: Option<Solution>,
    /// T_min' of the reference solve (N).
    pub reference_min_tension_n: Option<f64>,
    /// Certified nominal solves run (bisection and golden section on F).
    pub solves: usize,
}

/// α = m2/m and β = m1 m2/m of a corner: T = α F − β L̈ (eq. (10)).
fn coefficients(sys: &SystemParams) -> (f64, f64) {
    let m = sys.reduced_mass();
    (m / sys.tug_mass_kg, m)
}

/// The systems of the four corners.
fn corner_systems(system: &SystemParams, b: &MassBox) -> [SystemParams; 4] {
    b.corners().map(|(m1, m2)| SystemParams {
        tug_mass_kg: m1,
        debris_mass_kg: m2,
        ..*system
    })
}

/// What one fixed-thrust reference solve gave.
#[derive(Clone)]
struct AtThrust {
    thrust: f64,
    tmin_ref: f64,
    solution: Solution,
    /// max over the corners of the exact peak (N); +∞ unless optimal.
    peak: f64,
}

struct Search<'a> {
    problem: &'a Problem,
    corners: [SystemParams; 4],
    coef: [(f64, f64); 4],
    solves: usize,
}

impl Search<'_> {
    /// T_min'(F) = max_c [α0 F − β0 (α_c F − T_min)/β_c]: the floor of the reference corner 0
    /// that bounds max L̈ by min_c (α_c F − T_min)/β_c, the tightest corner's floor.
    fn reference_floor(&self, f: f64) -> f64 {
        let tmin = self.problem.settings.min_tension_n;
        let (a0, b0) = self.coef[0];
        self.coef
            .iter()
            .map(|&(a, b)| a0 * f - b0 * (a * f - tmin) / b)
            .fold(tmin, f64::max)
    }

    fn at(&mut self, f: f64) -> Result<AtThrust> {
        if self.solves >= MAX_SOLVES {
            return Err(OptimError::Solver(format!(
                "the robust thrust search needed more than {MAX_SOLVES} certified solves"
            )));
        }
        self.solves += 1;
        let tmin_ref = self.reference_floor(f);
        let mut p = self.problem.clone();
        p.system = self.corners[0];
        p.settings.thrust_n = ThrustSpec::Fixed(f);
        p.settings.min_tension_n = tmin_ref;
        p.settings.objective = Objective::PeakTension;
        let solution = crate::solve(&p)?;
        let peak = match (&solution.status, &solution.law) {
            (Status::Optimal, Some(law)) => {
                let series = SeriesLaw::new(
                    law,
                    self.problem.system.initial_length_m,
                    self.problem.system.duration_s,
                )?;
                let mut peak = f64::NEG_INFINITY;
                for sys in &self.corners {
                    let r = Rigid::new(&sys.with_thrust(f), &series)?;
                    peak = peak.max(r.tension_extrema().max_n);
                }
                peak
            }
            _ => f64::INFINITY,
        };
        Ok(AtThrust {
            thrust: f,
            tmin_ref,
            solution,
            peak,
        })
    }
}

fn feasible(a: &AtThrust) -> bool {
    a.solution.status == Status::Optimal
}

/// The law and thrust of the rigid problem `problem` whose constraints hold for *every* mass
/// pair in `mass_box` (the system's own masses are ignored), certified at the four corners:
/// T(t) ≥ `min_tension_n` for all t and all masses, with the least peak over the box
/// (objective `peak_tension`) or the least thrust (objective `work`, then the least peak at
/// it), the reel limits as in [`crate::solve`].
///
/// **Method** (`docs/robust.md`): at a fixed thrust F the box constraints are
/// max L̈ ≤ min_c (α_c F − T_min)/β_c, and the robust peak max_c (α_c F − β_c min L̈) falls as
/// min L̈ rises, so the robust law at F is the certified nominal law of corner 0 at F with
/// T_min' = max_c [α0 F − β0 (α_c F − T_min)/β_c]. Over F the robust peak is convex (a partial minimum
/// of a convex program), and feasibility is monotone (more thrust only raises T): the least
/// feasible F is bisected, then (objective `peak_tension`) a golden-section search minimises
/// the peak on [F_feasible, F_max], both to [`THRUST_REL_TOL`]. The reference certificate
/// bounds L̈ rigorously, which bounds T at every corner; by the monotonicity of eq. (10) in
/// each mass the corners bound the whole box.
///
/// ```
/// use tether_optim::robust::{solve_robust, MassBox};
/// use tether_optim::{Problem, Status};
/// let p = Problem::table1();
/// let b = MassBox::around(&p.system, 0.0, 0.2); // debris mass ±20 %
/// let r = solve_robust(&p, &b)?;
/// assert_eq!(r.status, Status::Optimal);
/// assert!(r.certified && r.min_lower_bound_n.unwrap() >= p.settings.min_tension_n);
/// # Ok::<(), tether_optim::OptimError>(())
/// ```
///
/// Errors: an invalid problem (as [`crate::solve`]: `system.…`, `settings.…`) or box
/// (`mass_box.tug_mass_kg[0]`, …).
/// No law for the whole box is not an error: status `infeasible`.
pub fn solve_robust(problem: &Problem, mass_box: &MassBox) -> Result<RobustSolution> {
    problem.validate()?;
    mass_box.validate().map_err(|e| e.within("mass_box"))?;
    let corners = corner_systems(&problem.system, mass_box);
    for sys in &corners {
        sys.validate()?;
    }
    let mut s = Search {
        problem,
        corners,
        coef: corners.map(|c| coefficients(&c)),
        solves: 0,
    };
    let (lo, hi) = problem.settings.thrust_n.bounds();
    let tol = THRUST_REL_TOL * (hi - lo).max(hi).max(1.0);
    // A fixed thrust must be > 0; F = 0 cannot meet T ≥ 0 anyway (L̈ > 0 somewhere).
    let lo = lo.max(tol.min(hi));
    let empty = |status: Status, message: String, solves: usize| RobustSolution {
        status,
        message: Some(message),
        mass_box: *mass_box,
        law: None,
        thrust_n: None,
        min_tension_n: None,
        peak_tension_n: None,
        min_lower_bound_n: None,
        peak_upper_bound_n: None,
        certified: false,
        corners: Vec::new(),
        reference: None,
        reference_min_tension_n: None,
        solves,
    };
    let top = s.at(hi)?;
    if !feasible(&top) {
        let why = top.solution.message.clone().unwrap_or_default();
        let status = if top.solution.status == Status::Infeasible {
            Status::Infeasible
        } else {
            Status::NotConverged
        };
        return Ok(empty(
            status,
            format!(
                "at the largest thrust {hi} N no law of the family meets the requirements for \
                 every mass of the box (reference corner m1 = {} kg, m2 = {} kg, T_min' = {:.6} N): {why}",
                corners[0].tug_mass_kg, corners[0].debris_mass_kg, top.tmin_ref
            ),
            s.solves,
        ));
    }
    // Least feasible thrust, bisected: `bad` infeasible (or the bottom), `good` feasible.
    let bottom = if hi > lo { Some(s.at(lo)?) } else { None };
    let (mut good, start) = match bottom {
        Some(b) if !feasible(&b) => (top, Some(b.thrust)),
        Some(b) => (b, None),
        None => (top, None),
    };
    if let Some(mut bad) = start {
        while good.thrust - bad > tol {
            let mid = 0.5 * (bad + good.thrust);
            let a = s.at(mid)?;
            if feasible(&a) {
                good = a;
            } else {
                bad = mid;
            }
        }
    }
    let best = if problem.settings.objective == Objective::Work || good.thrust >= hi {
        good
    } else {
        // Golden section on [good, hi] for the convex robust peak.
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (good.thrust, hi);
        let mut x1 = s.at(b - r * (b - a))?;
        let mut x2 = s.at(a + r * (b - a))?;
        let mut best = good;
        loop {
            for c in [&x1, &x2] {
                if c.peak < best.peak {
                    best = c.clone();
                }
            }
            if b - a <= tol {
                break;
            }
            if x1.peak <= x2.peak {
                b = x2.thrust;
                x2 = std::mem::replace(&mut x1, s.at(b - r * (b - a))?);
            } else {
                a = x1.thrust;
                x1 = std::mem::replace(&mut x2, s.at(a + r * (b - a))?);
            }
        }
        best
    };
    certify_box(problem, mass_box, &s, best)
}

/// The corner certificates of the chosen reference solve.
fn certify_box(
    problem: &Problem,
    mass_box: &MassBox,
    s: &Search,
    best: AtThrust,
) -> Result<RobustSolution> {
    let f = best.thrust;
    let sol = best.solution;
    let (Some(law), Some(cert)) = (sol.law.clone(), sol.certificate.clone()) else {
        return Err(OptimError::Solver(
            "an optimal reference solve carries no law or certificate".into(),
        ));
    };
    let series = SeriesLaw::new(
        &law,
        problem.system.initial_length_m,
        problem.system.duration_s,
    )?;
    let (a0, b0) = s.coef[0];
    let (lo0, hi0) = (cert.tension.bound, cert.peak_upper_bound_n);
    // Certified: (α0 F − hi0)/β0 ≤ L̈ ≤ (α0 F − lo0)/β0 on [0, t_k].
    let acc_up = (a0 * f - lo0) / b0;
    let acc_dn = (a0 * f - hi0) / b0;
    let eps = GUARD_EPS * f64::EPSILON;
    let st = &problem.settings;
    let req = Requirements {
        min_tension_n: st.min_tension_n,
        reel_in_only: st.reel_in_only,
        max_reel_speed_mps: st.max_reel_speed_mps,
        max_reel_accel_mps2: st.max_reel_accel_mps2,
    };
    let mut corners = Vec::with_capacity(4);
    for (sys, &(a, b)) in s.corners.iter().zip(&s.coef) {
        let sys = sys.with_thrust(f);
        let ex = Rigid::new(&sys, &series)?.tension_extrema();
        let guard = |acc: f64, ref_t: f64| {
            eps * ((a * f).abs() + (b * acc).abs() + (b / b0) * ((a0 * f).abs() + ref_t.abs()))
        };
        let lower = a * f - b * acc_up - guard(acc_up, lo0);
        let upper = a * f - b * acc_dn + guard(acc_dn, hi0);
        let verified = verify(&sys, &law, &req)?.ok;
        corners.push(CornerCertificate {
            tug_mass_kg: sys.tug_mass_kg,
            debris_mass_kg: sys.debris_mass_kg,
            min_tension_n: ex.min_n,
            min_tension_time_s: ex.min_time_s,
            peak_tension_n: ex.max_n,
            peak_tension_time_s: ex.max_time_s,
            min_lower_bound_n: lower,
            peak_upper_bound_n: upper,
            verified,
        });
    }
    let fold = |g: fn(&CornerCertificate) -> f64, init: f64, pick: fn(f64, f64) -> f64| {
        corners.iter().map(g).fold(init, pick)
    };
    let min_t = fold(|c| c.min_tension_n, f64::INFINITY, f64::min);
    let peak = fold(|c| c.peak_tension_n, f64::NEG_INFINITY, f64::max);
    let lower = fold(|c| c.min_lower_bound_n, f64::INFINITY, f64::min);
    let upper = fold(|c| c.peak_upper_bound_n, f64::NEG_INFINITY, f64::max);
    let certified = cert.certified
        && lower >= st.min_tension_n
        && corners.iter().all(|c| {
            c.verified
                && c.min_lower_bound_n <= c.min_tension_n
                && c.peak_tension_n <= c.peak_upper_bound_n
        });
    let message = if certified {
        format!(
            "certified for every m1 in [{}, {}] kg and m2 in [{}, {}] kg: T >= {lower:.6} N, \
             peak <= {upper:.6} N ({} certified solves)",
            mass_box.tug_mass_kg[0],
            mass_box.tug_mass_kg[1],
            mass_box.debris_mass_kg[0],
            mass_box.debris_mass_kg[1],
            s.solves
        )
    } else {
        "a corner's certificate or verification failed; the law is not certified for the box".into()
    };
    Ok(RobustSolution {
        status: if certified {
            Status::Optimal
        } else {
            Status::NotConverged
        },
        message: Some(message),
        mass_box: *mass_box,
        law: Some(law),
        thrust_n: Some(f),
        min_tension_n: Some(min_t),
        peak_tension_n: Some(peak),
        min_lower_bound_n: Some(lower),
        peak_upper_bound_n: Some(upper),
        certified,
        corners,
        reference: Some(sol),
        reference_min_tension_n: Some(best.tmin_ref),
        solves: s.solves,
    })
}
