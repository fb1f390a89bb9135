//! Exit codes and the error type that carries one: 0 success, 1 a run or check that failed,
//! 2 invalid input, 3 an infeasible optimisation; and messages on stderr that never panic.

use std::fmt;
use std::io::Write;

use tether_api::Status;

/// Invalid input: a malformed file, a missing or unknown key, a value out of range.
pub const INVALID_INPUT: u8 = 2;
/// A run that could not complete, or a law that failed verification.
pub const FAILED: u8 = 1;
/// An optimisation with no feasible law.
pub const INFEASIBLE: u8 = 3;
/// Interrupted by SIGINT or SIGTERM (128 + SIGINT, as a shell reports it).
pub const INTERRUPTED: u8 = 130;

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

/// The exit code of a command line clap rejected or answered: help and version go to stdout
/// (0, or 1 when stdout cannot take them: the output was promised and not delivered), usage
/// errors to stderr (2 whether or not the message could be written).
pub fn usage(e: &clap::Error) -> u8 {
    let printed = e
        .print()
        .and_then(|()| std::io::Write::flush(&mut std::io::stdout()));
    if e.use_stderr() {
        INVALID_INPUT
    } else if printed.is_err() {
        FAILED
    } else {
        0
    }
}

/// Prints a line on stderr, prefixed `tether-opt: `. A failed write (a full or closed stderr)
/// is ignored: the exit code is what a caller relies on.
pub fn say(line: impl fmt::Display) {
    let _ = writeln!(std::io::stderr(), "tether-opt: {line}");
}

/// The exit code of an optimisation's status (0 optimal, 3 infeasible, 1 not converged),
/// printing the reason on stderr when it is not optimal.
pub fn status_exit(name: &str, status: Status, message: Option<&str>) -> u8 {
    let why = message.unwrap_or("no reason given");
    match status {
        Status::Optimal => 0,
        Status::Infeasible => {
            let why = why.strip_prefix("infeasible: ").unwrap_or(why);
            say(format_args!("{name}: infeasible: {why}"));
            INFEASIBLE
        }
        _ => {
            say(format_args!("{name}: not converged: {why}"));
            FAILED
        }
    }
}
