//! Solving a [`LinearModel`] with HiGHS, built through good_lp; the `highs` crate gives what good_lp
//! does not expose (dual bound, MIP gap, initial solution on the raw model).

use crate::error::{Error, Result};
use crate::planning::model::linear::{LinearModel, Sense};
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
    /// Stopped by the memory limit ([`SolveSettings::memory_limit`](crate::planning::settings::SolveSettings::memory_limit));
    /// an incumbent may exist.
    MemoryLimit,
    /// Proven infeasible.
    Infeasible,
}

/// The result of one MILP solve.
#[derive(Debug, Clone)]
pub struct MilpOutcome {
    /// How the solve ended.
    pub status: MilpStatus,
    /// Column values of the best solution found, if any.
    pub values: Option<Vec<f64>>,
    /// Objective value of the best solution found.
    pub objective: Option<f64>,
    /// HiGHS's proven lower bound on the objective.
    pub dual_bound: Option<f64>,
    /// HiGHS's relative MIP gap.
    pub mip_gap: Option<f64>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Solves `model` (minimisation) with HiGHS.
///
/// No warm start is passed: with a user solution set, HiGHS 1.16 was seen to report the new
/// optimum's objective while returning the user's point as the solution. Every returned point
/// is checked here against the model (bounds, rows, integrality, objective), and presolve
/// failures and infeasibility claims are re-checked without presolve.
pub fn solve(model: &LinearModel, settings: &MilpSettings) -> Result<MilpOutcome> {
    let started = Instant::now();
    // HiGHS 1.16's presolve was seen to fail in postsolve ("Solve error") on small feasibility
    // problems, and to declare a feasible model infeasible. Both outcomes are therefore
    // confirmed by a second solve without presolve; a proven optimum needs no second look.
    let solved = match run_highs(model, settings, true)? {
        Some(solved) if solved.status() != HighsModelStatus::Infeasible => solved,
        _ => run_highs(model, settings, false)?
            .ok_or_else(|| Error::Solver("HiGHS failed with and without presolve".into()))?,
    };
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
    if let (Some(x), Some(obj)) = (&values, objective) {
        check_point(model, x, obj)?;
    }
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

/// Builds the model through good_lp and runs HiGHS; `Ok(None)` when HiGHS reports an error of
/// its own (solve, presolve or postsolve error).
fn run_highs(
    model: &LinearModel,
    settings: &MilpSettings,
    presolve: bool,
) -> Result<Option<highs::SolvedModel>> {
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
    let expr = |terms: &[(crate::planning::model::linear::Col, f64)]| -> Expression {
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
    if !presolve {
        set_option(&mut highs_model, "presolve", "off")?;
    }
    if let Some(t) = settings.time_limit {
        set_option(&mut highs_model, "time_limit", t.max(0.0))?;
    }
    if let Some(t) = settings.threads {
        set_option(&mut highs_model, "threads", t as i32)?;
    }
    match highs_model.try_solve() {
        Err(_) => Ok(None),
        Ok(solved) => Ok(match solved.status() {
            HighsModelStatus::SolveError
            | HighsModelStatus::PresolveError
            | HighsModelStatus::PostsolveError => None,
            _ => Some(solved),
        }),
    }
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

/// Tolerance of [`check_point`]: HiGHS's feasibility tolerances (1e-7 primal, 1e-6 integrality)
/// with room for rounding.
const POINT_TOLERANCE: f64 = 1e-5;

/// Checks a solver's point against the model: bounds, integrality, every row, and the
/// reported objective. A failure means the solver's answer cannot be trusted.
pub(crate) fn check_point(model: &LinearModel, x: &[f64], objective: f64) -> Result<()> {
    let bad = |m: String| {
        Err(Error::Solver(format!(
            "HiGHS returned an inconsistent solution: {m}"
        )))
    };
    if x.len() != model.columns.len() {
        return bad(format!(
            "{} values for {} columns",
            x.len(),
            model.columns.len()
        ));
    }
    for (c, &v) in model.columns.iter().zip(x) {
        if v < c.lower - POINT_TOLERANCE || v > c.upper + POINT_TOLERANCE {
            return bad(format!(
                "{} = {v} is outside [{}, {}]",
                c.name, c.lower, c.upper
            ));
        }
        if c.integer && (v - v.round()).abs() > POINT_TOLERANCE {
            return bad(format!("{} = {v} is not integer", c.name));
        }
    }
    for row in &model.rows {
        let lhs: f64 = row.terms.iter().map(|&(c, a)| a * x[c.0]).sum();
        let scale = POINT_TOLERANCE * row.rhs.abs().max(1.0);
        let ok = match row.sense {
            Sense::Le => lhs <= row.rhs + scale,
            Sense::Ge => lhs >= row.rhs - scale,
            Sense::Eq => (lhs - row.rhs).abs() <= scale,
        };
        if !ok {
            return bad(format!(
                "row {} is violated: {lhs} vs {}",
                row.name, row.rhs
            ));
        }
    }
    let value = model.objective.eval(x);
    if (value - objective).abs() > POINT_TOLERANCE * value.abs().max(1.0) {
        return bad(format!("its objective is {value}, reported {objective}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::model::linear::{LinExpr, LinearModel};

    fn model() -> LinearModel {
        let mut m = LinearModel::new("t");
        let x = m.column("x".into(), 0.0, 1.0, true);
        let y = m.column("y".into(), 0.0, 1.0, true);
        let mut row = LinExpr::new();
        row.add(x, 1.0).add(y, 1.0);
        m.row("one".into(), row, Sense::Ge, 1.0);
        let mut obj = LinExpr::new();
        obj.add(x, 2.0).add(y, 3.0);
        m.set_objective(obj);
        m
    }

    #[test]
    fn check_point_accepts_a_consistent_point() {
        assert!(check_point(&model(), &[1.0, 0.0], 2.0).is_ok());
        let solved = solve(
            &model(),
            &MilpSettings {
                time_limit: None,
                threads: None,
            },
        )
        .unwrap();
        assert_eq!(
            (solved.status, solved.objective),
            (MilpStatus::Optimal, Some(2.0))
        );
    }

    #[test]
    fn check_point_rejects_each_inconsistency() {
        let m = model();
        for (x, obj, needle) in [
            (vec![1.0, 0.0], 3.0, "objective"),
            (vec![0.0, 0.0], 0.0, "row one"),
            (vec![0.5, 0.5], 2.5, "not integer"),
            (vec![2.0, 0.0], 4.0, "outside"),
        ] {
            let e = check_point(&m, &x, obj).unwrap_err().to_string();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
