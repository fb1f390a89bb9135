//! The sensors of a feedback law: sampled at the controller's instants, tension with bias
//! and noise (draw 2k of the law's stream at sample k), the free length exactly, the range
//! with noise (draw 2k + 1), and a delay of whole samples.

use crate::feedback_spec::Sensors;
use crate::noise::NoiseStream;
use std::collections::VecDeque;

/// What the sensors read at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// When it was taken (s).
    pub time_s: f64,
    /// T_m = T (1 + bias) + σ_T n (N).
    pub tension_n: f64,
    /// The free length L (m), exact.
    pub length_m: f64,
    /// x1 − x2 + σ_d n' (m), when the range sensor is fitted.
    pub range_m: Option<f64>,
}

/// The sensors in a run: the noise stream and the measurements in flight.
#[derive(Debug, Clone)]
pub struct SensorBank {
    spec: Sensors,
    noise: NoiseStream,
    in_flight: VecDeque<Measurement>,
}

impl SensorBank {
    /// Sensors `spec` drawing from `noise`.
    pub fn new(spec: Sensors, noise: NoiseStream) -> Self {
        Self {
            spec,
            noise,
            in_flight: VecDeque::with_capacity(spec.delay_samples as usize + 1),
        }
    }

    /// Sample `k` at time `t` of the true tension, length and range.
    pub fn read(&self, k: u64, t: f64, tension_n: f64, length_m: f64, range_m: f64) -> Measurement {
        let s = &self.spec;
        Measurement {
            time_s: t,
            tension_n: tension_n * (1.0 + s.tension_bias)
                + s.tension_noise_n * self.noise.normal(2 * k),
            length_m,
            range_m: s
                .range_noise_m
                .map(|sd| range_m + sd * self.noise.normal(2 * k + 1)),
        }
    }

    /// Takes in measurement `m` and returns the one the controller sees now: the measurement
    /// of `delay_samples` samples ago (`None` before the first has arrived).
    pub fn delayed(&mut self, m: Measurement) -> Option<Measurement> {
        self.in_flight.push_back(m);
        if self.in_flight.len() > self.spec.delay_samples as usize {
            self.in_flight.pop_front()
        } else {
            None
        }
    }
}
