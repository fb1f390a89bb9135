//! The searched family around one seed (the feedforward law's harmonics, shaping time and
//! thrust as one coordinate vector, with bounds) and the seeds the search starts from.

use crate::problem::{Family, OptimiseSettings, Problem, ThrustSpec};
use crate::scenario::{ElasticSettings, Scenario};
use crate::solution::Status;
use rayon::prelude::*;
use tether_sim::{FeedforwardOptions, LawSpec, SystemParams};

use super::tuning::*;

/// The searched family around one seed.
#[derive(Debug, Clone)]
pub(super) struct Space {
    /// Full cosine coefficients of the seed reference.
    pub(super) base: Vec<f64>,
    /// Whether the base is an odd series (c0 = 1, no even harmonics): the reference is then
    /// written as `odd_cosine`.
    pub(super) odd: bool,
    pub(super) harmonics: usize,
    /// Free thrust bounds, or `None` (fixed).
    pub(super) thrust: Option<(f64, f64)>,
    pub(super) fixed_thrust: f64,
    pub(super) shaped: bool,
    pub(super) limits: FeedforwardOptions,
    pub(super) tk: f64,
}

impl Space {
    /// Bounds of each coordinate.
    pub(super) fn bounds(&self) -> Vec<(f64, f64)> {
        let mut b = Vec::new();
        if let Some(r) = self.thrust {
            b.push(r);
        }
        for _ in 0..self.harmonics {
            b.push((-MAX_HARMONIC_STEP, MAX_HARMONIC_STEP));
        }
        if self.shaped {
            b.push((MIN_SHAPING_S.ln(), (self.tk / 2.0).max(MIN_SHAPING_S).ln()));
        }
        b
    }

    /// Initial trust radius and finite-difference step of each coordinate.
    pub(super) fn scales(&self) -> (Vec<f64>, Vec<f64>) {
        let (mut r, mut h) = (Vec::new(), Vec::new());
        if let Some((lo, hi)) = self.thrust {
            r.push((0.1 * (hi - lo)).max(5.0));
            h.push(0.25);
        }
        for _ in 0..self.harmonics {
            r.push(0.05);
            h.push(2e-3);
        }
        if self.shaped {
            r.push(0.5);
            h.push(0.02);
        }
        (r, h)
    }

    pub(super) fn coefficients(&self, theta: &[f64]) -> Vec<f64> {
        let len = self.base.len().max(2 * self.harmonics + 2);
        let mut c = self.base.clone();
        c.resize(len, 0.0);
        for (j, t) in theta.iter().enumerate() {
            c[2 * j + 3] += t;
            c[1] -= t;
        }
        c
    }

    /// The law and thrust at x.
    pub(super) fn decode(&self, x: &[f64]) -> (LawSpec, f64) {
        let mut i = 0;
        let thrust = if self.thrust.is_some() {
            i += 1;
            x[0]
        } else {
            self.fixed_thrust
        };
        let c = self.coefficients(&x[i..i + self.harmonics]);
        i += self.harmonics;
        let shaping = self.shaped.then(|| x[i].exp());
        let reference = if self.odd {
            LawSpec::OddCosine {
                coefficients: c.iter().skip(1).step_by(2).copied().collect(),
            }
        } else {
            LawSpec::Cosine { coefficients: c }
        };
        (
            LawSpec::elastic_feedforward(
                reference,
                FeedforwardOptions {
                    shaping_time_s: shaping,
                    ..self.limits
                },
            ),
            thrust,
        )
    }
}

/// The rigid optimiser's peak-optimal cosine law at thrust `f`, optionally reel-speed limited:
/// its full cosine coefficients, or `None` if it has none to offer.
pub(super) fn rigid_seed(system: &SystemParams, f: f64, speed: Option<f64>) -> Option<Vec<f64>> {
    let p = Problem {
        system: *system,
        settings: OptimiseSettings {
            family: Family::Cosine,
            terms: RIGID_SEED_TERMS,
            thrust_n: ThrustSpec::Fixed(f),
            max_reel_speed_mps: speed,
            ..OptimiseSettings::default()
        },
    };
    let sol = crate::solve::solve(&p).ok()?;
    if sol.status != Status::Optimal {
        return None;
    }
    Some(sol.law?.full_cosine_coefficients())
}

