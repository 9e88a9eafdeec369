//! Typed errors of the library. The binary wraps them with `anyhow` and maps
//! [`Error::kind`] to its exit code.
//!
//! Infeasibility is not an error: it is a [`crate::planning::SolveStatus`].

use std::path::PathBuf;

/// Where in an input a problem was found: the file (if any) and the 1-based line (if known).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file, if the input came from one.
    pub file: Option<PathBuf>,
    /// The 1-based line, if known.
    pub line: Option<usize>,
}

impl Location {
    /// A location in `file` (if any) at `line` (if known).
    pub fn new(file: Option<PathBuf>, line: Option<usize>) -> Self {
        Self { file, line }
    }
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (&self.file, self.line) {
            (Some(p), Some(l)) => write!(f, "{}:{}", p.display(), l),
            (Some(p), None) => write!(f, "{}", p.display()),
            (None, Some(l)) => write!(f, "line {l}"),
            (None, None) => write!(f, "<input>"),
        }
    }
}

/// Every error the library reports.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An input could not be read.
    #[error("cannot read {path}")]
    Io {
        /// The file (`-` for standard input).
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// An output could not be written.
    #[error("cannot write {path}")]
    Write {
        /// The file (`-` for standard output).
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// An output file exists and overwriting it was not asked for.
    #[error("{path} exists; overwrite it only when asked to (force)")]
    OutputExists {
        /// The file that would have been overwritten.
        path: PathBuf,
    },
    /// An input file is malformed; the message names the line and the problem.
    #[error("{location}: {message}")]
    Parse {
        /// Where the problem is.
        location: Location,
        /// What is wrong there.
        message: String,
    },
    /// The graph breaks a rule of the model (bad distance, self-loop, parallel edge, ...).
    #[error("invalid graph: {0}")]
    InvalidGraph(String),
    /// The mission (start, end, mandatory set) does not fit the graph.
    #[error("invalid mission: {0}")]
    InvalidMission(String),
    /// A setting or parameter is out of its documented range.
    #[error("invalid setting '{setting}': {message}")]
    InvalidSetting {
        /// The setting's name, as in the settings struct (e.g. `eps`, `engine`).
        setting: String,
        /// What is wrong with it.
        message: String,
    },
    /// A solver back end (HiGHS, clarabel, linfa) failed or contradicted itself. Not
    /// infeasibility: that is a status.
    #[error("solver failure: {0}")]
    Solver(String),
    /// A returned plan failed independent validation. This is a bug in agvplan.
    #[error("BUG: plan failed validation: {0}")]
    Validation(String),
    /// An internal invariant was broken. This is a bug in agvplan.
    #[error("BUG: {0}")]
    Internal(String),
    /// The Pareto searches between terminals (label setting) would hold more than the memory
    /// budget (`--memory-limit`): no exact engine on terminal pieces can run.
    #[error("memory limit: the Pareto searches between terminals would hold more than the {} budget (raise --memory-limit, or drop mandatory nodes)", crate::display::bytes(*limit))]
    PieceMemoryLimit {
        /// The budget.
        limit: u64,
    },
    /// A stop was requested while the solve ran ([`crate::interrupt`]: Ctrl-C in a host).
    #[error("interrupted")]
    Interrupted,
    /// An exact method would need more memory than its budget (`--memory-limit`).
    #[error("memory limit: the exact search would hold {}, over the {} budget (raise --memory-limit, or drop mandatory nodes)", crate::display::bytes(*bytes), crate::display::bytes(*limit))]
    MemoryLimit {
        /// Bytes held (or needed) when the search stopped.
        bytes: u64,
        /// The budget.
        limit: u64,
    },
}

/// The families of errors, for callers that act on them (the CLI's exit codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The input, a setting or the environment (a file that cannot be read or written).
    BadInput,
    /// A solver back end failed.
    SolverFailure,
    /// A bug in agvplan: a plan failed validation or an invariant broke.
    Bug,
    /// A resource budget (memory) ran out before an answer.
    Limit,
    /// A stop was requested ([`crate::interrupt`]).
    Interrupted,
}

impl Error {
    pub(crate) fn parse(location: Location, message: impl Into<String>) -> Self {
        Error::Parse {
            location,
            message: message.into(),
        }
    }

    /// An [`Error::InvalidSetting`] for `setting`.
    pub fn setting(setting: &str, message: impl Into<String>) -> Self {
        Error::InvalidSetting {
            setting: setting.into(),
            message: message.into(),
        }
    }

    /// Which family the error belongs to.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Solver(_) => ErrorKind::SolverFailure,
            Error::Validation(_) | Error::Internal(_) => ErrorKind::Bug,
            Error::MemoryLimit { .. } | Error::PieceMemoryLimit { .. } => ErrorKind::Limit,
            Error::Interrupted => ErrorKind::Interrupted,
            _ => ErrorKind::BadInput,
        }
    }
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;
