//! The LP of the branch and cut ([`super::branch_cut`]): the tour model's relaxation kept in
//! one HiGHS instance across nodes, so each re-solve starts from the last basis.

use crate::error::{Error, Result};
use crate::planning::model::linear::Sense;
use crate::planning::model::tour::TourModel;
use highs::HighsModelStatus;
use std::time::Instant;

/// A row of the LP: terms on columns, lower and upper bound.
pub(super) type LpRow = (Vec<(usize, f64)>, f64, f64);

/// The LP of the tour model, kept in one HiGHS instance. Columns fixed at zero for the whole
/// search are left out of it when it is rebuilt ([`Lp::compact`]).
pub(super) struct Lp {
    pub(super) costs: Vec<f64>,
    /// Bounds of every column for the whole search.
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
    pub(super) rows: Vec<LpRow>,
    pub(super) threads: Option<u32>,
    pub(super) model: Option<highs::Model>,
    /// The LP's column of each column, if it is in the LP.
    pub(super) local: Vec<Option<highs::Col>>,
    /// The column of each LP column.
    pub(super) active: Vec<usize>,
    /// Columns whose bounds the current node changed, and how.
    pub(super) changed: Vec<usize>,
    pub(super) node_fixes: Vec<(usize, f64, f64)>,
    /// When the whole search must stop: no LP solve starts after it.
    pub(super) deadline: Option<Instant>,
}

pub(super) enum LpResult {
    Infeasible,
    /// The time limit ended the solve first.
    TimedOut,
    /// The optimum, its point and its reduced costs (zero for columns left out).
    Optimal {
        objective: f64,
        x: Vec<f64>,
        reduced: Vec<f64>,
    },
}

impl Lp {
    pub(super) fn new(
        tour: &TourModel,
        threads: Option<u32>,
        deadline: Option<Instant>,
    ) -> Result<Lp> {
        let m = &tour.model;
        let rows = m
            .rows
            .iter()
            .map(|row| {
                let terms = row.terms.iter().map(|&(c, a)| (c.0, a)).collect();
                let (lo, hi) = match row.sense {
                    Sense::Le => (f64::NEG_INFINITY, row.rhs),
                    Sense::Ge => (row.rhs, f64::INFINITY),
                    Sense::Eq => (row.rhs, row.rhs),
                };
                (terms, lo, hi)
            })
            .collect();
        let mut lp = Lp {
            costs: m.dense_objective(),
            lower: m.columns.iter().map(|c| c.lower).collect(),
            upper: m.columns.iter().map(|c| c.upper).collect(),
            rows,
            threads,
            model: None,
            local: Vec::new(),
            active: Vec::new(),
            changed: Vec::new(),
            node_fixes: Vec::new(),
            deadline,
        };
        lp.rebuild()?;
        Ok(lp)
    }

    /// Builds the HiGHS LP from the columns not fixed at zero and every row.
    pub(super) fn rebuild(&mut self) -> Result<()> {
        let mut problem = highs::RowProblem::default();
        self.local = vec![None; self.costs.len()];
        self.active.clear();
        for j in 0..self.costs.len() {
            if self.lower[j] == 0.0 && self.upper[j] == 0.0 {
                continue;
            }
            self.local[j] = Some(problem.add_column(self.costs[j], self.lower[j]..=self.upper[j]));
            self.active.push(j);
        }
        for (terms, lo, hi) in &self.rows {
            let local: Vec<(highs::Col, f64)> = terms
                .iter()
                .filter_map(|&(c, a)| self.local[c].map(|col| (col, a)))
                .collect();
            problem.add_row(*lo..=*hi, local);
        }
        let mut model = problem
            .try_optimise(highs::Sense::Minimise)
            .map_err(|e| Error::Solver(format!("building the HiGHS LP: {e:?}")))?;
        model
            .try_set_option("output_flag", false)
            .and_then(|_| model.try_set_option("presolve", "off"))
            .and_then(|_| model.try_set_option("random_seed", 0))
            .map_err(|e| Error::Solver(format!("setting HiGHS options: {e:?}")))?;
        if let Some(t) = self.threads {
            model
                .try_set_option("threads", t as i32)
                .map_err(|e| Error::Solver(format!("setting HiGHS threads: {e:?}")))?;
        }
        self.model = Some(model);
        self.changed.clear();
        self.node_fixes.clear();
        Ok(())
    }

    /// Rebuilds the LP without the columns fixed at zero, when they are a quarter of it.
    pub(super) fn compact(&mut self) -> Result<()> {
        let zero = self
            .active
            .iter()
            .filter(|&&j| self.lower[j] == 0.0 && self.upper[j] == 0.0)
            .count();
        if 4 * zero >= self.active.len().max(1) {
            self.rebuild()?;
        }
        Ok(())
    }

    pub(super) fn model(&mut self) -> &mut highs::Model {
        self.model.as_mut().expect("the LP is kept between solves")
    }

    pub(super) fn set_col_bounds(&mut self, j: usize, lo: f64, hi: f64) {
        if let Some(col) = self.local[j] {
            self.model().change_column_bounds(col, lo..=hi);
        }
    }

