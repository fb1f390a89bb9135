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
mod driver;
pub mod error;
pub mod events;
pub mod feedforward;
pub mod initial;
mod input;
pub mod integrate;
pub mod law;
mod number;
pub mod params;
pub mod path;
pub mod registry;
pub mod result;
pub mod rigid;
pub mod series;
pub mod settings;
pub mod simulate;
pub mod spec;
pub mod viscoelastic;
pub mod winch;

pub use error::{Result, SimError};
pub use events::{Event, EventKind};
pub use feedforward::{FeedforwardLaw, FeedforwardOptions, RateExtrema, StrainEval};
/// Which input of a call (system, law, capture state, settings) an error's field belongs to.
pub use input::Input;
pub use law::{LawEval, LawSpec, LengthLaw, SeriesLaw, SeriesSpec};
/// The number formatter of every message (errors, reasons, reports) in the workspace.
pub use number::number;
pub use params::{SystemParams, Tether};
pub use path::{FieldPath, Segment};
pub use registry::{Param, Range, Section};
pub use rigid::{Rigid, TensionExtrema};
pub use simulate::{
    simulate, Docking, EndReason, InitialState, Integrator, Model, Sample, SampleKind, SimResult,
    SimSettings, StopAt, Summary,
};
pub use viscoelastic::{TensionForm, TetherForce, Viscoelastic};
pub use winch::{WinchLimits, WinchProfile, WinchReport};
