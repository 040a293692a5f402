//! The one error type of the requests, the sessions and the commands, with its causes kept to
//! the top, and the exit status each maps to (docs/cli.md, "Exit status"): 2 for a bad
//! parameter or bad data, 3 when no design makes net power, 1 for everything else. A closed output pipe is not reported at all
//! (as ripgrep does). Each surface says an error in its own words ([`Error::render`]): the
//! command line names `--max-gap`, the Python package `max_gap` (docs/python.md, "Errors",
//! maps each variant to its exception).

use std::fmt;
use std::io;

use crate::input::clean_message;
use crate::param::{self, Param, Surface};

/// Why a request, a session or a command failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter given by name (a flag, a keyword), or their combination, is bad. Exit 2.
    #[error("{0}")]
    Input(InputError),
    /// The content of a file is bad: the current data, a scenario, an output set or journal;
    /// the message names the file, and the line and column where known. Exit 2.
    #[error("{0}")]
    Data(String),
    /// Reading or writing failed (a full disk, a folder that cannot be made): the message
    /// names the file. Exit 1.
    #[error("{what}: {source}")]
    Io {
        /// What was being read or written, e.g. `--out results/summary.md`.
        what: String,
        /// The system's error.
        source: io::Error,
    },
    /// The machine cannot do what was asked: the process's address-space limit (`ulimit -v`),
    /// threads that cannot be started. Exit 1.
    #[error("{0}")]
    Limit(String),
    /// The work was interrupted ([`crate::plan::interrupt`]: Ctrl-C in the Python package)
    /// before it had an answer. Exit 1.
    #[error("interrupted: {0}")]
    Interrupted(String),
    /// Clarabel stopped without a usable solution, with its status. Exit 1.
    #[error("{message}")]
    Solver {
        /// Clarabel's status (never `Solved` or `AlmostSolved`).
        status: clarabel::solver::SolverStatus,
        /// What stopped, in words.
        message: String,
    },
    /// No design of the box makes net power on the data: the water is too slow (or the band
    /// too shallow) to pay for the pumping, and a search's "best" would be the box's heaviest
    /// corner. The message says so, with the best net power found. Exit 3.
    #[error("{0}")]
    NoNetPower(String),
    /// Any other computation that stopped without an answer (an optimizer's error, a figure
    /// that cannot be drawn). Exit 1.
    #[error("{0}")]
    Failed(String),
}

/// A bad parameter: which one (if one), and what is wrong, in the command line's words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// The parameter the message is about, named first in each surface's words; `None` for a
    /// message that names what it is about itself.
    pub param: Option<Param>,
    /// The value given, shown after the parameter's name (`--planner relaxed: ...`, Python's
    /// `planner=relaxed: ...`), when the message needs it.
    pub shown: Option<String>,
    /// What is wrong; the flags it mentions are translated for other surfaces
    /// ([`param::render`]).
    pub message: String,
}

impl InputError {
    /// The message in `surface`'s words, before the flags it mentions are translated.
    fn text(&self, surface: Surface) -> String {
        match (self.param, &self.shown) {
            (None, _) => self.message.clone(),
            (Some(p), None) => format!("{}: {}", p.name(surface), self.message),
            (Some(p), Some(v)) => match surface {
                Surface::CommandLine => format!("{} {v}: {}", p.flag(), self.message),
                Surface::Python => format!("{}={v}: {}", p.key(), self.message),
            },
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text(Surface::CommandLine))
    }
}

impl Error {
    /// A bad value of `param`.
    pub fn input(param: Param, message: impl fmt::Display) -> Error {
        Error::Input(InputError { param: Some(param), shown: None, message: message.to_string() })
    }

    /// A bad value `shown` of `param`, the message naming both (`--span 2: ...`).
    pub fn value(param: Param, shown: impl fmt::Display, message: impl fmt::Display) -> Error {
        Error::Input(InputError {
            param: Some(param),
            shown: Some(shown.to_string()),
            message: message.to_string(),
        })
    }

    /// A bad request that no single parameter carries (a combination, a missing one): the
    /// message names what it is about.
    pub fn usage(message: impl fmt::Display) -> Error {
        Error::Input(InputError { param: None, shown: None, message: message.to_string() })
    }

    /// A bad request about what `source` names, in the command line's words (`--out DIR`):
    /// the message is `source: message`.
    pub fn at(source: impl fmt::Display, message: impl fmt::Display) -> Error {
        Error::usage(format_args!("{source}: {message}"))
    }

    /// Bad content of the file (or text) named `source`, e.g. `s.toml, line 3, column 1`.
    pub fn data(source: impl fmt::Display, message: impl fmt::Display) -> Error {
        Error::Data(format!("{source}: {message}"))
    }

