//! The parameter registry: every field of the system or the initial state that a dispersion
//! may draw, a capture scenario may override or a request is range-checked on, declared once
//! with its config name, its path in its section, unit, physical range, getter and setter.
//!
//! Limits (`tether_api::limits`), scenario overrides, dispersion `parameters` (deserialised
//! straight into [`Dispersible`], a [`Param`] or a feedback law's [`LawParam`], so an unknown
//! name is refused when parsing) and robust `uncertainty` all go through it: adding a field is
//! one line of a table below.
//!
//! ```
//! use tether_sim::{InitialState, Param, SystemParams};
//! let (mut p, mut init) = (SystemParams::table1(), InitialState::at_rest(20.0));
//! assert_eq!(Param::from_name("stiffness_n"), Some(Param::Stiffness));
//! assert_eq!(Param::Stiffness.path(), "tether.stiffness_n");
//! Param::Stiffness.set(&mut p, &mut init, 5000.0);
//! assert_eq!(Param::Stiffness.get(&p, &init), 5000.0);
//! assert!(!Param::DebrisMass.range().contains(1e-9));
//! ```

use crate::feedback_spec::{FeedbackOptions, MIN_WINCH_TIME_CONSTANT_S};
use crate::initial::InitialState;
use crate::params::SystemParams;
use crate::spec::LawSpec;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which section of a config holds a [`Param`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Section {
    /// `system` ([`SystemParams`]).
    System,
    /// `initial_state` ([`InitialState`]).
    InitialState,
}

/// The physically meaningful range of a parameter: outside it the models' numbers overflow or
/// a run takes unbounded time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Least value.
    pub least: f64,
    /// Largest value.
    pub largest: f64,
    /// Why, in words (`from a gram to ten thousand tonnes`).
    pub why: &'static str,
}

impl Range {
    /// Whether `v` is in [least, largest] (false for NaN).
    pub fn contains(&self, v: f64) -> bool {
        (self.least..=self.largest).contains(&v)
    }

    /// The requirement in words, without the value: `must be in [0.001, 10000000] (why)`.
    pub fn requirement(&self) -> String {
        format!(
            "must be in [{}, {}] ({})",
            self.least, self.largest, self.why
        )
    }
}

/// Declares the registry: the enum, its table and its accessors, from one row per field.
macro_rules! registry {
    ($(
        $(#[$doc:meta])*
        $var:ident: $name:literal, $section:ident . $($field:ident).+, $unit:literal,
        [$lo:expr, $hi:expr], $why:literal;
    )*) => {
        /// A dispersible or overridable parameter of the system or the initial state. JSON: its
        /// config name (`"debris_mass_kg"`, `"stiffness_n"`, …).
        #[non_exhaustive]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Param {
            $( $(#[$doc])* $var, )*
        }

        impl Param {
            /// Every parameter: the system's, then the initial state's.
            pub const ALL: &'static [Param] = &[$(Param::$var),*];

            /// The config name: the key of a dispersion's `parameters` and of a scenario's
            /// override (`stiffness_n`).
            pub fn name(self) -> &'static str {
                match self { $(Self::$var => $name,)* }
            }

            /// The path inside its section (`tether.stiffness_n`, `tug_position_m`).
            pub fn path(self) -> &'static str {
                match self { $(Self::$var => registry!(@path $($field).+),)* }
            }

            /// The section that holds it.
            pub fn section(self) -> Section {
                match self { $(Self::$var => registry!(@section $section),)* }
            }

            /// Its unit (`kg`, `N·s`, `m/s`).
            pub fn unit(self) -> &'static str {
                match self { $(Self::$var => $unit,)* }
            }

            /// Its physical range.
            pub fn range(self) -> Range {
                match self {
                    $(Self::$var => Range { least: $lo, largest: $hi, why: $why },)*
                }
            }

            /// Its value in a system and an initial state.
            pub fn get(self, system: &SystemParams, initial: &InitialState) -> f64 {
                match self {
                    $(Self::$var => registry!(@at $section system initial).$($field).+,)*
                }
            }

            /// Sets it in a system or an initial state.
            pub fn set(self, system: &mut SystemParams, initial: &mut InitialState, v: f64) {
                match self {
                    $(Self::$var => registry!(@at $section system initial).$($field).+ = v,)*
                }
            }
        }
    };
    (@path $first:ident) => { stringify!($first) };
    (@path $first:ident . $second:ident) => { concat!(stringify!($first), ".", stringify!($second)) };
    (@section system) => { Section::System };
    (@section initial) => { Section::InitialState };
    (@at system $s:ident $i:ident) => { $s };
    (@at initial $s:ident $i:ident) => { $i };
}

