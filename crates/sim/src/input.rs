//! Which input of a call an error's field belongs to. The calls of this crate take a system, a
//! law, a capture state and simulation settings; an error names its field relative to that
//! input and marks the input with [`Input`] (as the first segment of its path, written in one
//! place: [`Input::key`]). A caller that holds the input elsewhere re-places the error with
//! [`crate::SimError::split`].

use crate::path::{FieldPath, Segment};

/// One input of a `tether-sim` call.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// `system.…`: the two-body system ([`crate::SystemParams`]).
    System,
    /// `law.…`: the length law ([`crate::LawSpec`] and its options).
    Law,
    /// `initial_state.…`: the capture state ([`crate::InitialState`]).
    InitialState,
    /// `simulation.…`: the run's settings ([`crate::SimSettings`]).
    Simulation,
}

impl Input {
    /// Every input.
    pub const ALL: [Input; 4] = [
        Input::System,
        Input::Law,
        Input::InitialState,
        Input::Simulation,
    ];

    /// The key this input's fields are named under.
    pub const fn key(self) -> &'static str {
        match self {
            Input::System => "system",
            Input::Law => "law",
            Input::InitialState => "initial_state",
            Input::Simulation => "simulation",
        }
    }

    /// The field at `relative` (a dotted path within this input) as an error names it
    /// (`tether.stiffness_n` of [`Input::System`] → `system.tether.stiffness_n`).
    pub fn field(self, relative: &str) -> FieldPath {
        FieldPath::parse(relative).within(self)
    }

    /// The input a path names first and the rest of the path relative to it (`None` for a
    /// path that does not start with an input's key).
    pub fn split(path: &FieldPath) -> Option<(Input, FieldPath)> {
        let (Segment::Key(first), rest) = path.segments().split_first()? else {
            return None;
        };
        let input = Self::ALL.into_iter().find(|i| i.key() == first)?;
        let relative = rest.iter().fold(FieldPath::root(), |p, s| match s {
            Segment::Key(k) => p.key(k),
            Segment::Index(i) => p.index(*i),
        });
        Some((input, relative))
    }
}

impl From<Input> for FieldPath {
    fn from(input: Input) -> Self {
        FieldPath::root().key(input.key())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_splits_back_into_its_input_and_relative_path() {
        for input in Input::ALL {
            let f = input.field("a.b[2].c");
            assert_eq!(f.to_string(), format!("{}.a.b[2].c", input.key()));
            assert_eq!(
                Input::split(&f),
                Some((input, FieldPath::parse("a.b[2].c")))
            );
        }
        assert_eq!(Input::split(&FieldPath::parse("tug_mass_kg")), None);
        assert_eq!(Input::split(&FieldPath::root()), None);
    }
}
