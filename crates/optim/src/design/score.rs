//! Scoring a simulated candidate: its requirement slacks, peak and mean peak, and the order
//! that decides which of two candidates is better.

use crate::scenario::{ElasticSettings, ScenarioOutcome};

use super::tuning::*;

/// A simulated candidate and its scores.
#[derive(Debug, Clone)]
pub(crate) struct Scored {
    pub(crate) outs: Vec<ScenarioOutcome>,
    pub(crate) pass: bool,
    pub(crate) max_peak: f64,
    pub(crate) mean_peak: f64,
    pub(crate) j: f64,
    pub(crate) viol: f64,
}

/// Per scenario × form metrics the LP linearises.
#[derive(Debug, Clone, Copy)]
pub(super) struct Metrics {
    pub(super) peak: f64,
    pub(super) stretch: f64,
    /// Docking speed, NaN when not docked.
    pub(super) speed: f64,
    /// Slack time after the settling time beyond its allowance (0 without one).
    pub(super) slack: f64,
    /// How far the least tension after the settling time falls below `min_tension_n` (N; 0
    /// without one or when met).
    pub(super) short: f64,
}

pub(super) fn metrics(o: &ScenarioOutcome, s: &ElasticSettings) -> Metrics {
    Metrics {
        peak: o.peak_tension_n,
        stretch: o.min_stretch,
        speed: o.docking_speed_mps.unwrap_or(f64::NAN),
        slack: s
            .settle_time_s
            .map_or(0.0, |t0| {
                let end = o.docking_time_s.unwrap_or(o.end_time_s);
                o.slack_intervals
                    .iter()
                    .map(|[a, b]| (b.min(end) - a.max(t0)).max(0.0))
                    .sum::<f64>()
                    - s.max_slack_time_s.unwrap_or(0.0)
            })
            .max(0.0),
        short: match (s.min_tension_n, o.settled_min_tension_n) {
            (Some(lim), Some(t)) => (lim - t).max(0.0),
            _ => 0.0,
        },
    }
}

pub(crate) fn score(outs: Vec<ScenarioOutcome>, s: &ElasticSettings, tk: f64) -> Scored {
    let n = outs.len().max(1) as f64;
    let max_peak = outs
        .iter()
        .map(|o| o.peak_tension_n)
        .fold(f64::NEG_INFINITY, f64::max);
    let mean_peak = outs.iter().map(|o| o.peak_tension_n).sum::<f64>() / n;
    let mut viol = 0.0;
    for o in &outs {
        let m = metrics(o, s);
        viol += (0.01 - m.stretch).max(0.0);
        viol += f64::from(u8::from(o.collisions > 0));
        if !o.docked {
            viol += 1.0;
        } else if let Some(v) = s.max_docking_speed_mps {
            viol += ((m.speed - v) / v).max(0.0);
        }
        if let Some(p) = s.max_peak_tension_n {
            viol += ((m.peak - p) / p).max(0.0);
        }
        viol += m.slack / tk;
        if let Some(lim) = s.min_tension_n {
            viol += m.short / lim;
        }
        if let (Some(w), Some(t)) = (s.docking_window_s, o.docking_time_s) {
            viol += (((t - tk).abs() - w) / tk).max(0.0);
        }
        // Any other broken requirement (the reel limits are built into the law, so this is
        // not expected) counts fully.
        viol += o
            .violations
            .iter()
            .filter(|v| {
                matches!(
                    v.requirement,
                    crate::scenario::Requirement::ReelSpeed
                        | crate::scenario::Requirement::ReelAccel
                )
            })
            .count() as f64;
    }
    let pass = outs.iter().all(|o| o.ok);
    Scored {
        pass,
        max_peak,
        mean_peak,
        j: max_peak + MEAN_PEAK_WEIGHT * mean_peak,
        viol: if pass { 0.0 } else { viol.max(1e-12) },
        outs,
    }
}

/// Is `a` better than `b` (passing first, then the objective; else the violation)?
pub(super) fn better(a: &Scored, b: &Scored) -> bool {
    match (a.pass, b.pass) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.j < b.j,
        (false, false) => a.viol < b.viol,
    }
}