    /// Sets the bounds of a node: the whole search's, changed by its fixes.
    pub(super) fn set_bounds(&mut self, fixes: &[(usize, f64, f64)]) {
        for j in std::mem::take(&mut self.changed) {
            self.set_col_bounds(j, self.lower[j], self.upper[j]);
        }
        for &(j, lo, hi) in fixes {
            self.set_col_bounds(j, lo, hi);
            self.changed.push(j);
        }
        self.node_fixes = fixes.to_vec();
    }

    /// Bounds of column `j` at the current node.
    pub(super) fn node_bounds(&self, j: usize) -> (f64, f64) {
        self.bounds_under(&self.node_fixes, j)
    }

    /// Bounds of column `j` under `fixes` (the last fix of `j` wins).
    pub(super) fn bounds_under(&self, fixes: &[(usize, f64, f64)], j: usize) -> (f64, f64) {
        fixes
            .iter()
            .rev()
            .find(|f| f.0 == j)
            .map_or((self.lower[j], self.upper[j]), |f| (f.1, f.2))
    }

    /// Fixes column `j` at `v` for the whole search.
    pub(super) fn fix(&mut self, j: usize, v: f64) {
        self.lower[j] = v;
        self.upper[j] = v;
        self.set_col_bounds(j, v, v);
    }

    /// Adds the row `terms >= rhs`.
    pub(super) fn add_row(&mut self, terms: Vec<(usize, f64)>, rhs: f64) {
        self.add_ranged_row(terms, rhs, f64::INFINITY);
    }

    pub(super) fn add_ranged_row(&mut self, terms: Vec<(usize, f64)>, lo: f64, hi: f64) {
        let local: Vec<(highs::Col, f64)> = terms
            .iter()
            .filter_map(|&(c, a)| self.local[c].map(|col| (col, a)))
            .collect();
        self.model().add_row(lo..=hi, local);
        self.rows.push((terms, lo, hi));
    }

    /// Whether `x` meets every row within `1e-9` relative, tighter than HiGHS's tolerances.
    pub(super) fn meets_rows(&self, x: &[f64]) -> bool {
        self.rows.iter().all(|(terms, lo, hi)| {
            let lhs: f64 = terms.iter().map(|&(c, a)| a * x[c]).sum();
            let tol = |b: f64| 1e-9 * b.abs().max(1.0);
            lhs >= lo - tol(*lo) && lhs <= hi + tol(*hi)
        })
    }

    /// Solves the LP; a solve that ends neither optimal nor infeasible (HiGHS's `Unknown` after
    /// numerical trouble) is repeated once from a fresh instance, without the old basis.
    pub(super) fn solve(&mut self) -> Result<LpResult> {
        let deadline = self.deadline;
        let out_of_time = || deadline.is_some_and(|d| Instant::now() >= d);
        if out_of_time() {
            return Ok(LpResult::TimedOut);
        }
        match self.solve_once()? {
            Some(r) => Ok(r),
            None if out_of_time() => Ok(LpResult::TimedOut),
            None => {
                self.rebuild()?;
                let fixes = std::mem::take(&mut self.node_fixes);
                self.set_bounds(&fixes);
                self.solve_once()?.ok_or_else(|| {
                    Error::Solver(
                        "HiGHS ended an LP of the branch and cut neither optimal nor infeasible, twice"
                            .into(),
                    )
                })
            }
        }
    }

    pub(super) fn solve_once(&mut self) -> Result<Option<LpResult>> {
        if self.active.is_empty() {
            // HiGHS calls a model without columns empty; the zero point decides it.
            let n = self.costs.len();
            let feasible = self
                .rows
                .iter()
                .all(|(_, lo, hi)| *lo <= 1e-9 && *hi >= -1e-9);
            return Ok(Some(if feasible {
                LpResult::Optimal {
                    objective: 0.0,
                    x: vec![0.0; n],
                    reduced: self.costs.clone(),
                }
            } else {
                LpResult::Infeasible
            }));
        }
        // No HiGHS time limit here: its clock adds up over the runs of one instance. The
        // deadline is checked before each solve; one LP of the search takes a fraction of a
        // second.
        let model = self.model.take().expect("the LP is kept between solves");
        let solved = model
            .try_solve()
            .map_err(|e| Error::Solver(format!("HiGHS LP: {e:?}")))?;
        let result = match solved.status() {
            HighsModelStatus::Optimal => {
                let solution = solved.get_solution();
                let n = self.costs.len();
                let (mut x, mut reduced) = (vec![0.0; n], vec![0.0; n]);
                for (i, &j) in self.active.iter().enumerate() {
                    x[j] = solution.columns()[i];
                    reduced[j] = solution.dual_columns()[i];
                }
                LpResult::Optimal {
                    objective: solved.objective_value(),
                    x,
                    reduced,
                }
            }
            HighsModelStatus::Infeasible => LpResult::Infeasible,
            _ => {
                self.model = Some(highs::Model::from(solved));
                return Ok(None);
            }
        };
        self.model = Some(highs::Model::from(solved));
        Ok(Some(result))
    }
}
