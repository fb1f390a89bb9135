//! The decision vector of a feedback design: x = (k_T, k_L, k_T at each knot of
//! `feedback.schedule_s`, then F when the thrust is free), its box, its start, and the law and
//! thrust it stands for.

use crate::dfo::Bounds;
use crate::error::{OptimError, Result};
use crate::scenario::ElasticSettings;
use tether_sim::{GainKnot, LawSpec, SystemParams};

/// d of a feedback design: k_T, k_L, k_T at each schedule knot, and the thrust when
/// `thrust_n` is a range.
pub fn feedback_decision_variables(s: &ElasticSettings) -> u64 {
    let (lo, hi) = s.thrust_n.bounds();
    2 + s.feedback.schedule_s.len() as u64 + u64::from(hi > lo)
}

/// The decision space of one design.
#[derive(Debug, Clone)]
pub(super) struct Space {
    pub template: LawSpec,
    pub bounds: Bounds,
    pub start: Vec<f64>,
    /// Knot times of the designed k_T schedule (empty: constant gains).
    knots: Vec<f64>,
    /// The fixed thrust, or `None` when it is the last variable.
    fixed_thrust: Option<f64>,
}

impl Space {
    /// The space of `s` (its `law` must be a `tension_feedback` law with constant gains);
    /// the search starts from the law's gains (clamped into the box; its k_T at every knot)
    /// and the system's thrust (clamped into `thrust_n`) unless the search names a start.
    pub fn new(s: &ElasticSettings, system: &SystemParams) -> Result<Self> {
        let (template, k_t, k_l) = match &s.law {
            Some(law @ LawSpec::TensionFeedback { options, .. }) => {
                if !options.gains.schedule.is_empty() {
                    return Err(OptimError::invalid(
                        "law.gains.schedule",
                        format!("{} knots", options.gains.schedule.len()),
                        "must be empty for a feedback design (constant gains are designed)",
                    ));
                }
                (law.clone(), options.gains.k_t, options.gains.k_l)
            }
            _ => {
                return Err(OptimError::invalid(
                    "law.family",
                    "another family",
                    "must be \"tension_feedback\" for a feedback design",
                ))
            }
        };
        let gains = s.feedback.gain_bounds()?;
        let (f_lo, f_hi) = s.thrust_n.bounds();
        let free = f_hi > f_lo;
        let (mut lo, mut hi) = (gains.lo().to_vec(), gains.hi().to_vec());
        if free {
            lo.push(f_lo);
            hi.push(f_hi);
        }
        let bounds = Bounds::new(lo, hi)?;
        let knots = s.feedback.schedule_s.clone();
        let mut start = vec![k_t, k_l];
        start.extend(std::iter::repeat_n(k_t, knots.len()));
        if free {
            start.push(system.thrust_n);
        }
        for (i, v) in start.iter_mut().enumerate() {
            *v = v.clamp(bounds.lo()[i], bounds.hi()[i]);
        }
        if let Some(given) = &s.feedback.search.start {
            if given.len() != bounds.dim() {
                return Err(OptimError::invalid(
                    "feedback.search.start",
                    format!("{} values", given.len()),
                    format!(
                        "must have {} values (k_t, k_l{}{})",
                        bounds.dim(),
                        if knots.is_empty() {
                            ""
                        } else {
                            ", k_t at each knot"
                        },
                        if free { ", thrust_n" } else { "" }
                    ),
                ));
            }
            start = given.clone();
        }
        Ok(Self {
            template,
            bounds,
            start,
            knots,
            fixed_thrust: (!free).then_some(f_lo),
        })
    }

    /// The law and thrust of decision vector `x`.
    pub fn law_at(&self, x: &[f64]) -> (LawSpec, f64) {
        let mut law = self.template.clone();
        if let LawSpec::TensionFeedback { options, .. } = &mut law {
            options.gains.k_t = x[0];
            options.gains.k_l = x[1];
            options.gains.schedule = self.schedule_at(x);
        }
        let n = 2 + self.knots.len();
        (law, self.fixed_thrust.unwrap_or_else(|| x[n]))
    }

    /// The knots of `x`'s schedule: k_T from x, k_L the constant x[1].
    pub fn schedule_at(&self, x: &[f64]) -> Vec<GainKnot> {
        self.knots
            .iter()
            .zip(&x[2..])
            .map(|(&time_s, &k_t)| GainKnot {
                time_s,
                k_t,
                k_l: x[1],
            })
            .collect()
    }
}
