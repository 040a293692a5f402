//! The one error type of the commands ([`crate::commands`]) and the exit status it maps to, in
//! one place (docs/cli.md, "Exit status"): 2 for bad input or usage, 1 for I/O and solver
//! failures. A closed output pipe is not reported at all (as ripgrep does).

use std::io;

use crate::input::clean_message;

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input or usage: the message names the flag, or the file, line and column, and what
    /// is wrong. Exit status 2.
    #[error("{0}")]
    Input(String),
    /// Reading or writing failed (a full disk, a folder that cannot be made): the message names
    /// the file. Exit status 1.
    #[error("{what}: {source}")]
    Io {
        /// What was being read or written, e.g. `--out results/summary.md`.
        what: String,
        /// The system's error.
        source: io::Error,
    },
    /// A computation stopped without an answer (a solver's status, an optimizer's error).
    /// Exit status 1.
    #[error("{0}")]
    Failed(String),
}

impl Error {
    /// Bad input from `source` (a flag such as `--depths`, or a file and line).
    pub fn input(source: impl std::fmt::Display, message: impl std::fmt::Display) -> Error {
        Error::Input(format!("{source}: {message}"))
    }

    /// A failed write or read of `what`.
    pub fn io(what: impl std::fmt::Display, source: io::Error) -> Error {
        Error::Io { what: what.to_string(), source }
    }

    /// The exit status: 2 for input and usage, 1 for everything else.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_) => 2,
            Error::Io { .. } | Error::Failed(_) => 1,
        }
    }

    /// Whether this is a write to a closed pipe (`octcd plan --json | head`): the reader left,
    /// so the command ends quietly.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Error::Io { source, .. } if source.kind() == io::ErrorKind::BrokenPipe)
    }

    /// The message as one line of bounded length, control characters escaped.
    pub fn one_line(&self) -> String {
        clean_message(&self.to_string())
    }
}

impl From<crate::currents::CurrentsError> for Error {
    fn from(e: crate::currents::CurrentsError) -> Self {
        match e {
            crate::currents::CurrentsError::Memory(m) => Error::Failed(m),
            e => Error::Input(e.to_string()),
        }
    }
}

impl From<crate::scenario::ScenarioError> for Error {
    fn from(e: crate::scenario::ScenarioError) -> Self {
        Error::Input(e.to_string())
    }
}

impl From<crate::plan::PlanError> for Error {
    fn from(e: crate::plan::PlanError) -> Self {
        Error::Failed(e.to_string())
    }
}
