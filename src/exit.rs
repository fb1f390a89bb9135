//! Exit codes and the error type that carries one: 0 success, 1 a run or check that failed,
//! 2 invalid input, 3 an infeasible optimisation.

use std::fmt;

/// Invalid input: a malformed file, a missing or unknown key, a value out of range.
pub const INVALID_INPUT: u8 = 2;
/// A run that could not complete, or a law that failed verification.
pub const FAILED: u8 = 1;
/// An optimisation with no feasible law.
pub const INFEASIBLE: u8 = 3;

/// An error that ends the program with a given exit code.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Exit {
    /// The process exit code.
    pub code: u8,
    /// The message printed on stderr.
    pub message: String,
}

impl Exit {
    /// Invalid input (exit 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            code: INVALID_INPUT,
            message: message.into(),
        }
    }

    /// A failed run (exit 1).
    pub fn failed(message: impl Into<String>) -> Self {
        Self {
            code: FAILED,
            message: message.into(),
        }
    }
}

impl fmt::Display for Exit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Exit {}

/// Invalid input from any displayable library error (its message names the field).
pub fn invalid(e: impl fmt::Display) -> Exit {
    Exit::input(e.to_string())
}