/// A seed: its family and starting point.
pub(super) struct Seed {
    pub(super) space: Space,
    pub(super) x: Vec<f64>,
    pub(super) label: String,
}

pub(super) fn seeds(
    system: &SystemParams,
    s: &ElasticSettings,
    scenarios: &[Scenario],
) -> Vec<Seed> {
    let (lo, hi) = s.thrust_n.bounds();
    let thrusts: Vec<f64> = if hi > lo {
        SEED_THRUST_FRACTIONS
            .iter()
            .map(|q| lo + q * (hi - lo))
            .collect()
    } else {
        vec![hi]
    };
    let limits = FeedforwardOptions {
        shaping_time_s: None,
        max_reel_speed_mps: s.max_reel_speed_mps,
        max_reel_accel_mps2: s.max_reel_accel_mps2,
    };
    let d_max = scenarios
        .iter()
        .map(|c| c.tug_position_m - c.debris_position_m)
        .fold(system.initial_length_m, f64::max);
    let ref_speed = s
        .max_reel_speed_mps
        .map(|v| 0.9 * v * system.initial_length_m / d_max);
    // Shapes: law (8), the user's law, then the rigid optima (solved in parallel).
    let mut shapes: Vec<(Vec<f64>, bool, String, Option<f64>)> =
        vec![(vec![1.0, 1.0], true, "law (8)".into(), None)];
    if let Some(law) = &s.law {
        let (reference, tau) = match law {
            LawSpec::ElasticFeedforward {
                reference,
                shaping_time_s,
                ..
            } => (reference.as_ref().clone(), *shaping_time_s),
            other => (other.clone(), None),
        };
        let odd = matches!(reference, LawSpec::OddCosine { .. });
        shapes.push((
            reference.full_cosine_coefficients(),
            odd,
            "the settings' law".into(),
            tau,
        ));
    }
    let mut rigid_jobs: Vec<(f64, Option<f64>)> = Vec::new();
    if s.design.rigid_seeds {
        rigid_jobs.extend(thrusts.iter().map(|&f| (f, None)));
    }
    if s.design.rigid_seeds && ref_speed.is_some() {
        rigid_jobs.extend(thrusts.iter().map(|&f| (f, ref_speed)));
    }
    let rigid: Vec<Option<Vec<f64>>> = rigid_jobs
        .par_iter()
        .map(|&(f, v)| rigid_seed(system, f, v))
        .collect();
    for ((f, v), c) in rigid_jobs.iter().zip(rigid) {
        if let Some(c) = c {
            let label = match v {
                Some(v) => format!("rigid optimum at {f:.1} N with |dl/dt| <= {v:.3} m/s"),
                None => format!("rigid optimum at {f:.1} N"),
            };
            shapes.push((c, false, label, None));
        }
    }
    let mut out = Vec::new();
    for (base, odd, label, tau) in shapes {
        let mut taus: Vec<Option<f64>> = vec![None];
        taus.extend(SEED_SHAPING_S.iter().map(|t| Some(*t)));
        if let Some(t) = tau {
            if !taus.contains(&Some(t)) {
                taus.push(Some(t));
            }
        }
        for tau in taus {
            for &f in &thrusts {
                let space = Space {
                    base: base.clone(),
                    odd,
                    harmonics: s.design.extra_harmonics,
                    thrust: (hi > lo).then_some((lo, hi)),
                    fixed_thrust: hi,
                    shaped: tau.is_some(),
                    limits,
                    tk: system.duration_s,
                };
                let mut x = Vec::new();
                if space.thrust.is_some() {
                    x.push(f);
                }
                x.extend(std::iter::repeat_n(0.0, space.harmonics));
                if let Some(t) = tau {
                    x.push(t.max(MIN_SHAPING_S).ln());
                }
                out.push(Seed {
                    space,
                    x,
                    label: format!(
                        "{label}, F = {f:.1} N, {}",
                        match tau {
                            Some(t) => format!("shaping {t} s"),
                            None => "natural transient".into(),
                        }
                    ),
                });
            }
        }
    }
    out
}
