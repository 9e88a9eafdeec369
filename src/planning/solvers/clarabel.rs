//! The LP relaxation of a model, solved with clarabel's interior-point method.
//!
//! The relaxation drops integrality; its optimum is a lower bound on the MILP's. Rows map to
//! clarabel's `Ax + s = b` form: equalities to the zero cone, inequalities and finite column
//! bounds to the non-negative cone.

use crate::error::{Error, Result};
use crate::planning::model::linear::{LinearModel, Sense};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The LP relaxation's optimum.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LpBound {
    /// Dual objective value: a lower bound up to clarabel's tolerances (1e-8 relative).
    pub value: f64,
    /// Primal objective value at clarabel's solution.
    pub primal: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// How the LP relaxation ended.
#[derive(Debug, Clone, PartialEq)]
pub enum LpOutcome {
    /// Solved: the bound.
    Solved(LpBound),
    /// The relaxation is infeasible (so is the MILP).
    Infeasible,
    /// Stopped early (time or iteration limit, numerical trouble): no bound.
    NotSolved(String),
}

impl LpOutcome {
    /// The bound, if solved.
    pub fn bound(&self) -> Option<LpBound> {
        match self {
            LpOutcome::Solved(b) => Some(*b),
            _ => None,
        }
    }
}

/// Solves the LP relaxation of `model`, giving up after `time_limit` seconds.
///
/// clarabel checks its own time limit only between iterations, and not while it sets up
/// (ordering and symbolic factorisation), which on a large model take longer than the limit.
/// So with a limit the solve runs on a thread of its own and is abandoned when the limit
/// passes (`NotSolved`): the thread then stops at clarabel's next check.
pub fn lp_relaxation(model: &LinearModel, time_limit: Option<f64>) -> Result<LpOutcome> {
    let Some(limit) = time_limit else {
        return lp_relaxation_here(model, None, None);
    };
    let limit = limit.max(0.0);
    let model = model.clone();
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        // The receiver is gone when the caller gave up: nothing to report then.
        let _ = send.send(lp_relaxation_here(&model, Some(limit), None));
    });
    match receive.recv_timeout(std::time::Duration::from_secs_f64(limit)) {
        Ok(outcome) => outcome,
        Err(_) => Ok(LpOutcome::NotSolved(format!(
            "time limit: not solved within {limit:.1} s"
        ))),
    }
}

/// [`lp_relaxation`] on the calling thread without a time limit, stopped between iterations
/// once `cancel` is set (then `NotSolved`).
pub fn lp_relaxation_cancellable(
    model: &LinearModel,
    cancel: Arc<AtomicBool>,
) -> Result<LpOutcome> {
    lp_relaxation_here(model, None, Some(cancel))
}

/// [`lp_relaxation`] on the calling thread; `cancel` stops it between iterations.
fn lp_relaxation_here(
    model: &LinearModel,
    time_limit: Option<f64>,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<LpOutcome> {
    let n = model.columns.len();
    if n == 0 {
        // Nothing to solve (clarabel needs a variable): the zero point decides it.
        let feasible = model.rows.iter().all(|r| match r.sense {
            Sense::Le => 0.0 <= r.rhs,
            Sense::Ge => 0.0 >= r.rhs,
            Sense::Eq => r.rhs == 0.0,
        });
        return Ok(if feasible {
            LpOutcome::Solved(LpBound {
                value: 0.0,
                primal: 0.0,
                iterations: 0,
                seconds: 0.0,
            })
        } else {
            LpOutcome::Infeasible
        });
    }
    let q = model.dense_objective();
    let mut t = Triplets::default();
    // Zero cone first, then the non-negative cone.
    for row in model.rows.iter().filter(|r| r.sense == Sense::Eq) {
        t.push_row(row.terms.iter().map(|&(c, a)| (c.0, a)), row.rhs);
    }
    let equalities = t.b.len();
    for row in model.rows.iter().filter(|r| r.sense != Sense::Eq) {
        let sign = if row.sense == Sense::Le { 1.0 } else { -1.0 };
        t.push_row(
            row.terms.iter().map(|&(c, a)| (c.0, sign * a)),
            sign * row.rhs,
        );
    }
    for (j, col) in model.columns.iter().enumerate() {
        if col.upper.is_finite() {
            t.push_row([(j, 1.0)], col.upper);
        }
        if col.lower.is_finite() {
            t.push_row([(j, -1.0)], -col.lower);
        }
    }
    let Triplets {
        rows,
        cols,
        vals,
        b,
    } = t;
    let m = b.len();
    let a = CscMatrix::new_from_triplets(m, n, rows, cols, vals);
    let p = CscMatrix::zeros((n, n));
    let cones = [
        SupportedConeT::ZeroConeT(equalities),
        SupportedConeT::NonnegativeConeT(m - equalities),
    ];
    let mut builder = DefaultSettingsBuilder::default();
    builder.verbose(false);
    if let Some(t) = time_limit {
        builder.time_limit(t.max(0.0));
    }
    let settings = builder
        .build()
        .map_err(|e| Error::Solver(format!("clarabel settings: {e:?}")))?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|e| Error::Solver(format!("clarabel setup: {e:?}")))?;
    // Stopped by its caller, or by a request to stop every solve (`crate::interrupt`).
    solver.set_termination_callback(move |_| {
        crate::interrupt::requested() || cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed))
    });
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(LpOutcome::Solved(LpBound {
            value: sol.obj_val_dual,
            primal: sol.obj_val,
            iterations: sol.iterations,
            seconds: sol.solve_time,
        })),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Ok(LpOutcome::Infeasible)
        }
        other => Ok(LpOutcome::NotSolved(format!("{other:?}"))),
    }
}

#[derive(Default)]
struct Triplets {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    b: Vec<f64>,
}

impl Triplets {
    fn push_row(&mut self, terms: impl IntoIterator<Item = (usize, f64)>, rhs: f64) {
        let r = self.b.len();
        for (c, a) in terms {
            self.rows.push(r);
            self.cols.push(c);
            self.vals.push(a);
        }
        self.b.push(rhs);
    }
}