    /// A failed write or read of `what`.
    pub fn io(what: impl fmt::Display, source: io::Error) -> Error {
        Error::Io { what: what.to_string(), source }
    }

    /// The parameter this error is about, if it is a bad parameter's.
    pub fn param(&self) -> Option<Param> {
        match self {
            Error::Input(e) => e.param,
            _ => None,
        }
    }

    /// The exit status: 2 for a bad parameter or bad data, 3 when no design makes net power,
    /// 1 for everything else.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_) | Error::Data(_) => 2,
            Error::NoNetPower(_) => 3,
            Error::Io { .. }
            | Error::Limit(_)
            | Error::Interrupted(_)
            | Error::Solver { .. }
            | Error::Failed(_) => 1,
        }
    }

    /// Whether this is a write to a closed pipe (`octcd plan --json | head`): the reader left,
    /// so the command ends quietly.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Error::Io { source, .. } if source.kind() == io::ErrorKind::BrokenPipe)
    }

    /// The message as one line of bounded length, control characters escaped, in the command
    /// line's words.
    pub fn one_line(&self) -> String {
        self.render(Surface::CommandLine)
    }

    /// The message as one line of bounded length in `surface`'s words: the parameter first
    /// (`--max-gap: ...` or `max_gap: ...`), every flag mentioned named as `surface` names it.
    pub fn render(&self, surface: Surface) -> String {
        let text = match self {
            Error::Input(e) => e.text(surface),
            other => other.to_string(),
        };
        clean_message(&param::render(&text, surface))
    }

    /// This error, its message prefixed with `context` (`site 26.1,-79.8`), the variant kept.
    pub fn context(self, context: impl fmt::Display) -> Error {
        match self {
            Error::Input(e) => Error::usage(format_args!("{context}: {e}")),
            Error::Data(m) => Error::Data(format!("{context}: {m}")),
            Error::Limit(m) => Error::Limit(format!("{context}: {m}")),
            Error::NoNetPower(m) => Error::NoNetPower(format!("{context}: {m}")),
            Error::Failed(m) => Error::Failed(format!("{context}: {m}")),
            Error::Solver { status, message } => {
                Error::Solver { status, message: format!("{context}: {message}") }
            }
            other => other,
        }
    }
}

impl From<crate::currents::CurrentsError> for Error {
    fn from(e: crate::currents::CurrentsError) -> Self {
        use crate::currents::CurrentsError;
        match e {
            CurrentsError::Memory(m) => Error::Limit(m),
            CurrentsError::Flag(m) => Error::usage(m),
            e => Error::Data(e.to_string()),
        }
    }
}

impl From<crate::scenario::ScenarioError> for Error {
    fn from(e: crate::scenario::ScenarioError) -> Self {
        Error::Data(e.to_string())
    }
}

impl From<crate::plan::PlanError> for Error {
    fn from(e: crate::plan::PlanError) -> Self {
        match e {
            crate::plan::PlanError::DeadlinePassed(_) => Error::Interrupted(e.to_string()),
            _ => Error::Failed(e.to_string()),
        }
    }
}

impl From<crate::relax::RelaxError> for Error {
    /// A relaxation's error: bad input when the problem is too large or a setting is out of
    /// range (the message names it), Clarabel's status when it stopped without an answer.
    fn from(e: crate::relax::RelaxError) -> Self {
        use crate::relax::RelaxError;
        match e {
            RelaxError::Setting(_) | RelaxError::TooLarge { .. } => Error::usage(e),
            RelaxError::NotSolved { status, .. } => {
                Error::Solver { status, message: e.to_string() }
            }
            other => Error::Failed(other.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_surface_names_the_parameter_in_its_words() {
        let e = Error::input(Param::MaxGap, "200 steps; a shorter --horizon helps");
        assert_eq!(e.one_line(), "--max-gap: 200 steps; a shorter --horizon helps");
        assert_eq!(e.render(Surface::Python), "max_gap: 200 steps; a shorter horizon helps");
        assert_eq!(e.exit_code(), 2);
        assert_eq!(e.param(), Some(Param::MaxGap));
    }

    #[test]
    fn context_keeps_the_variant() {
        let e = Error::Limit("needs 3 GB".into()).context("site 1,2");
        assert!(matches!(&e, Error::Limit(m) if m == "site 1,2: needs 3 GB"));
        let e = Error::input(Param::Depths, "bad").context("site 1,2");
        assert_eq!(e.one_line(), "site 1,2: --depths: bad");
        assert_eq!(e.render(Surface::Python), "site 1,2: depths: bad");
    }
}
