//! `tether-sim`: the models of Aslanov & Pikalov's tethered rendezvous — length laws, the rigid
//! tether in closed form, the viscoelastic tether integrated with RK4 or Dormand–Prince, event
//! location, and the elastic feedforward law that makes the viscoelastic tether reproduce a
//! rigid reference's tension. Pure computation: no files, no solver.
//!
//! ```
//! use tether_sim::*;
//! let p = SystemParams::table1();
//! let law = LengthLaw::from_spec(&LawSpec::paper_law8(), p.initial_length_m, p.duration_s)?;
//! let run = simulate(&p, &law, &InitialState::at_rest(20.0), &SimSettings::default())?;
//! assert!(!run.summary.collided);
//! assert!(run.summary.docking.is_some());
//! # Ok::<(), SimError>(())
//! ```

pub mod chebyshev;
pub mod closed_loop;
mod driver;
pub mod error;
pub mod events;
pub mod feedback;
pub mod feedback_spec;
pub mod feedforward;
pub mod initial;
mod input;
pub mod integrate;
pub mod law;
mod loop_model;
pub mod named;
pub mod noise;
mod number;
pub mod params;
pub mod path;
pub mod registry;
pub mod result;
pub mod rigid;
pub mod sensor;
pub mod series;
pub mod settings;
pub mod simulate;
pub mod spec;
pub mod stability;
pub mod viscoelastic;
pub mod winch;

pub use error::{Result, SimError};
pub use events::{Event, EventKind};
/// The `tension_feedback` law (docs/feedback.md): its spec parts and the built law.
pub use feedback::{FeedbackLaw, Reference, HORIZON_FACTOR};
pub use feedback_spec::{
    CommandForm, FeedbackGains, FeedbackOptions, GainKnot, Sensors, WinchDrive,
};
pub use feedforward::{FeedforwardLaw, FeedforwardOptions, RateExtrema, StrainEval};
/// Which input of a call (system, law, capture state, settings) an error's field belongs to.
pub use input::Input;
pub use law::{LawEval, LawSpec, LengthLaw, SeriesLaw, SeriesSpec};
/// The number formatter of every message (errors, reasons, reports) in the workspace.
pub use noise::NoiseStream;
pub use number::number;
pub use params::{SystemParams, Tether};
pub use path::{FieldPath, Segment};
pub use registry::{Dispersible, LawParam, Param, Range, Section};
/// A feedback run's controller record and energy balance.
pub use result::{ControlRecord, ControlSample, EnergyBalance};
pub use rigid::{Rigid, TensionExtrema};
pub use simulate::{
    simulate, Docking, EndReason, InitialState, Integrator, Model, Sample, SampleKind, SimResult,
    SimSettings, StopAt, Summary,
};
/// The feedback law's frozen-time stability report.
pub use stability::{
    linearise, linearise_at, sampled_eigenvalues, stability_report, FrozenPoint, Linearisation,
    LoopGains, StabilityOptions, StabilityReport,
};
pub use viscoelastic::{TensionForm, TetherForce, Viscoelastic};
pub use winch::{WinchLimits, WinchProfile, WinchReport};