registry! {
    /// m1 (kg).
    TugMass: "tug_mass_kg", system.tug_mass_kg, "kg",
        [1e-3, 1e7], "from a gram to ten thousand tonnes";
    /// m2 (kg).
    DebrisMass: "debris_mass_kg", system.debris_mass_kg, "kg",
        [1e-3, 1e7], "from a gram to ten thousand tonnes";
    /// F (N), either sign.
    Thrust: "thrust_n", system.thrust_n, "N",
        [-1e7, 1e7], "|F| up to ten meganewtons";
    /// L0 (m).
    InitialLength: "initial_length_m", system.initial_length_m, "m",
        [1e-3, 1e6], "from a millimetre to a thousand kilometres";
    /// t_k (s).
    Duration: "duration_s", system.duration_s, "s",
        [1e-3, 1e6], "up to about eleven days";
    /// EA (N).
    Stiffness: "stiffness_n", system.tether.stiffness_n, "N",
        [0.0, 1e10], "EA up to 1e10 N (a steel cable of 0.05 m²)";
    /// C (N·s).
    Damping: "damping_ns", system.tether.damping_ns, "N·s",
        [0.0, 1e10], "C up to 1e10 N·s";
    /// x1(0) (m), above every debris position.
    TugPosition: "tug_position_m", initial.tug_position_m, "m",
        [-1e6, 1e6], "within a thousand kilometres of the origin, the longest tether";
    /// x2(0) (m), below every tug position.
    DebrisPosition: "debris_position_m", initial.debris_position_m, "m",
        [-1e6, 1e6], "within a thousand kilometres of the origin, the longest tether";
    /// ẋ1(0) (m/s).
    TugVelocity: "tug_velocity_mps", initial.tug_velocity_mps, "m/s",
        [-1e4, 1e4], "|v| up to 10 km/s, above any relative speed of a capture in orbit";
    /// ẋ2(0) (m/s).
    DebrisVelocity: "debris_velocity_mps", initial.debris_velocity_mps, "m/s",
        [-1e4, 1e4], "|v| up to 10 km/s, above any relative speed of a capture in orbit";
}

impl Param {
    /// The parameter of a config name, if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|p| p.name() == name)
    }

    /// The parameters of `section`, in order.
    pub fn of(section: Section) -> impl Iterator<Item = Param> {
        Self::ALL
            .iter()
            .copied()
            .filter(move |p| p.section() == section)
    }

    /// The message refusing an unknown name, with the list of names.
    pub fn unknown(name: &str) -> String {
        format!(
            "unknown parameter `{name}`: not a parameter that can be dispersed; allowed: {}",
            Self::allowed()
        )
    }

    /// Every config name, comma separated (for messages).
    pub fn allowed() -> String {
        Self::ALL
            .iter()
            .map(|p| p.name())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Param {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Param {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> Result<Self, D::Error> {
        struct Visit;
        impl serde::de::Visitor<'_> for Visit {
            type Value = Param;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a parameter name ({})", Param::allowed())
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Param, E> {
                Param::from_name(v).ok_or_else(|| E::custom(Param::unknown(v)))
            }
        }
        de.deserialize_str(Visit)
    }
}

impl schemars::JsonSchema for Param {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Param".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let names: Vec<&str> = Param::ALL.iter().map(|p| p.name()).collect();
        schemars::json_schema!({ "type": "string", "enum": names })
    }
}

