//! The LP relaxation bound of a MILP stage (clarabel), run as [`LpBound`] asks: beside the
//! exact search (`auto`), after it (`always`) or not at all (`never`), and recorded in the
//! stage's report with its status.

use crate::error::Result;
use crate::planning::model::linear::LinearModel;
use crate::planning::report::{LpBoundStatus, StageReport};
use crate::planning::settings::LpBound;
use crate::planning::solvers::clarabel::{lp_relaxation, lp_relaxation_cancellable, LpOutcome};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The share of the search's time `auto` waits for an unfinished LP after a proven result:
/// none, the proof is the answer.
const AUTO_WAIT_SHARE: f64 = 0.0;

/// Why `auto` skips a model.
const TOO_LARGE: &str =
    "auto: the LP has more nonzeros than it solves beside the search (--lp-bound always solves it)";

/// A stage's LP bound from the search's start to its end.
pub(crate) enum StageLp {
    /// Solving beside the search.
    Beside(LpBeside),
    /// To solve after the search (`always`).
    After,
    /// Not solved, and why.
    Skipped(&'static str),
}

impl StageLp {
    /// Starts the LP bound as `mode` asks, as the search starts; `model` builds the stage's
    /// model as it stands, on the LP's own thread (so the search does not wait for it).
    /// `least_nonzeros`, a lower bound on the model's nonzeros, skips a model too large
    /// before it is built.
    pub(crate) fn start(
        mode: LpBound,
        least_nonzeros: usize,
        model: impl FnOnce() -> LinearModel + Send + 'static,
    ) -> Self {
        match mode {
            LpBound::Never => StageLp::Skipped("never (--lp-bound never)"),
            LpBound::Always => StageLp::After,
            LpBound::Auto => {
                let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
                if cores < 2 {
                    return StageLp::Skipped("auto on one core: it would slow the search");
                }
                if least_nonzeros > LpBound::AUTO_MAX_NONZEROS {
                    return StageLp::Skipped(TOO_LARGE);
                }
                StageLp::Beside(LpBeside::spawn(model))
            }
        }
    }

