//! Calls into agvplan that Ctrl-C stops. Python runs its signal handlers on the main thread,
//! between bytecodes, so a call that kept that thread in Rust would hold Ctrl-C back until the
//! solve ends. Here the work runs on agvplan's thread pool with the GIL released, while the
//! calling thread waits and checks for signals every [`POLL`]; on `KeyboardInterrupt` it asks
//! agvplan to stop ([`agvplan::interrupt::request`]: every search notices within
//! milliseconds), waits for the work to end, and raises it.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::mpsc::{sync_channel, RecvTimeoutError};
use std::time::Duration;

/// How often the waiting thread checks for signals.
const POLL: Duration = Duration::from_millis(20);

/// Runs `work` with the GIL released; see the module documentation.
pub fn run<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    // Held across the whole call, so that a request made now reaches every solve in `work`.
    let _running = agvplan::interrupt::enter();
    py.detach(|| {
        rayon::in_place_scope(|scope| {
            let (done, result) = sync_channel(1);
            scope.spawn(move |_| {
                // The receiver is gone only once the caller stopped waiting.
                let _ = done.send(work());
            });
            loop {
                match result.recv_timeout(POLL) {
                    Ok(value) => return Ok(value),
                    Err(RecvTimeoutError::Timeout) => {
                        if let Err(signal) = Python::attach(|py| py.check_signals()) {
                            agvplan::interrupt::request();
                            // The scope waits for the work to stop before this returns.
                            return Err(signal);
                        }
                    }
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(PyRuntimeError::new_err(
                            "agvplan's work ended without a result",
                        ))
                    }
                }
            }
        })
    })
}
