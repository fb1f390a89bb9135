//! The thrust margin of a law (docs/elastic.md, "Thrust thresholds"): the least thrust in
//! `settings.thrust_n` at which the law passes every scenario × form, found by a bracket and a
//! k-section whose candidates are simulated in parallel.
//!
//! **Method.** Round 0 simulates both ends of the range. If the top fails, no thrust in the
//! range works (`infeasible`, naming the scenario, form, requirement and time at the top); if
//! the bottom passes, it is the answer. Otherwise every round places
//! `threshold_candidates` = k equally spaced thrusts inside the bracket (lo fails, hi passes),
//! simulates all k × scenarios × forms runs at once (rayon, collected in input order), and
//! keeps the smallest passing candidate as hi and the candidate below it as lo, until
//! hi − lo ≤ `thrust_tolerance_n`. Each round shrinks the bracket (k + 1)-fold, so [0, 500] N
//! to 0.5 N takes 5 rounds with k = 3 (about 130 runs for cases a–d under two forms). The
//! candidates depend only on the bracket, never on the thread count, so the answer is the same
//! on any number of threads.
//!
//! **What it guarantees.** `thrust_n` was simulated and passes every scenario × form;
//! `failing_below_n`, at most `thrust_tolerance_n` below it, was simulated and fails (its
//! outcomes are in `scenarios_below`). Both at the simulation tolerance of the settings.
//!
//! **What it does not.** Passing is not guaranteed to be monotone in the thrust: more thrust
//! closes the bodies faster while slack, and the collision of case d under `no_compression`
//! comes and goes as a graze near 160 N. The search finds *a* pass/fail boundary; thrusts below
//! `failing_below_n` that were never simulated may pass. Every round checks its candidates for
//! a failure above a pass and reports it in `non_monotone`; an empty list means no such
//! evidence was seen on the tested thrusts (all listed in `tested`), not that none exists.
//!
//! **The paper's law (8), cases (29) a–d** (Table 1, [0, 500] N, dopri5 at rtol 1e-9, 0.5 N;
//! `cargo bench -p tether-optim --bench elastic` times it): case d sets the threshold under
//! either form, and cases a–c pass at every tested thrust from 125 N up.
//!
//! | tension form | threshold `thrust_n` | `failing_below_n` (case d collides) |
//! |---|---|---|
//! | `paper` | 128.906 N | 128.418 N: at 17.307 s, 0.108 m/s |
//! | `no_compression` | 160.156 N | 159.668 N: at 15.568 s, 0.170 m/s (a graze) |
//! | both | 160.156 N | as `no_compression` |
//!
//! So the paper's 150 N (Fig. 5) suffices under its own form and does not under
//! `no_compression`. A scan at 0.5 N steps over [100, 200] N found no non-monotone pass/fail
//! pair under either form. The verdict depends on the form because the paper's form lets the
//! damping term push while the tether is still taut (T = EA ε + C ε̇ < 0 as the bodies rebound
//! from the 30 % stretch), which brakes their approach before the slack flight; a
//! `no_compression` tether cannot push, so the bodies enter free flight faster and only more
//! thrust stops them short of contact (docs/paper-reproduction.md derives the free-flight
//! closest approach d_s − v_s² m1/(2F)).
//!
//! ```
//! use tether_optim::{ElasticObjective, ElasticSettings, Forms};
//! use tether_optim::{min_thrust, ElasticProblem, Status};
//! use tether_sim::{LawSpec, SystemParams};
//! let s = ElasticSettings {
//!     objective: ElasticObjective::MinThrust,
//!     law: Some(LawSpec::paper_law8()),
//!     tension: Forms::both(),
//!     ..ElasticSettings::default()
//! };
//! let problem = ElasticProblem { system: SystemParams::table1(), settings: s };
//! let th = min_thrust(&problem, &LawSpec::paper_law8(), &tether_optim::Silent)?;
//! assert_eq!(th.status, Status::Optimal);
//! let (f, below) = (th.thrust_n.unwrap(), th.failing_below_n.unwrap());
//! assert!(f - below <= 0.5 && th.scenarios.iter().all(|o| o.ok));
//! assert!(th.scenarios_below.iter().any(|o| !o.ok));
//! # Ok::<(), tether_optim::OptimError>(())
//! ```

use crate::error::{OptimError, Result};
use crate::problem::ThrustSpec;
use crate::progress::Observer;
use crate::scenario::{
    evaluate_at, first_violation, ElasticProblem, ElasticSettings, Scenario, ScenarioOutcome,
};
use crate::solution::Status;
use serde::{Deserialize, Serialize};
use tether_sim::{LawSpec, SystemParams};

