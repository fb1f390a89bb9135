//! How a `tension_feedback` law is written down beside its `reference`: the gains (optionally
//! scheduled), the winch that follows the rate command, and the sensors
//! ([`FeedbackOptions`]). Plain data with validation (paths relative to the law, e.g.
//! `gains.k_t`); the law built from them is [`crate::feedback::FeedbackLaw`], the model in
//! docs/feedback.md.

use crate::error::{finite, non_negative, positive, Result, SimError};
use crate::path::FieldPath;
use serde::{Deserialize, Serialize};

/// Smallest winch time constant τ (s) accepted: the lag's rate 1/τ sets the integrator's step,
/// and below 0.1 ms a manoeuvre of a minute takes millions of steps (docs/limits.md).
pub const MIN_WINCH_TIME_CONSTANT_S: f64 = 1e-4;
/// Least sensor sample rate (Hz): one sample in a thousand seconds.
pub const MIN_SAMPLE_RATE_HZ: f64 = 1e-3;
/// Largest sensor sample rate (Hz): each sample instant is a step boundary.
pub const MAX_SAMPLE_RATE_HZ: f64 = 1e4;
/// Most samples of sensor delay.
pub const MAX_DELAY_SAMPLES: u32 = 10_000;
/// Most knots of a gain schedule.
pub const MAX_GAIN_KNOTS: usize = 64;

/// Everything of a `tension_feedback` law but its reference: the keys of
/// `{"family": "tension_feedback", "reference": {…}, …}` beside `reference`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FeedbackOptions {
    /// The feedback gains.
    pub gains: FeedbackGains,
    /// The winch that follows the rate command.
    pub winch: WinchDrive,
    /// The sensors.
    pub sensors: Sensors,
    /// Seed of the tension noise stream (default 0): draw k is a function of (seed, k) alone.
    #[serde(default)]
    pub seed: u64,
    /// How the command is formed from the reference (default `plain`, the family's formula;
    /// left out of the JSON when it is the default).
    #[serde(default, skip_serializing_if = "CommandForm::is_plain")]
    pub command: CommandForm,
}

/// How a `tension_feedback` law forms its rate command u from the reference (docs/feedback.md,
/// "The command"). The feedback part is sampled and held in both; the reference's rate is
/// known in advance and evaluated continuously.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum CommandForm {
    /// The family's formula: u = L̇_ref(t) + k_T (T_m,k − T_ref(t_k)) + k_L (L_ref(t_k) − L_k),
    /// the references taken at the command's sample instant t_k. A lagged winch then trails
    /// L_ref by about τ·L̇_ref.
    #[default]
    Plain,
    /// The winch's lag compensated: u = L̇_ref(t) + τ L̈_ref(t) + k_T (T_m − T_ref) + k_L
    /// (L_ref − L_m), the references taken at the instant the delayed measurement was made, so
    /// that with no feedback an unsaturated winch follows L_ref exactly for any τ.
    LagCompensated,
}

impl CommandForm {
    /// Whether this is the default form (serde's `skip_serializing_if`).
    pub fn is_plain(&self) -> bool {
        *self == Self::Plain
    }
}

/// The gains of u = L̇_ref + k_T (T_m − T_ref) + k_L (L_ref − L_m) (docs/feedback.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FeedbackGains {
    /// Tension gain k_T (m/s per N), >= 0: pay out when the tether pulls harder than the
    /// reference tension.
    pub k_t: f64,
    /// Length gain k_L (1/s), >= 0: return to the reference length.
    pub k_l: f64,
    /// Optional schedule: knots (time, k_T, k_L) after t = 0, times increasing; the gains are
    /// piecewise linear from (0, k_t, k_l) through the knots and held after the last. Default
    /// empty (constant gains).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub schedule: Vec<GainKnot>,
}

/// One knot of a gain schedule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GainKnot {
    /// Time of the knot (s), > 0.
    pub time_s: f64,
    /// k_T there (m/s per N), >= 0.
    pub k_t: f64,
    /// k_L there (1/s), >= 0.
    pub k_l: f64,
}