/// Declares the registry of a feedback law's dispersible fields ([`LawParam`]): one row per
/// field, as [`Param`]'s table, with its path inside the law's [`FeedbackOptions`].
macro_rules! law_registry {
    ($(
        $(#[$doc:meta])*
        $var:ident: $name:literal, $($field:ident).+, $unit:literal, [$lo:expr, $hi:expr], $why:literal;
    )*) => {
        /// A dispersible field of a `tension_feedback` law (its winch, sensors and gains).
        /// JSON: its config name (`"winch_max_speed_mps"`, `"tension_noise_n"`, …).
        #[non_exhaustive]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum LawParam {
            $( $(#[$doc])* $var, )*
        }

        impl LawParam {
            /// Every law parameter.
            pub const ALL: &'static [LawParam] = &[$(LawParam::$var),*];

            /// The config name.
            pub fn name(self) -> &'static str {
                match self { $(Self::$var => $name,)* }
            }

            /// The path inside the law (`winch.max_speed_mps`).
            pub fn path(self) -> &'static str {
                match self { $(Self::$var => law_registry!(@path $($field).+),)* }
            }

            /// Its unit.
            pub fn unit(self) -> &'static str {
                match self { $(Self::$var => $unit,)* }
            }

            /// Its physical range.
            pub fn range(self) -> Range {
                match self {
                    $(Self::$var => Range { least: $lo, largest: $hi, why: $why },)*
                }
            }

            /// Its value in a feedback law's options.
            pub fn get(self, law: &FeedbackOptions) -> f64 {
                match self { $(Self::$var => law.$($field).+,)* }
            }

            /// Sets it in a feedback law's options.
            pub fn set(self, law: &mut FeedbackOptions, v: f64) {
                match self { $(Self::$var => law.$($field).+ = v,)* }
            }
        }
    };
    (@path $first:ident . $second:ident) => { concat!(stringify!($first), ".", stringify!($second)) };
}

law_registry! {
    /// v_max of the winch (m/s).
    WinchMaxSpeed: "winch_max_speed_mps", winch.max_speed_mps, "m/s",
        [1e-6, 1e3], "up to a kilometre a second";
    /// a_max of the winch (m/s²).
    WinchMaxAccel: "winch_max_accel_mps2", winch.max_accel_mps2, "m/s²",
        [1e-6, 1e4], "up to a thousand g";
    /// τ of the winch's lag (s).
    WinchTimeConstant: "winch_time_constant_s", winch.time_constant_s, "s",
        [MIN_WINCH_TIME_CONSTANT_S, 1e3], "from MIN_WINCH_TIME_CONSTANT_S to a thousand seconds";
    /// The tension sensor's relative bias.
    TensionBias: "tension_bias", sensors.tension_bias, "",
        [-0.99, 0.99], "the measured tension keeps its sign";
    /// σ_T of the tension sensor (N).
    TensionNoise: "tension_noise_n", sensors.tension_noise_n, "N",
        [0.0, 1e6], "up to a meganewton";
    /// k_T (m/s per N).
    TensionGain: "k_t", gains.k_t, "m/s per N",
        [0.0, 1e3], "k_T >= 0";
    /// k_L (1/s).
    LengthGain: "k_l", gains.k_l, "1/s",
        [0.0, 1e3], "k_L >= 0";
}

