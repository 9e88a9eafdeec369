//! Typed errors of the library. The binary wraps them with `anyhow`.

use std::path::PathBuf;

/// Where in an input a problem was found: the file (if any) and the 1-based line (if known).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: Option<PathBuf>,
    pub line: Option<usize>,
}

impl Location {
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
    /// An input file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// An input file is malformed; the message names the line and the problem.
    #[error("{location}: {message}")]
    Parse { location: Location, message: String },
    /// The graph breaks a rule of the model (bad distance, self-loop, parallel edge, ...).
    #[error("invalid graph: {0}")]
    InvalidGraph(String),
    /// The mission (start, end, mandatory set) does not fit the graph.
    #[error("invalid mission: {0}")]
    InvalidMission(String),
    /// A setting or parameter is out of its documented range.
    #[error("invalid setting: {0}")]
    InvalidSetting(String),
    /// The solver backend failed (not infeasibility: that is a status, not an error).
    #[error("solver error: {0}")]
    Solver(String),
    /// A returned plan failed independent validation. This is a bug in agvplan.
    #[error("BUG: plan failed validation: {0}")]
    Validation(String),
}

impl Error {
    pub(crate) fn parse(location: Location, message: impl Into<String>) -> Self {
        Error::Parse {
            location,
            message: message.into(),
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;
