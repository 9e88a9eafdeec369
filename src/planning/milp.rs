//! Solving a [`LinearModel`] with HiGHS, built through good_lp; the `highs` crate gives what good_lp
//! does not expose (dual bound, MIP gap, initial solution on the raw model).

use super::linear::{LinearModel, Sense};
use crate::error::{Error, Result};
use good_lp::{variable, Expression, ProblemVariables, SolverModel, Variable};
use highs::HighsModelStatus;
use std::time::Instant;

/// Settings for one MILP solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MilpSettings {
    /// Wall-clock limit in seconds (`None`: none).
    pub time_limit: Option<f64>,
    /// HiGHS threads (`None`: HiGHS's default).
    pub threads: Option<u32>,
}

/// How a MILP solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MilpStatus {
    /// Proven optimal with relative gap 0 (HiGHS's absolute gap tolerance 1e-6 applies).
    Optimal,
    /// Stopped by the time limit; an incumbent may exist.
    TimeLimit,
    /// Proven infeasible.
    Infeasible,
}

/// The result of one MILP solve.
#[derive(Debug, Clone)]
pub struct MilpOutcome {
    pub status: MilpStatus,
    /// Column values of the best solution found, if any.
    pub values: Option<Vec<f64>>,
    pub objective: Option<f64>,
    /// HiGHS's proven lower bound on the objective.
    pub dual_bound: Option<f64>,
    /// HiGHS's relative MIP gap.
    pub mip_gap: Option<f64>,
    pub seconds: f64,
}

/// Solves `model` (minimisation) with HiGHS. `initial` is a feasible point to start from.
pub fn solve(
    model: &LinearModel,
    settings: &MilpSettings,
    initial: Option<&[f64]>,
) -> Result<MilpOutcome> {
    let started = Instant::now();
    let mut vars = ProblemVariables::new();
    let cols: Vec<Variable> = model
        .columns
        .iter()
        .map(|c| {
            let mut def = variable().name(c.name.clone()).min(c.lower).max(c.upper);
            if c.integer {
                def = def.integer();
            }
            vars.add(def)
        })
        .collect();
    let expr = |terms: &[(super::linear::Col, f64)]| -> Expression {
        let mut e = Expression::with_capacity(terms.len());
        for &(c, a) in terms {
            e.add_mul(a, cols[c.0]);
        }
        e
    };
    let mut problem = vars
        .minimise(expr(&model.objective.terms))
        .using(good_lp::solvers::highs::highs);
    for row in &model.rows {
        let lhs = expr(&row.terms);
        let constraint = match row.sense {
            Sense::Le => lhs.leq(row.rhs),
            Sense::Ge => lhs.geq(row.rhs),
            Sense::Eq => lhs.eq(row.rhs),
        };
        problem.add_constraint(constraint);
    }
    let mut highs_model = problem
        .try_into_inner()
        .map_err(|e| Error::Solver(format!("building the HiGHS model: {e}")))?;
    set_option(&mut highs_model, "output_flag", false)?;
    // HiGHS's default relative gap (1e-4) would stop short of optimality.
    set_option(&mut highs_model, "mip_rel_gap", 0.0)?;
    set_option(&mut highs_model, "random_seed", 0)?;
    if let Some(t) = settings.time_limit {
        set_option(&mut highs_model, "time_limit", t.max(0.0))?;
    }
    if let Some(t) = settings.threads {
        set_option(&mut highs_model, "threads", t as i32)?;
    }
    if let Some(x) = initial {
        highs_model
            .try_set_solution(Some(x), None, None, None)
            .map_err(|e| Error::Solver(format!("passing the initial solution: {e:?}")))?;
    }
    let solved = highs_model
        .try_solve()
        .map_err(|e| Error::Solver(format!("HiGHS failed: {e:?}")))?;
    let raw = solved.status();
    let status = match raw {
        HighsModelStatus::Optimal => MilpStatus::Optimal,
        HighsModelStatus::Infeasible | HighsModelStatus::UnboundedOrInfeasible => {
            MilpStatus::Infeasible
        }
        HighsModelStatus::ReachedTimeLimit
        | HighsModelStatus::ReachedIterationLimit
        | HighsModelStatus::ReachedSolutionLimit
        | HighsModelStatus::ReachedInterrupt
        | HighsModelStatus::ReachedMemoryLimit => MilpStatus::TimeLimit,
        other => return Err(Error::Solver(format!("HiGHS ended with status {other:?}"))),
    };
    let has_point = solved.primal_solution_status() == highs::HighsSolutionStatus::Feasible;
    let values = (has_point && status != MilpStatus::Infeasible)
        .then(|| solved.get_solution().columns().to_vec());
    let is_mip = model.integer_count() > 0;
    let finite = |v: f64| v.is_finite().then_some(v);
    let objective = values.as_ref().map(|_| solved.objective_value());
    let (dual_bound, mip_gap) = if status == MilpStatus::Infeasible {
        (None, None)
    } else if is_mip {
        (
            solved
                .double_info_value(c"mip_dual_bound")
                .ok()
                .and_then(finite),
            objective.and_then(|_| finite(solved.mip_gap())),
        )
    } else {
        (objective, Some(0.0))
    };
    Ok(MilpOutcome {
        status,
        values,
        objective,
        dual_bound,
        mip_gap,
        seconds: started.elapsed().as_secs_f64(),
    })
}

fn set_option<V: highs::HighsOptionValue>(
    model: &mut highs::Model,
    key: &str,
    value: V,
) -> Result<()> {
    model
        .try_set_option(key, value)
        .map_err(|e| Error::Solver(format!("setting HiGHS option {key}: {e:?}")))
}
