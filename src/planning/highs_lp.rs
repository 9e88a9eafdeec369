//! The HiGHS LPs the planner keeps and re-solves (the branch and cut's, a local cut's
//! separation LP), built with the options they share.

use crate::error::{Error, Result};

/// The minimisation LP of `problem` (`what` names it in an error), with HiGHS's options every
/// kept LP of the planner runs with: no output, no presolve (each re-solve starts from the
/// last basis), and random seed 0 (the same input gives the same answer).
pub(crate) fn quiet_lp(problem: highs::RowProblem, what: &str) -> Result<highs::Model> {
    let mut model = problem
        .try_optimise(highs::Sense::Minimise)
        .map_err(|e| Error::Solver(format!("building {what}: {e:?}")))?;
    model
        .try_set_option("output_flag", false)
        .and_then(|_| model.try_set_option("presolve", "off"))
        .and_then(|_| model.try_set_option("random_seed", 0))
        .map_err(|e| Error::Solver(format!("setting HiGHS options: {e:?}")))?;
    Ok(model)
}
