//! The LP of the branch and cut ([`super::branch_cut`]): the tour model's relaxation kept in
//! one HiGHS instance across nodes, so each re-solve starts from the last basis.
//!
//! On a large model the LP holds a core of the columns only (each terminal's cheapest ones
//! and the incumbent's) and the rest are priced: with the row duals `y` of a core optimum,
//! a column outside has reduced cost `c_j - a_j y`, and those below zero enter ([`Lp::price`]).
//! For any `y` from a core optimum, `z_core + sum_{j outside} min(0, rc_j) u_j` is a lower
//! bound on the whole LP (Lagrangian duality), so the core's bounds are used only after that
//! correction. This is the pricing of exact TSP codes (Applegate, Bixby, Chvátal and Cook,
//! "The Traveling Salesman Problem: A Computational Study", 2006, ch. 12): on a complete graph
//! the core has `O(n)` columns instead of `O(n^2)`, and the cut rows are as much sparser.

use crate::error::{Error, Result};
use crate::planning::model::linear::Sense;
use crate::planning::model::tour::TourModel;
use crate::planning::reduction::terminal_graph::TerminalGraph;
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
    /// Whether each column is in the core (the only columns the HiGHS LP holds).
    pub(super) in_core: Vec<bool>,
    /// HiGHS's handle of each row, in the order of `rows`.
    row_handles: Vec<highs::Row>,
    /// The cut (index into the search's cut list) each row is, if it is one: only those
    /// are purged.
    pub(super) cut_of: Vec<Option<usize>>,
    /// Consecutive optimal solves in which each row's dual was zero.
    age: Vec<u32>,
    /// The pieces whose columns are not fixed at zero, as `(a, b, column)` (see
    /// [`Lp::live_pieces`]); `None` after a column is fixed.
    live: Option<std::rc::Rc<Vec<(usize, usize, usize)>>>,
}

/// What pricing the columns outside the core found at a core optimum.
pub(super) struct Pricing {
    /// Columns that entered the core (reduced cost below `-PRICING_TOLERANCE`).
    pub(super) entered: usize,
    /// A lower bound on the whole LP: the core optimum plus `min(0, rc_j) u_j` of every
    /// column outside (equal to it once nothing enters, up to the tolerance).
    pub(super) bound: f64,
    /// Reduced cost of every column (HiGHS's for the core, priced for the rest).
    pub(super) reduced: Vec<f64>,
}

/// A column outside the core enters when its reduced cost is below minus this (HiGHS's dual
/// feasibility tolerance); those between it and zero only lower [`Pricing::bound`].
const PRICING_TOLERANCE: f64 = 1e-7;
/// Columns entering the core per pricing at most (the most negative first).
const ENTERING_PER_PRICING: usize = 200;

pub(super) enum LpResult {
    Infeasible,
    /// The time limit ended the solve first.
    TimedOut,
    /// The optimum, its point and its reduced costs (zero for columns left out).
    Optimal {
        objective: f64,
        x: Vec<f64>,
        reduced: Vec<f64>,
        /// Row duals, in the order of [`Lp::rows`].
        duals: Vec<f64>,
    },
}

/// The columns the LP starts with on a large model: each terminal's `per_terminal` cheapest
/// by the objective and the incumbent's; `None` (every column) when the model has at most
/// four times that many, or without `per_terminal`.
pub(super) fn core_columns(
    tg: &TerminalGraph,
    tour: &TourModel,
    costs: &[f64],
    incumbent: Option<&[f64]>,
    per_terminal: Option<usize>,
) -> Option<Vec<bool>> {
    let n = tg.nodes.len();
    let columns = &tour.model.columns;
    let open = columns.iter().filter(|c| c.upper > 0.0).count();
    let per_terminal = per_terminal.filter(|k| open > 4 * k * n)?;
    let mut at: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (p, col) in tg.pieces.iter().zip(&tour.piece_cols) {
        if let Some(c) = col.filter(|c| columns[c.0].upper > 0.0) {
            at[p.a].push(c.0);
            at[p.b].push(c.0);
        }
    }
    let mut core = vec![false; columns.len()];
    for list in &mut at {
        list.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
        for &j in list.iter().take(per_terminal) {
            core[j] = true;
        }
    }
    for (j, _) in incumbent
        .into_iter()
        .flatten()
        .enumerate()
        .filter(|x| *x.1 > 0.0)
    {
        core[j] = true;
    }
    Some(core)
}

