//! A request to stop the solves running in this process, as Ctrl-C asks the command line or
//! a host (the Python package) to; [`crate::cancel`] stops one caller's solves only.
//!
//! The searches already stop at a deadline; they read this request at the same points (the
//! Pareto label setting, the DP, the branch and cut, the local search; through
//! [`crate::cancel::Until::passed`]), so a request is noticed within milliseconds. The
//! exception is one HiGHS MIP of the full engine, which runs to its own end first. An
//! interrupted solve returns its best plan with the status `interrupted` (a plan it had
//! proven stays `optimal`), or [`Error::Interrupted`] if it has none; a front returns
//! [`Error::Interrupted`].
//!
//! The request lasts while anything runs: every solve holds a [`Running`] guard, and a host
//! holds one over a longer call (an experiment). It is cleared when the last guard is dropped,
//! so the next call starts afresh; a request while nothing runs is ignored.
//!
//! ```
//! use agvplan::interrupt;
//! let running = interrupt::enter();
//! assert!(!interrupt::requested());
//! assert!(interrupt::request()); // something was running
//! assert!(interrupt::requested());
//! drop(running);
//! assert!(!interrupt::requested()); // cleared with the last guard
//! assert!(!interrupt::request()); // nothing runs: ignored
//! ```

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// Guards at work now; the mutex makes "set only while something runs" and "clear with the
/// last guard" one step each.
static RUNNING: Mutex<usize> = Mutex::new(0);
/// The request, read without the lock by the searches.
static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Held while a solve (or a host's call) runs; see the module documentation.
#[must_use = "the guard counts a running call until it is dropped"]
pub struct Running(());

/// Counts a call as running until the guard is dropped.
pub fn enter() -> Running {
    *RUNNING.lock().unwrap_or_else(|e| e.into_inner()) += 1;
    Running(())
}

impl Drop for Running {
    fn drop(&mut self) {
        let mut running = RUNNING.lock().unwrap_or_else(|e| e.into_inner());
        *running -= 1;
        if *running == 0 {
            REQUESTED.store(false, Ordering::SeqCst);
        }
    }
}

/// Asks every running solve to stop. Returns whether anything was running (otherwise the
/// request is ignored).
pub fn request() -> bool {
    let running = RUNNING.lock().unwrap_or_else(|e| e.into_inner());
    if *running > 0 {
        REQUESTED.store(true, Ordering::SeqCst);
    }
    *running > 0
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// `Err(Error::Interrupted)` when a stop was requested.
pub fn check() -> Result<()> {
    if requested() {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}

/// Runs `work` as a running call (a [`Running`] guard held): not at all if `until` was
/// already cancelled (by its token or a request), and `Err(Error::Interrupted)` over whatever
/// it returned if it was cancelled meanwhile (a search stopped that way looks like one stopped
/// by its deadline).
pub fn guarded<T>(until: crate::cancel::Until, work: impl FnOnce() -> Result<T>) -> Result<T> {
    let _running = enter();
    let stopped = || {
        if until.cancelled() {
            Err(Error::Interrupted)
        } else {
            Ok(())
        }
    };
    stopped()?;
    let result = work();
    stopped()?;
    result
}