impl LawParam {
    /// The law parameter of a config name, if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|p| p.name() == name)
    }

    /// Its value in `spec`, if `spec` is a `tension_feedback` law.
    pub fn get_in(self, spec: &LawSpec) -> Option<f64> {
        spec.feedback_options().map(|o| self.get(o))
    }

    /// Sets it in `spec`; false (and `spec` unchanged) if `spec` is not a feedback law.
    pub fn set_in(self, spec: &mut LawSpec, v: f64) -> bool {
        match spec {
            LawSpec::TensionFeedback { options, .. } => {
                self.set(options, v);
                true
            }
            _ => false,
        }
    }
}

impl fmt::Display for LawParam {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A field a dispersion may draw: one of the system or the capture state ([`Param`]), or one
/// of a `tension_feedback` law ([`LawParam`]). JSON: its config name; the names of the two
/// tables are distinct (a test checks it), so a name is one field.
///
/// ```
/// use tether_sim::{Dispersible, LawParam, Param};
/// assert_eq!(Dispersible::from_name("stiffness_n"), Some(Dispersible::System(Param::Stiffness)));
/// assert_eq!(Dispersible::from_name("tension_bias"), Some(LawParam::TensionBias.into()));
/// assert_eq!(Dispersible::from(LawParam::TensionBias).path(), "law.sensors.tension_bias");
/// ```
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dispersible {
    /// A field of `system` or `initial_state`.
    System(Param),
    /// A field of the `tension_feedback` law.
    Law(LawParam),
}

impl Dispersible {
    /// Every dispersible field: the system's and the capture state's, then the law's.
    pub fn all() -> impl Iterator<Item = Dispersible> {
        Param::ALL
            .iter()
            .map(|&p| Self::System(p))
            .chain(LawParam::ALL.iter().map(|&p| Self::Law(p)))
    }

    /// The field of a config name, if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::all().find(|p| p.name() == name)
    }

    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            Self::System(p) => p.name(),
            Self::Law(p) => p.name(),
        }
    }

    /// The config path: `system.tether.stiffness_n`, `initial_state.tug_position_m`,
    /// `law.winch.max_speed_mps`.
    pub fn path(self) -> String {
        match self {
            Self::System(p) => match p.section() {
                Section::System => format!("system.{}", p.path()),
                Section::InitialState => format!("initial_state.{}", p.path()),
            },
            Self::Law(p) => format!("law.{}", p.path()),
        }
    }

    /// Its unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::System(p) => p.unit(),
            Self::Law(p) => p.unit(),
        }
    }

    /// Its physical range.
    pub fn range(self) -> Range {
        match self {
            Self::System(p) => p.range(),
            Self::Law(p) => p.range(),
        }
    }

    /// The system field, if it is one.
    pub fn system(self) -> Option<Param> {
        match self {
            Self::System(p) => Some(p),
            Self::Law(_) => None,
        }
    }

    /// The law field, if it is one.
    pub fn law(self) -> Option<LawParam> {
        match self {
            Self::System(_) => None,
            Self::Law(p) => Some(p),
        }
    }

    /// Its nominal value: in the system or capture state, or in `law` (`None` when `law` is
    /// not a feedback law).
    pub fn get(self, system: &SystemParams, initial: &InitialState, law: &LawSpec) -> Option<f64> {
        match self {
            Self::System(p) => Some(p.get(system, initial)),
            Self::Law(p) => p.get_in(law),
        }
    }

    /// The message refusing an unknown name, with the list of names.
    pub fn unknown(name: &str) -> String {
        format!(
            "unknown parameter `{name}`: not a parameter that can be dispersed; allowed: {}",
            Self::allowed()
        )
    }

    /// Every config name, comma separated (for messages).
    pub fn allowed() -> String {
        Self::all().map(|p| p.name()).collect::<Vec<_>>().join(", ")
    }
}

impl From<Param> for Dispersible {
    fn from(p: Param) -> Self {
        Self::System(p)
    }
}

impl From<LawParam> for Dispersible {
    fn from(p: LawParam) -> Self {
        Self::Law(p)
    }
}

impl PartialEq<Param> for Dispersible {
    fn eq(&self, other: &Param) -> bool {
        *self == Self::System(*other)
    }
}

