//! The Pareto front between peak tension and thrust (∝ work, W = (m2/m) L0 F): one certified
//! fixed-thrust peak solve per thrust, from the family's least certified thrust (the work
//! optimum) up to the peak-optimal thrust F*, evaluated in parallel with rayon and collected in
//! order. A front also runs as shards ([`pareto_shard`]) that [`merge_pareto`] joins into
//! exactly the whole front.

use serde::{Deserialize, Serialize};

use crate::dispersion::Shard;
use crate::error::{OptimError, Result};
use crate::exact::{Counters, Ctx};
use crate::problem::{Objective, Problem, ThrustSpec};
use crate::progress::{Counter, Observer};
use crate::solution::{Solution, Status};
use crate::solve::{least_thrust, solve};
use rayon::prelude::*;
use tether_sim::FieldPath;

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
/// the result is that single solution. It is [`pareto_shard`]'s one shard of one.
pub fn pareto(problem: &Problem, points: usize, observer: &dyn Observer) -> Result<Vec<Solution>> {
    let part = pareto_shard(problem, points, Shard::WHOLE, observer)?;
    merge_pareto(&[part])
}

/// One shard of a front ([`pareto_shard`]): the solutions of its points, in index order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct ParetoShard {
    /// Which points: those with index i ≡ K (mod N) of the front's, as a dispersion's samples.
    pub shard: Shard,
    /// The front's number of points (every shard's together).
    pub points: u64,
    /// Whether the front is one solution (the problem is infeasible, or the peak-optimal solve
    /// did not converge): shard 0 then holds it and the other shards none.
    pub single: bool,
    /// This shard's solutions, point index ascending.
    pub solutions: Vec<Solution>,
}

/// The solutions of shard K/N of a front of `points` points: the points with index
/// i ≡ K (mod N), each the same solve as in the whole front (every shard solves the front's
/// two ends again, to place its thrusts). [`merge_pareto`] of shards `0..N` is exactly
/// [`pareto`].
pub fn pareto_shard(
    problem: &Problem,
    points: usize,
    shard: Shard,
    observer: &dyn Observer,
) -> Result<ParetoShard> {
    if points < 2 {
        return Err(OptimError::invalid("points", points, "must be >= 2"));
    }
    shard.validate()?;
    let total = points as u64;
    let part = |single: bool, solutions: Vec<Solution>| ParetoShard {
        shard,
        points: total,
        single,
        solutions,
    };
    if observer.cancelled() {
        return Err(OptimError::Cancelled);
    }
    let (peak, f_least, f_star) = match ends(problem)? {
        Ends::Single(best) => {
            let mine = if shard.index == 0 {
                vec![*best]
            } else {
                Vec::new()
            };
            return Ok(part(true, mine));
        }
        Ends::Range {
            peak,
            f_least,
            f_star,
        } => (peak, f_least, f_star),
    };
    let all = thrusts(f_least, f_star, points);
    let mine: Vec<f64> = shard
        .indices(total)
        .filter_map(|i| usize::try_from(i).ok().and_then(|i| all.get(i).copied()))
        .collect();
    let counter = Counter::new(observer, mine.len() as u64);
    let solutions = mine
        .into_par_iter()
        .map(|f| {
            counter.check()?;
            let mut p = peak.clone();
            p.settings.thrust_n = ThrustSpec::Fixed(f);
            let r = solve(&p);
            counter.tick();
            r
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(part(false, solutions))
}

/// The front of shards `0..N` of one front ([`pareto_shard`]), in any order: every shard
/// once, all of the same front.
pub fn merge_pareto(shards: &[ParetoShard]) -> Result<Vec<Solution>> {
    let bad = |why: String| Err(OptimError::invalid("shards", shards.len(), why));
    let Some(first) = shards.first() else {
        return bad("there are no shards to merge".into());
    };
    let count = first.shard.count;
    let mut by_index: Vec<Option<&ParetoShard>> = vec![
        None;
        usize::try_from(count)
            .unwrap_or(usize::MAX)
            .min(shards.len())
    ];
    if shards.len() as u64 != count {
        return bad(format!(
            "the front has {count} shards, {} given",
            shards.len()
        ));
    }
    for (k, s) in shards.iter().enumerate() {
        // A fault of one shard names it (`shards[2]`).
        let here = FieldPath::from("shards").index(k);
        let bad = |what: String, why: String| Err(OptimError::invalid(here.clone(), what, why));
        if s.shard.count != count || s.points != first.points || s.single != first.single {
            return bad(
                format!("shard {} of {} points", s.shard, s.points),
                format!(
                    "must be of the same front as shard {} of {} points (shard count, points \
                     and kind); it is of another front",
                    first.shard, first.points
                ),
            );
        }
        s.shard
            .validate()
            .map_err(|_| OptimError::invalid(here.clone(), s.shard, "index must be < count"))?;
        // The number of indices i < points with i ≡ K (mod N) (N ≥ 1 by validate).
        let expected = if s.single {
            u64::from(s.shard.index == 0)
        } else if s.shard.index < s.points {
            (s.points - s.shard.index - 1) / s.shard.count + 1
        } else {
            0
        };
        if s.solutions.len() as u64 != expected {
            return bad(
                format!("{} solutions", s.solutions.len()),
                format!("shard {} must hold its {expected} solutions", s.shard),
            );
        }
        // index < count = by_index.len(), checked by validate and the count above.
        let slot = &mut by_index[s.shard.index as usize];
        if slot.is_some() {
            return bad(format!("shard {}", s.shard), "is given twice".into());
        }
        *slot = Some(s);
    }
    let parts: Vec<&ParetoShard> = by_index.into_iter().flatten().collect();
    if first.single {
        return Ok(parts[0].solutions.clone());
    }
    // Point i is the (i / N)-th solution of shard i mod N.
    let n = parts.len();
    let points = usize::try_from(first.points).unwrap_or(usize::MAX);
    Ok((0..points)
        .map(|i| parts[i % n].solutions[i / n].clone())
        .collect())
}

/// The two ends of a front: its thrust range, or the single solution that is the whole front.
enum Ends {
    Single(Box<Solution>),
    Range {
        /// The problem with the peak objective.
        peak: Problem,
        f_least: f64,
        f_star: f64,
    },
}

/// Solves the front's two ends: the peak optimum (its thrust F*) and the work optimum (the
/// least certified thrust).
fn ends(problem: &Problem) -> Result<Ends> {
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
        return Ok(Ends::Single(Box::new(best)));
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
                None => return Ok(Ends::Single(Box::new(best))),
            }
        }
    };
    Ok(Ends::Range {
        peak,
        f_least: f_least.min(f_star),
        f_star,
    })
}
