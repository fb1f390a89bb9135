//! The failure modes a dispersion reports, shared by the settings (which modes a rare-event
//! run estimates), the records and the summary.

use serde::{Deserialize, Serialize};

/// A failure mode of a sample, or `any` (at least one) in a summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// A collision before docking.
    Collision,
    /// No docking within the manoeuvre.
    NoDocking,
    /// Docked faster than `max_docking_speed_mps`.
    DockingSpeed,
    /// Peak tension over `max_peak_tension_n`.
    PeakTension,
    /// The sample could not be simulated.
    Error,
    /// Any of the above.
    Any,
}

impl Mode {
    /// The modes of a summary, in its order (`any` last).
    pub const ALL: [Mode; 6] = [
        Mode::Collision,
        Mode::NoDocking,
        Mode::DockingSpeed,
        Mode::PeakTension,
        Mode::Error,
        Mode::Any,
    ];

    /// The mode's key, as the JSON writes it (`collision`, `no_docking`, …).
    pub fn key(self) -> &'static str {
        match self {
            Mode::Collision => "collision",
            Mode::NoDocking => "no_docking",
            Mode::DockingSpeed => "docking_speed",
            Mode::PeakTension => "peak_tension",
            Mode::Error => "error",
            Mode::Any => "any",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_the_json_names() {
        for m in Mode::ALL {
            assert_eq!(
                serde_json::to_value(m)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from)),
                Some(m.key().to_string())
            );
        }
    }
}