/// The winch: payout rate w = L̇ follows the rate command u through a first-order lag,
/// ẇ = clamp((clamp(u, −v_max, v_max) − w)/τ, −a_max, a_max).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WinchDrive {
    /// Largest rate command |u| (m/s), > 0.
    pub max_speed_mps: f64,
    /// Largest |ẇ| (m/s²), > 0.
    pub max_accel_mps2: f64,
    /// Time constant τ of the lag (s), >= 1e-4 ([`MIN_WINCH_TIME_CONSTANT_S`]).
    pub time_constant_s: f64,
}

/// The sensors, sampled at `sample_rate_hz` with zero-order hold and `delay_samples` whole
/// samples of delay: tension T_m = T (1 + bias) + σ_T n (n standard normal, a fresh draw each
/// sample), the free length exactly (an encoder), and optionally the range x1 − x2 with noise
/// σ_d (recorded; the law does not use it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// Sample rate f_s (Hz), in [1e-3, 1e4]; the controller runs at the same instants.
    pub sample_rate_hz: f64,
    /// Delay d in whole samples (default 0, at most 10,000): the command at sample k uses the
    /// measurements of sample k − d.
    #[serde(default)]
    pub delay_samples: u32,
    /// Relative bias of the tension sensor (default 0), in (−1, 1).
    #[serde(default)]
    pub tension_bias: f64,
    /// Standard deviation σ_T of the tension noise (N, default 0), >= 0.
    #[serde(default)]
    pub tension_noise_n: f64,
    /// Standard deviation σ_d of the range noise (m); default `null` (no range sensor).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_noise_m: Option<f64>,
}

impl FeedbackGains {
    /// The gains (k_T, k_L) at time `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let mut prev = (0.0, self.k_t, self.k_l);
        for k in &self.schedule {
            if t < k.time_s {
                let s = ((t - prev.0) / (k.time_s - prev.0)).clamp(0.0, 1.0);
                return (prev.1 + s * (k.k_t - prev.1), prev.2 + s * (k.k_l - prev.2));
            }
            prev = (k.time_s, k.k_t, k.k_l);
        }
        (prev.1, prev.2)
    }

    fn validate(&self) -> Result<()> {
        non_negative("k_t", self.k_t)?;
        non_negative("k_l", self.k_l)?;
        if self.schedule.len() > MAX_GAIN_KNOTS {
            return Err(SimError::InvalidLength {
                field: "schedule".into(),
                requirement: "must have at most 64 knots (MAX_GAIN_KNOTS)",
                len: self.schedule.len(),
            });
        }
        let mut last = 0.0;
        for (i, k) in self.schedule.iter().enumerate() {
            let at = |e: SimError| e.within(FieldPath::from("schedule").index(i));
            positive("time_s", k.time_s).map_err(at)?;
            if k.time_s <= last {
                return Err(at(SimError::invalid(
                    "time_s",
                    k.time_s,
                    "must be later than the knot before it",
                )));
            }
            last = k.time_s;
            non_negative("k_t", k.k_t).map_err(at)?;
            non_negative("k_l", k.k_l).map_err(at)?;
        }
        Ok(())
    }
}

impl WinchDrive {
    fn validate(&self) -> Result<()> {
        positive("max_speed_mps", self.max_speed_mps)?;
        positive("max_accel_mps2", self.max_accel_mps2)?;
        positive("time_constant_s", self.time_constant_s)?;
        if self.time_constant_s < MIN_WINCH_TIME_CONSTANT_S {
            return Err(SimError::invalid(
                "time_constant_s",
                self.time_constant_s,
                "must be >= 1e-4 s (MIN_WINCH_TIME_CONSTANT_S)",
            ));
        }
        Ok(())
    }

    /// `rate` within the speed limit: the fastest the winch pays out or reels in toward it.
    #[inline]
    pub fn limit_speed(&self, rate: f64) -> f64 {
        rate.clamp(-self.max_speed_mps, self.max_speed_mps)
    }