/// One simulated thrust and what failed there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TestedThrust {
    /// Thrust (N).
    pub thrust_n: f64,
    /// Every scenario × form passed.
    pub ok: bool,
    /// The failing runs, as `scenario/form`.
    pub failing: Vec<String>,
    /// Round in which it was simulated (0: the ends of the range).
    pub round: usize,
}

/// Evidence that passing is not monotone in the thrust: a failure above a pass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct NonMonotone {
    /// A thrust at which everything passed (N).
    pub passes_n: f64,
    /// A higher thrust at which something failed (N).
    pub fails_n: f64,
    /// What failed there, as `scenario/form: message`.
    pub failure: String,
}

/// The answer of [`min_thrust`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Threshold {
    /// `optimal` (a threshold was found) or `infeasible` (the top of the range fails).
    pub status: Status,
    /// Why (always set for `infeasible`; a note otherwise, e.g. the bottom already passes).
    pub message: Option<String>,
    /// The threshold (N): simulated, passes every scenario × form. `null` when infeasible.
    pub thrust_n: Option<f64>,
    /// The highest simulated thrust below `thrust_n` that fails (N), within
    /// `thrust_tolerance_n` of it; `null` when the bottom of the range passes. When infeasible:
    /// the top of the range.
    pub failing_below_n: Option<f64>,
    /// The searched range [min, max] (N).
    pub range_n: [f64; 2],
    /// Each scenario × form outcome at `thrust_n` (empty when infeasible).
    pub scenarios: Vec<ScenarioOutcome>,
    /// Each scenario × form outcome at `failing_below_n`, showing what fails.
    pub scenarios_below: Vec<ScenarioOutcome>,
    /// Failures seen above a pass (empty: no non-monotone evidence on the tested thrusts).
    pub non_monotone: Vec<NonMonotone>,
    /// Every simulated thrust, in the order simulated.
    pub tested: Vec<TestedThrust>,
    /// Rounds of parallel simulation (round 0, the ends of the range, included).
    pub rounds: usize,
    /// Simulations run.
    pub simulations: usize,
}

fn label(o: &ScenarioOutcome) -> String {
    format!("{}/{}", o.scenario, o.tension.name())
}

fn tested(thrust: f64, outs: &[ScenarioOutcome], round: usize) -> TestedThrust {
    TestedThrust {
        thrust_n: thrust,
        ok: outs.iter().all(|o| o.ok),
        failing: outs.iter().filter(|o| !o.ok).map(label).collect(),
        round,
    }
}

/// What fails in `outs`, in words: `scenario d under no_compression collides at …`.
fn describe_failure(outs: &[ScenarioOutcome]) -> String {
    match first_violation(outs) {
        Some((o, v)) => format!(
            "scenario {} under {} {} ({})",
            o.scenario,
            o.tension.name(),
            v.message,
            v.requirement.name()
        ),
        None => "nothing fails".into(),
    }
}

/// The least thrust (to `s.thrust_tolerance_n`) in `s.thrust_n` at which `law` passes every
/// scenario × form of `s`: see the module docs for the method and what it guarantees.
/// `system.thrust_n` is ignored (the law is rebuilt at every thrust: a feedforward law's
/// reference tension depends on it). `observer` hears of each bisection round (done of the
/// rounds the tolerance needs) and may cancel between rounds ([`OptimError::Cancelled`]).
///
/// Errors: an invalid problem (`system.…`, `settings.…`), a law that cannot be built
/// (`law.…`: `law` is this call's own argument, even when it equals `settings.law`), a run
/// that fails to integrate. A range in which nothing passes is not an error: status
/// `infeasible`.
pub fn min_thrust(
    problem: &ElasticProblem,
    law: &LawSpec,
    observer: &dyn Observer,
) -> Result<Threshold> {
    problem.validate()?;
    let scenarios = problem.scenarios();
    threshold_of(
        &problem.system,
        law,
        &problem.settings,
        &scenarios,
        observer,
    )
}

/// [`min_thrust`] for a given law and scenario list (settings already validated).
pub(crate) fn threshold_of(
    system: &SystemParams,
    law: &LawSpec,
    s: &ElasticSettings,
    scenarios: &[Scenario],
    observer: &dyn Observer,
) -> Result<Threshold> {
    let mut b = Bisection::new(system, law, s, scenarios, observer);
    observer.progress(0, b.total);
    // Round 0: both ends of the range.
    let (at_hi, at_lo) = b.ends()?;
    if !at_hi.iter().all(|o| o.ok) {
        return Ok(b.infeasible(at_hi, at_lo));
    }
    let Some(at_lo) = at_lo.filter(|o| !o.iter().all(|x| x.ok)) else {
        return b.bottom_passes(at_hi);
    };
    let [lo0, hi0] = b.th.range_n;
    let mut br = Bracket {
        lo: lo0,
        hi: hi0,
        below: at_lo,
        above: at_hi,
    };
    observer.message(&format!(
        "threshold: round 0: {} N fails, {} N passes, {} simulations",
        br.lo, br.hi, b.th.simulations
    ));
    observer.progress(1, b.total);
    while br.hi - br.lo > s.thrust_tolerance_n {
        if observer.cancelled() {
            return Err(OptimError::Cancelled);
        }
        b.round(&mut br)?;
    }
    observer.progress(b.total, b.total);
    Ok(b.found(br))
}