    /// Ends the LP bound as the search ends (`proven`: it proved its result, after
    /// `search_seconds`) and records it in `report`. `final_model` builds the stage's final
    /// model (for `always`); `remaining` is the time left, if limited.
    pub(crate) fn finish(
        self,
        report: &mut StageReport,
        proven: bool,
        search_seconds: f64,
        remaining: Option<f64>,
        final_model: impl FnOnce() -> LinearModel,
    ) -> Result<()> {
        let (outcome, seconds) = match self {
            StageLp::Skipped(why) => {
                report.lp_status = LpBoundStatus::Skipped;
                report.lp_note = Some(why.into());
                return Ok(());
            }
            StageLp::After => {
                // clarabel checks its limit only between iterations: none is started with
                // less than a second left.
                if crate::interrupt::requested() {
                    report.lp_status = LpBoundStatus::Skipped;
                    report.lp_note = Some("a stop was requested".into());
                    return Ok(());
                }
                if remaining.is_some_and(|r| r < 1.0) {
                    report.lp_status = LpBoundStatus::Skipped;
                    report.lp_note = Some("less than a second of the time limit was left".into());
                    return Ok(());
                }
                let started = Instant::now();
                let outcome = lp_relaxation(&final_model(), remaining)?;
                (Some(outcome), started.elapsed().as_secs_f64())
            }
            StageLp::Beside(lp) => {
                // After a proof, the bound cannot change the answer: no wait. Unproven, it may
                // tighten the gap: until the time limit.
                let wait = if proven || crate::interrupt::requested() {
                    Some(AUTO_WAIT_SHARE * search_seconds)
                } else {
                    remaining
                };
                let (ran, waiting) = (lp.elapsed(), Instant::now());
                let wait = wait.map_or(Duration::MAX, |w| Duration::from_secs_f64(w.max(0.0)));
                match lp.take_within(wait)? {
                    Taken::Done(outcome, seconds) => (Some(outcome), seconds),
                    Taken::TooLarge => {
                        report.lp_status = LpBoundStatus::Skipped;
                        report.lp_note = Some(TOO_LARGE.into());
                        return Ok(());
                    }
                    Taken::NotYet => (None, ran + waiting.elapsed().as_secs_f64()),
                }
            }
        };
        report.lp_seconds = Some(seconds);
        match outcome {
            Some(LpOutcome::Solved(b)) => {
                report.lp_status = LpBoundStatus::Solved;
                report.lp_bound = Some(b.value);
            }
            Some(LpOutcome::Infeasible) => {
                report.lp_status = LpBoundStatus::Failed;
                report.lp_note = Some("clarabel found the relaxation infeasible".into());
            }
            Some(LpOutcome::NotSolved(why))
                if why.starts_with("time limit") || why == "MaxTime" =>
            {
                report.lp_status = LpBoundStatus::Abandoned;
                report.lp_note = Some(why);
            }
            Some(LpOutcome::NotSolved(why)) => {
                report.lp_status = LpBoundStatus::Failed;
                report.lp_note = Some(format!("clarabel stopped: {why}"));
            }
            None if proven => {
                report.lp_status = LpBoundStatus::Abandoned;
                report.lp_note = Some("the search proved its result first".into());
            }
            None => {
                report.lp_status = LpBoundStatus::Abandoned;
                report.lp_note = Some("the time limit came first".into());
            }
        }
        Ok(())
    }
}

/// What the LP's thread sends: the outcome and its seconds, or `None` for a model too large.
type Sent = Option<(Result<LpOutcome>, f64)>;

/// What [`LpBeside::take_within`] found.
enum Taken {
    /// The outcome and the seconds it took.
    Done(LpOutcome, f64),
    /// The model was over [`LpBound::AUTO_MAX_NONZEROS`]: not solved.
    TooLarge,
    /// Still solving: cancelled.
    NotYet,
}

/// An LP relaxation solving on a thread of its own at the lowest priority, beside the exact
/// search, until its outcome is taken or it is abandoned.
pub(crate) struct LpBeside {
    receive: Receiver<Sent>,
    cancel: Arc<AtomicBool>,
    started: Instant,
}

impl LpBeside {
    /// Builds the model and solves it on a new thread.
    fn spawn(model: impl FnOnce() -> LinearModel + Send + 'static) -> Self {
        let cancel = Arc::new(AtomicBool::new(false));
        let (send, receive) = channel();
        let stop = Arc::clone(&cancel);
        std::thread::spawn(move || {
            lowest_priority();
            let started = Instant::now();
            let model = model();
            let sent = (nonzeros(&model) <= LpBound::AUTO_MAX_NONZEROS).then(|| {
                let outcome = lp_relaxation_cancellable(&model, stop);
                (outcome, started.elapsed().as_secs_f64())
            });
            // The receiver is gone when the caller gave up: nothing to report then.
            let _ = send.send(sent);
        });
        LpBeside {
            receive,
            cancel,
            started: Instant::now(),
        }
    }

    /// What the thread has sent within `wait`; if nothing, the solve is cancelled (clarabel
    /// stops at its next iteration; its set-up cannot be interrupted, and finishes on its own
    /// thread unheard).
    fn take_within(self, wait: Duration) -> Result<Taken> {
        match self.receive.recv_timeout(wait) {
            Ok(Some((outcome, seconds))) => Ok(Taken::Done(outcome?, seconds)),
            Ok(None) => Ok(Taken::TooLarge),
            Err(_) => {
                self.cancel.store(true, Ordering::Relaxed);
                Ok(Taken::NotYet)
            }
        }
    }

    /// Seconds since the thread started.
    fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }
}

/// Gives the calling thread the lowest scheduling priority (nice 19), so that a bound solved
/// beside the search takes only the time the search leaves idle.
fn lowest_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: gettid has no preconditions; setpriority on our own thread id only lowers its
    // priority, and its failure is harmless (the thread keeps the default priority).
    unsafe {
        let tid = libc::gettid();
        libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, 19);
    }
}

/// Nonzeros of a model's rows.
pub(crate) fn nonzeros(model: &LinearModel) -> usize {
    model.rows.iter().map(|r| r.terms.len()).sum()
}