    /// ẇ for rate command `u` at payout rate `w`: the lag toward the speed-limited command,
    /// limited in acceleration.
    #[inline]
    pub fn accel(&self, u: f64, w: f64) -> f64 {
        ((self.limit_speed(u) - w) / self.time_constant_s)
            .clamp(-self.max_accel_mps2, self.max_accel_mps2)
    }
}

impl Sensors {
    fn validate(&self) -> Result<()> {
        positive("sample_rate_hz", self.sample_rate_hz)?;
        if !(MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&self.sample_rate_hz) {
            return Err(SimError::invalid(
                "sample_rate_hz",
                self.sample_rate_hz,
                "must be in [1e-3, 1e4] Hz (MIN_SAMPLE_RATE_HZ, MAX_SAMPLE_RATE_HZ)",
            ));
        }
        if self.delay_samples > MAX_DELAY_SAMPLES {
            return Err(SimError::invalid(
                "delay_samples",
                f64::from(self.delay_samples),
                "must be <= 10000 (MAX_DELAY_SAMPLES)",
            ));
        }
        finite("tension_bias", self.tension_bias)?;
        if self.tension_bias.abs() >= 1.0 {
            return Err(SimError::invalid(
                "tension_bias",
                self.tension_bias,
                "must be in (-1, 1)",
            ));
        }
        non_negative("tension_noise_n", self.tension_noise_n)?;
        if let Some(s) = self.range_noise_m {
            non_negative("range_noise_m", s)?;
        }
        Ok(())
    }

    /// The sample period 1/f_s (s).
    pub fn period_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }
}

impl FeedbackOptions {
    /// Checks every field, naming the first bad one relative to the law (`gains.k_t`,
    /// `winch.time_constant_s`, `sensors.sample_rate_hz`, `gains.schedule[1].time_s`).
    pub fn validate(&self) -> Result<()> {
        self.gains.validate().map_err(|e| e.within("gains"))?;
        self.winch.validate().map_err(|e| e.within("winch"))?;
        self.sensors.validate().map_err(|e| e.within("sensors"))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn gains() -> FeedbackGains {
        FeedbackGains {
            k_t: 0.002,
            k_l: 0.2,
            schedule: vec![
                GainKnot {
                    time_s: 10.0,
                    k_t: 0.004,
                    k_l: 0.0,
                },
                GainKnot {
                    time_s: 20.0,
                    k_t: 0.0,
                    k_l: 0.4,
                },
            ],
        }
    }

    #[test]
    fn schedule_is_piecewise_linear_and_held() {
        let g = gains();
        assert_eq!(g.at(0.0), (0.002, 0.2));
        let (kt, kl) = g.at(5.0);
        assert!((kt - 0.003).abs() < 1e-15 && (kl - 0.1).abs() < 1e-15);
        let (kt, kl) = g.at(15.0);
        assert!((kt - 0.002).abs() < 1e-15 && (kl - 0.2).abs() < 1e-15);
        assert_eq!(g.at(40.0), (0.0, 0.4));
    }

    #[test]
    fn bad_knots_are_named_by_path() {
        let mut g = gains();
        g.schedule[1].time_s = 5.0;
        let e = g.validate().unwrap_err().within("gains");
        assert_eq!(e.field().unwrap().to_string(), "gains.schedule[1].time_s");
    }

    #[test]
    fn winch_limits_bound_the_acceleration_and_the_target() {
        let w = WinchDrive {
            max_speed_mps: 1.0,
            max_accel_mps2: 0.5,
            time_constant_s: 0.2,
        };
        // Far from the target the acceleration limit holds; near it, the lag (u − w)/τ.
        assert_eq!(w.accel(5.0, 0.0), 0.5);
        assert_eq!(w.accel(-5.0, 0.0), -0.5);
        assert!((w.accel(0.05, 0.0) - 0.25).abs() < 1e-15);
        // The speed limit: a command of 5 m/s is a target of 1 m/s, reached with zero ẇ.
        assert_eq!(w.accel(5.0, 1.0), 0.0);
    }
}