/// The outcomes at one thrust: one per scenario × form.
type Outcomes = Vec<ScenarioOutcome>;

/// The bracket of a bisection: `lo` fails (its outcomes `below`), `hi` passes (`above`).
struct Bracket {
    lo: f64,
    hi: f64,
    below: Vec<ScenarioOutcome>,
    above: Vec<ScenarioOutcome>,
}

/// One threshold search: its inputs, the rounds the tolerance needs, and the result it fills
/// in as it goes.
struct Bisection<'a> {
    system: &'a SystemParams,
    law: &'a LawSpec,
    s: &'a ElasticSettings,
    scenarios: &'a [Scenario],
    observer: &'a dyn Observer,
    /// Runs per thrust: scenarios × forms.
    per_thrust: usize,
    /// Rounds in all (round 0 and the k-sections the tolerance needs), for progress.
    total: u64,
    /// The result so far.
    th: Threshold,
}

impl<'a> Bisection<'a> {
    /// The range, the number of rounds it needs (each later round shrinks the bracket by
    /// k + 1), and an empty optimal result over it.
    fn new(
        system: &'a SystemParams,
        law: &'a LawSpec,
        s: &'a ElasticSettings,
        scenarios: &'a [Scenario],
        observer: &'a dyn Observer,
    ) -> Self {
        let (lo0, hi0) = match s.thrust_n {
            ThrustSpec::Fixed(f) => (f, f),
            ThrustSpec::Range(r) => (r.min, r.max),
        };
        // Round 0 tests the ends; each later round shrinks the bracket by k + 1.
        let k1 = (s.threshold_candidates + 1) as f64;
        let rounds = if hi0 > lo0 && hi0 - lo0 > s.thrust_tolerance_n {
            ((hi0 - lo0) / s.thrust_tolerance_n).log(k1).ceil().max(0.0) as u64
        } else {
            0
        };
        Self {
            system,
            law,
            s,
            scenarios,
            observer,
            per_thrust: scenarios.len() * s.tension.list().len(),
            total: 1 + rounds,
            th: Threshold {
                status: Status::Optimal,
                message: None,
                thrust_n: None,
                failing_below_n: None,
                range_n: [lo0, hi0],
                scenarios: Vec::new(),
                scenarios_below: Vec::new(),
                non_monotone: Vec::new(),
                tested: Vec::new(),
                rounds: 1,
                simulations: 0,
            },
        }
    }

    /// The outcomes at each thrust of `thrusts`, counted.
    fn evaluate(&mut self, thrusts: &[f64]) -> Result<Vec<Vec<ScenarioOutcome>>> {
        let outs = evaluate_at(self.system, self.law, self.s, self.scenarios, thrusts)?;
        self.th.simulations += thrusts.len() * self.per_thrust;
        Ok(outs)
    }

    /// Round 0: the outcomes at the top of the range and, for a range, at its bottom.
    fn ends(&mut self) -> Result<(Outcomes, Option<Outcomes>)> {
        let [lo0, hi0] = self.th.range_n;
        let ends: Vec<f64> = if hi0 > lo0 { vec![hi0, lo0] } else { vec![hi0] };
        let mut outs = self.evaluate(&ends)?;
        for (f, o) in ends.iter().zip(&outs) {
            self.th.tested.push(tested(*f, o, 0));
        }
        let at_lo = (ends.len() == 2).then(|| outs.pop().unwrap_or_default());
        let at_hi = outs.pop().unwrap_or_default();
        Ok((at_hi, at_lo))
    }

