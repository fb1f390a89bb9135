//! The Pareto front between peak tension and thrust (∝ work, W = (m2/m) L0 F): one certified
//! fixed-thrust peak solve per thrust, from the family's least certified thrust (the work
//! optimum) up to the peak-optimal thrust F*, evaluated in parallel with rayon and collected in
//! order.

use crate::error::{OptimError, Result};
use crate::exact::{Counters, Ctx};
use crate::problem::{Objective, Problem, ThrustSpec};
use crate::progress::{Counter, Observer};
use crate::solution::{Solution, Status};
use crate::solve::{least_thrust, solve};
use rayon::prelude::*;

/// Where the front starts: this fraction of (F* − F_least) above the least thrust F_least
/// (at F_least itself the peak is unbounded as terms grow and the LP is degenerate).
pub const START_FRACTION: f64 = 0.01;

/// The thrusts of a front of `points` points: linear from F_least + 1 %·(F* − F_least) to F*.
///
/// F_least is the thrust of the certified work optimum, not the exact least thrust of the
/// auxiliary law: the solves run with T_min raised by the tightening δ, so thrusts within
/// δ·m1/M of the exact least thrust are infeasible for them, and with few terms (one law in
/// the family, or nearly) F* − F_least is of that order. Both ends are then certified solves
/// of the same fixed-δ LP, and every thrust between them is feasible for it (its feasible
/// set in coefficients × thrust is convex).
fn thrusts(f_least: f64, f_star: f64, points: usize) -> Vec<f64> {
    let lo = f_least + START_FRACTION * (f_star - f_least);
    (0..points)
        .map(|i| lo + (f_star - lo) * i as f64 / (points - 1) as f64)
        .collect()
}

/// The front: `points` solutions (peak objective, thrust fixed), thrust ascending, peak
/// descending. Thrusts above F* are dominated (more work and a higher peak), so the front
/// ends at F*. `settings.thrust_n` must be a range; `settings.objective` is ignored.
/// `observer` hears of each finished point (from worker threads) and may cancel: points not
/// yet started are then skipped and the call returns [`OptimError::Cancelled`].
///
/// Every point is an independent deterministic solve, so the result is identical for any
/// number of rayon threads. If the problem is infeasible or the F* solve does not converge,
/// the result is that single solution.
pub fn pareto(problem: &Problem, points: usize, observer: &dyn Observer) -> Result<Vec<Solution>> {
    if points < 2 {
        return Err(OptimError::invalid("points", points, "must be >= 2"));
    }
    let ThrustSpec::Range(range) = problem.settings.thrust_n else {
        return Err(OptimError::invalid(
            "settings.thrust_n",
            format!("{}", problem.settings.thrust_n.bounds().0),
            "must be a range {\"min\": …, \"max\": …} for a Pareto front",
        ));
    };
    let mut peak = problem.clone();
    peak.settings.objective = Objective::PeakTension;
    let mut work = peak.clone();
    work.settings.objective = Objective::Work;
    // The two ends of the front are independent solves: run them side by side.
    let (best, least) = rayon::join(|| solve(&peak), || solve(&work));
    let best = best?;
    let Some(f_star) = best.thrust_n.filter(|_| best.status == Status::Optimal) else {
        return Ok(vec![best]);
    };
    let least = least?;
    let f_least = match least.thrust_n.filter(|_| least.status == Status::Optimal) {
        Some(f) => f,
        // The work solve did not converge: fall back to the auxiliary law's exact least thrust.
        None => {
            let ctx = Ctx::new(&peak)?;
            let mut k = Counters::default();
            match least_thrust(&ctx, range.min, &mut k)? {
                Some((_, f)) => f,
                None => return Ok(vec![best]),
            }
        }
    };
    let f_least = f_least.min(f_star);
    let counter = Counter::new(observer, points as u64);
    thrusts(f_least, f_star, points)
        .into_par_iter()
        .map(|f| {
            counter.check()?;
            let mut p = peak.clone();
            p.settings.thrust_n = ThrustSpec::Fixed(f);
            let r = solve(&p);
            counter.tick();
            r
        })
        .collect()
}