impl fmt::Display for Dispersible {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Dispersible {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Dispersible {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> Result<Self, D::Error> {
        struct Visit;
        impl serde::de::Visitor<'_> for Visit {
            type Value = Dispersible;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a parameter name ({})", Dispersible::allowed())
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Dispersible, E> {
                Dispersible::from_name(v).ok_or_else(|| E::custom(Dispersible::unknown(v)))
            }
        }
        de.deserialize_str(Visit)
    }
}

impl schemars::JsonSchema for Dispersible {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "DispersibleParam".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let names: Vec<&str> = Dispersible::all().map(|p| p.name()).collect();
        schemars::json_schema!({ "type": "string", "enum": names })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod law_tests {
    use super::*;
    use crate::feedback_spec::{CommandForm, FeedbackGains, Sensors, WinchDrive};

    /// Each row's path is where serde writes the field: a value set through the registry is
    /// read back at that path of the law's JSON, and through `get`.
    #[test]
    fn law_param_paths_are_the_json_paths() {
        let mut o = FeedbackOptions {
            gains: FeedbackGains {
                k_t: 0.0,
                k_l: 0.0,
                schedule: Vec::new(),
            },
            winch: WinchDrive {
                max_speed_mps: 1.0,
                max_accel_mps2: 1.0,
                time_constant_s: 1.0,
            },
            sensors: Sensors {
                sample_rate_hz: 10.0,
                delay_samples: 0,
                tension_bias: 0.0,
                tension_noise_n: 0.0,
                range_noise_m: None,
            },
            seed: 0,
            command: CommandForm::Plain,
        };
        for (i, p) in LawParam::ALL.iter().enumerate() {
            let v = 0.125 * (i + 1) as f64;
            p.set(&mut o, v);
            let json = serde_json::to_value(&o).unwrap();
            let at = p.path().split('.').fold(&json, |j, k| &j[k]);
            assert_eq!(at.as_f64(), Some(v), "{p}");
            assert_eq!(p.get(&o), v);
            assert!(p.range().contains(v) || p.range().largest < v, "{p}");
            assert_eq!(LawParam::from_name(p.name()), Some(*p));
        }
        let mut spec = LawSpec::tension_feedback(LawSpec::paper_law8(), o);
        assert!(LawParam::TensionNoise.set_in(&mut spec, 3.0));
        assert_eq!(LawParam::TensionNoise.get_in(&spec), Some(3.0));
        let mut open = LawSpec::paper_law8();
        assert!(!LawParam::TensionNoise.set_in(&mut open, 3.0));
        assert_eq!(LawParam::TensionNoise.get_in(&open), None);
    }

    /// A config name is one field: no law field shares a name with a system field, and each
    /// name reads back as its field.
    #[test]
    fn dispersible_names_are_distinct() {
        let all: Vec<Dispersible> = Dispersible::all().collect();
        assert_eq!(all.len(), Param::ALL.len() + LawParam::ALL.len());
        for p in &all {
            assert_eq!(Dispersible::from_name(p.name()), Some(*p), "{p}");
            assert_eq!(
                all.iter().filter(|q| q.name() == p.name()).count(),
                1,
                "{p}"
            );
        }
        assert_eq!(
            Dispersible::from(Param::TugPosition).path(),
            "initial_state.tug_position_m"
        );
        assert_eq!(
            Dispersible::from(Param::Stiffness).path(),
            "system.tether.stiffness_n"
        );
        let law = LawSpec::paper_law8();
        let (sys, init) = (SystemParams::table1(), InitialState::at_rest(20.0));
        assert_eq!(
            Dispersible::from(LawParam::TensionGain).get(&sys, &init, &law),
            None
        );
        assert_eq!(
            Dispersible::from(Param::Thrust).get(&sys, &init, &law),
            Some(sys.thrust_n)
        );
    }
}
