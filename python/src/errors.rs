//! agvplan's errors as Python exceptions: bad input and usage become `ValueError` with the
//! message the command line prints, a solver failure or a bug `RuntimeError`, a stop on Ctrl-C
//! `KeyboardInterrupt`. Infeasibility is not an error: it is a plan's status, as in Rust.

use agvplan::error::ErrorKind;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::PyErr;

/// The Python exception for an agvplan error.
pub fn to_py(e: agvplan::Error) -> PyErr {
    let message = e.to_string();
    match e.kind() {
        ErrorKind::Bug | ErrorKind::SolverFailure | ErrorKind::Limit => {
            PyRuntimeError::new_err(message)
        }
        // A solve stopped by Ctrl-C in another thread's call.
        ErrorKind::Interrupted => PyKeyboardInterrupt::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// A `ValueError` for an argument agvplan did not see yet.
pub fn bad_argument(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}