impl Lp {
    /// The LP of `tour`, holding the columns of `core` (every column without one).
    pub(super) fn new(
        tour: &TourModel,
        threads: Option<u32>,
        deadline: Option<Instant>,
        core: Option<Vec<bool>>,
    ) -> Result<Lp> {
        let m = &tour.model;
        // Rows named `subtour_i` and `comb_i` are cut `i` of the list the model was compiled with.
        let cut_of = m
            .rows
            .iter()
            .map(|row| {
                let (kind, index) = row.name.rsplit_once('_')?;
                matches!(kind, "subtour" | "comb").then(|| index.parse().ok())?
            })
            .collect::<Vec<Option<usize>>>();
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
            in_core: core.unwrap_or_else(|| vec![true; m.columns.len()]),
            row_handles: Vec::new(),
            age: vec![0; cut_of.len()],
            cut_of,
            live: None,
        };
        // A column outside the core is at zero: one that cannot be is in it.
        for j in 0..lp.costs.len() {
            if lp.lower[j] > 0.0 {
                lp.in_core[j] = true;
            }
        }
        lp.rebuild()?;
        Ok(lp)
    }

    /// Whether column `j` is fixed at zero for the whole search.
    fn fixed_at_zero(&self, j: usize) -> bool {
        self.lower[j] == 0.0 && self.upper[j] == 0.0
    }

    /// Builds the HiGHS LP from the core columns not fixed at zero and every row (whose terms
    /// on columns fixed at zero are dropped for good).
    pub(super) fn rebuild(&mut self) -> Result<()> {
        let mut problem = highs::RowProblem::default();
        self.local = vec![None; self.costs.len()];
        self.active.clear();
        for j in 0..self.costs.len() {
            if self.fixed_at_zero(j) || !self.in_core[j] {
                continue;
            }
            self.local[j] = Some(problem.add_column(self.costs[j], self.lower[j]..=self.upper[j]));
            self.active.push(j);
        }
        let (lower, upper) = (&self.lower, &self.upper);
        for (terms, _, _) in &mut self.rows {
            terms.retain(|&(c, _)| !(lower[c] == 0.0 && upper[c] == 0.0));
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
        self.row_handles.clear();
        for (terms, lo, hi) in &self.rows {
            let local: Vec<(highs::Col, f64)> = terms
                .iter()
                .filter_map(|&(c, a)| self.local[c].map(|col| (col, a)))
                .collect();
            let row = model
                .try_add_row(*lo..=*hi, local)
                .map_err(|e| Error::Solver(format!("adding a row to the HiGHS LP: {e:?}")))?;
            self.row_handles.push(row);
        }
        self.model = Some(model);
        self.changed.clear();
        self.node_fixes.clear();
        Ok(())
    }

    /// Whether some column is outside the core and not fixed at zero.
    pub(super) fn has_outside(&self) -> bool {
        (0..self.costs.len()).any(|j| !self.in_core[j] && !self.fixed_at_zero(j))
    }

    /// Reduced cost `c_j - a_j y` of every column at the row duals `duals`.
    fn reduced_costs(&self, duals: &[f64]) -> Vec<f64> {
        let mut rc = self.costs.clone();
        for ((terms, _, _), &y) in self.rows.iter().zip(duals) {
            if y != 0.0 {
                for &(j, a) in terms {
                    rc[j] -= a * y;
                }
            }
        }
        rc
    }

    /// Prices the columns outside the core at a core optimum (`objective`, `reduced` and
    /// `duals` of [`LpResult::Optimal`]) and brings those of negative reduced cost in (at most
    /// [`ENTERING_PER_PRICING`], the most negative first).
    pub(super) fn price(
        &mut self,
        objective: f64,
        reduced: &[f64],
        duals: &[f64],
    ) -> Result<Pricing> {
        let mut rc = self.reduced_costs(duals);
        let bound = objective + self.outside_correction(&rc);
        let mut entering: Vec<(f64, usize)> = Vec::new();
        for j in 0..rc.len() {
            if self.in_core[j] {
                rc[j] = reduced[j];
            } else if !self.fixed_at_zero(j) && rc[j] < -PRICING_TOLERANCE {
                entering.push((rc[j], j));
            }
        }
        entering.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        entering.truncate(ENTERING_PER_PRICING);
        let js: Vec<usize> = entering.into_iter().map(|(_, j)| j).collect();
        self.enter(&js)?;
        Ok(Pricing {
            entered: js.len(),
            bound,
            reduced: rc,
        })
    }

    /// The Lagrangian bound of a core optimum, without pricing anything in.
    pub(super) fn corrected_bound(&self, objective: f64, duals: &[f64]) -> f64 {
        if !self.has_outside() {
            return objective;
        }
        objective + self.outside_correction(&self.reduced_costs(duals))
    }

    /// `sum min(0, rc_j) u_j` over the open columns outside the core: what they could lower
    /// the core's objective by, at most (the Lagrangian correction of a core bound).
    fn outside_correction(&self, rc: &[f64]) -> f64 {
        (0..rc.len())
            .filter(|&j| !self.in_core[j] && !self.fixed_at_zero(j))
            .map(|j| rc[j].min(0.0) * self.upper[j])
            .sum()
    }

    /// Brings every column outside the core in; whether there was one.
    pub(super) fn enter_all(&mut self) -> Result<bool> {
        let js: Vec<usize> = (0..self.costs.len())
            .filter(|&j| !self.in_core[j] && !self.fixed_at_zero(j))
            .collect();
        self.enter(&js)?;
        Ok(!js.is_empty())
    }

    /// Adds columns `js` (outside the core) to the core and to the HiGHS LP, with their
    /// coefficients in every row; the basis is kept (new columns start at their lower bound).
    fn enter(&mut self, js: &[usize]) -> Result<()> {
        if js.is_empty() {
            return Ok(());
        }
        let mut slot = vec![usize::MAX; self.costs.len()];
        for (k, &j) in js.iter().enumerate() {
            slot[j] = k;
        }
        let mut factors: Vec<Vec<(highs::Row, f64)>> = vec![Vec::new(); js.len()];
        for ((terms, _, _), &row) in self.rows.iter().zip(&self.row_handles) {
            for &(j, a) in terms {
                if slot[j] != usize::MAX {
                    factors[slot[j]].push((row, a));
                }
            }
        }
        for (&j, f) in js.iter().zip(factors) {
            let (cost, lo, hi) = (self.costs[j], self.lower[j], self.upper[j]);
            let col = self
                .model()
                .try_add_column(cost, lo..=hi, f)
                .map_err(|e| Error::Solver(format!("adding a column to the HiGHS LP: {e:?}")))?;
            self.local[j] = Some(col);
            self.active.push(j);
            self.in_core[j] = true;
        }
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

    /// The pieces of `tour` whose columns are not fixed at zero, as `(a, b, column)`: the
    /// columns a new row needs terms on.
    pub(super) fn live_pieces(
        &mut self,
        tg: &TerminalGraph,
        tour: &TourModel,
    ) -> std::rc::Rc<Vec<(usize, usize, usize)>> {
        if self.live.is_none() {
            let live = tg
                .pieces
                .iter()
                .zip(&tour.piece_cols)
                .filter_map(|(p, c)| c.map(|c| (p.a, p.b, c.0)))
                .filter(|&(_, _, j)| !self.fixed_at_zero(j))
                .collect();
            self.live = Some(std::rc::Rc::new(live));
        }
        self.live.clone().expect("just set")
    }

    /// Fixes column `j` at `v` for the whole search.
    pub(super) fn fix(&mut self, j: usize, v: f64) {
        self.live = None;
        self.lower[j] = v;
        self.upper[j] = v;
        self.set_col_bounds(j, v, v);
    }

    /// Adds cut `cut`'s row `terms >= rhs`.
    pub(super) fn add_cut_row(&mut self, terms: Vec<(usize, f64)>, rhs: f64, cut: usize) {
        self.add_ranged_row(terms, rhs, f64::INFINITY);
        *self.cut_of.last_mut().expect("just added") = Some(cut);
    }

    /// Cut rows whose dual has been zero for at least `age` optimal solves in a row.
    pub(super) fn aged_cuts(&self, age: u32) -> usize {
        (0..self.rows.len())
            .filter(|&i| self.cut_of[i].is_some() && self.age[i] >= age)
            .count()
    }

    /// Takes the cut rows counted by [`Lp::aged_cuts`] out of the LP (rebuilt without them)
    /// and returns their cuts. Any cut is valid, so bounds stay valid without them; the
    /// search adds one back when it is violated again.
    pub(super) fn purge(&mut self, age: u32) -> Result<Vec<usize>> {
        let mut purged = Vec::new();
        let mut keep = Vec::with_capacity(self.rows.len());
        for i in 0..self.rows.len() {
            match self.cut_of[i] {
                Some(c) if self.age[i] >= age => purged.push(c),
                _ => keep.push(i),
            }
        }
        let rows = std::mem::take(&mut self.rows);
        let mut slots: Vec<Option<LpRow>> = rows.into_iter().map(Some).collect();
        self.rows = keep
            .iter()
            .map(|&i| slots[i].take().expect("kept once"))
            .collect();
        self.cut_of = keep.iter().map(|&i| self.cut_of[i]).collect();
        self.age = vec![0; keep.len()];
        self.rebuild()?;
        Ok(purged)
    }

    /// Adds the row `lo <= terms <= hi` (not a cut: never purged).
    pub(super) fn add_ranged_row(&mut self, terms: Vec<(usize, f64)>, lo: f64, hi: f64) {
        let local: Vec<(highs::Col, f64)> = terms
            .iter()
            .filter_map(|&(c, a)| self.local[c].map(|col| (col, a)))
            .collect();
        let row = self.model().add_row(lo..=hi, local);
        self.row_handles.push(row);
        self.rows.push((terms, lo, hi));
        self.cut_of.push(None);
        self.age.push(0);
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
                    duals: vec![0.0; self.rows.len()],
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
                let duals = solution.dual_rows().to_vec();
                for (age, y) in self.age.iter_mut().zip(&duals) {
                    *age = if y.abs() <= 1e-12 { *age + 1 } else { 0 };
                }
                LpResult::Optimal {
                    objective: solved.objective_value(),
                    x,
                    reduced,
                    duals,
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