    /// The top of the range fails: infeasible, naming what fails there (and noting a passing
    /// bottom, a non-monotone pair).
    fn infeasible(
        mut self,
        at_hi: Vec<ScenarioOutcome>,
        at_lo: Option<Vec<ScenarioOutcome>>,
    ) -> Threshold {
        let [lo0, hi0] = self.th.range_n;
        let th = &mut self.th;
        let what = describe_failure(&at_hi);
        th.status = Status::Infeasible;
        th.message = Some(if hi0 > lo0 {
            format!("no thrust in [{lo0}, {hi0}] N passes every scenario: at {hi0} N {what}")
        } else {
            format!("the thrust {hi0} N does not pass every scenario: {what}")
        });
        th.failing_below_n = Some(hi0);
        th.scenarios_below = at_hi;
        if let Some(lo) = at_lo {
            if lo.iter().all(|o| o.ok) {
                th.non_monotone.push(NonMonotone {
                    passes_n: lo0,
                    fails_n: hi0,
                    failure: describe_failure(&th.scenarios_below),
                });
                th.message = th.message.take().map(|m| {
                    format!("{m}; the bottom of the range ({lo0} N) passes: passing is not monotone here")
                });
            }
        }
        self.observer.message(&format!(
            "threshold: infeasible, {} simulations",
            th.simulations
        ));
        self.observer.progress(self.total, self.total);
        self.th
    }

    /// The bottom of the range passes (or the thrust is fixed and passes): it is the
    /// threshold, with its outcomes.
    fn bottom_passes(mut self, at_hi: Vec<ScenarioOutcome>) -> Result<Threshold> {
        let [lo0, hi0] = self.th.range_n;
        self.th.thrust_n = Some(lo0);
        self.th.scenarios = if hi0 > lo0 {
            // The bottom of the range passes: it is the threshold.
            evaluate_at(self.system, self.law, self.s, self.scenarios, &[lo0])?
                .pop()
                .unwrap_or_default()
        } else {
            at_hi
        };
        if hi0 > lo0 {
            self.th.simulations += self.per_thrust;
            self.th.message = Some(format!(
                "the least thrust of the range, {lo0} N, already passes every scenario"
            ));
        }
        self.observer.progress(self.total, self.total);
        Ok(self.th)
    }

    /// One k-section round: k candidates inside the bracket, each tested (a failure above a
    /// pass recorded as non-monotone); the smallest passing one becomes `hi`, the one below
    /// it `lo`.
    fn round(&mut self, br: &mut Bracket) -> Result<()> {
        let k = self.s.threshold_candidates;
        let (lo, hi) = (br.lo, br.hi);
        let cands: Vec<f64> = (1..=k)
            .map(|i| lo + (hi - lo) * i as f64 / (k + 1) as f64)
            .collect();
        let outs = self.evaluate(&cands)?;
        let th = &mut self.th;
        let round = th.rounds;
        th.rounds += 1;
        let pass: Vec<bool> = outs.iter().map(|o| o.iter().all(|x| x.ok)).collect();
        for (i, (f, o)) in cands.iter().zip(&outs).enumerate() {
            th.tested.push(tested(*f, o, round));
            if let Some(j) = pass[..i].iter().position(|p| *p) {
                if !pass[i] {
                    th.non_monotone.push(NonMonotone {
                        passes_n: cands[j],
                        fails_n: *f,
                        failure: describe_failure(o),
                    });
                }
            }
        }
        let first_pass = pass.iter().position(|p| *p);
        let mut outs: Vec<Option<Vec<ScenarioOutcome>>> = outs.into_iter().map(Some).collect();
        match first_pass {
            Some(j) => {
                br.hi = cands[j];
                br.above = outs[j].take().unwrap_or_default();
                if j > 0 {
                    br.lo = cands[j - 1];
                    br.below = outs[j - 1].take().unwrap_or_default();
                }
            }
            None => {
                br.lo = cands[k - 1];
                br.below = outs[k - 1].take().unwrap_or_default();
            }
        }
        self.observer.message(&format!(
            "threshold: round {round}: bracket [{:.4}, {:.4}] N, {} simulations",
            br.lo, br.hi, th.simulations
        ));
        self.observer
            .progress((th.rounds as u64).min(self.total), self.total);
        Ok(())
    }

    /// The optimal result at the final bracket: what passes at `hi` and what fails just below.
    fn found(mut self, br: Bracket) -> Threshold {
        let th = &mut self.th;
        let (lo, hi) = (br.lo, br.hi);
        th.thrust_n = Some(hi);
        th.failing_below_n = Some(lo);
        th.scenarios = br.above;
        th.scenarios_below = br.below;
        let what = describe_failure(&th.scenarios_below);
        // An optimal threshold is a pass: say so first, then what fails just below it.
        let found = format!(
            "every scenario × form passes at {} N, the least thrust found; just below, at {} N, {what}",
            tether_sim::number(hi),
            tether_sim::number(lo)
        );
        th.message = Some(if th.non_monotone.is_empty() {
            found
        } else {
            format!(
                "{found}; passing was not monotone on {} tested pair(s): see non_monotone",
                th.non_monotone.len()
            )
        });
        self.th
    }
}
