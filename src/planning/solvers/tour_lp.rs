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

use super::cut_sets::CutSets;
use super::highs_rows::{self, LocalRow};
use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::planning::cuts::Cut;
use crate::planning::highs_lp::quiet_lp;
use crate::planning::model::linear::Sense;
use crate::planning::model::tour::{cut_rhs, TourModel};
use crate::planning::reduction::terminal_graph::TerminalGraph;
use highs::HighsModelStatus;

/// A value within this of an integer counts as integral (tight, so that rounding an
/// integral LP point cannot move a cap row by more than rounding noise).
pub(super) const INTEGRALITY: f64 = 1e-9;

/// A row of the LP: terms on columns, lower and upper bound.
pub(super) type LpRow = (Vec<(usize, f64)>, f64, f64);

/// A row that is a cut: its index in the search's cut list and its sets.
#[derive(Debug, Clone)]
pub(super) struct CutRow {
    pub(super) cut: usize,
    pub(super) sets: CutSets,
}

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
    /// The LP's column (HiGHS's index) of each column, if it is in the LP.
    pub(super) local: Vec<Option<usize>>,
    /// The column of each LP column.
    pub(super) active: Vec<usize>,
    /// Columns whose bounds the current node changed, and how.
    pub(super) changed: Vec<usize>,
    pub(super) node_fixes: Vec<(usize, f64, f64)>,
    /// When the whole search must stop: no LP solve starts after it.
    pub(super) deadline: Until,
    /// Whether each column is in the core (the only columns the HiGHS LP holds).
    pub(super) in_core: Vec<bool>,
    /// How many of `rows` HiGHS holds (the first ones, in order: a row's HiGHS index is its
    /// position); the others are added at the next solve, all in one call.
    pub(super) in_highs: usize,
    /// The cut each row is, if it is one: only those are deleted when slack. A cut row's terms
    /// are on the core's columns only; its sets give the others' coefficients.
    pub(super) cut_of: Vec<Option<CutRow>>,
    /// Consecutive optimal solves in which each row's dual was zero.
    pub(super) age: Vec<u32>,
    /// Whether HiGHS solves without scaling and at its tightest feasibility tolerance
    /// ([`Lp::set_strict`]).
    strict: bool,
    /// The terminals `(a, b)` of each column's piece.
    pub(super) ends: Vec<(usize, usize)>,
    /// The columns at each terminal.
    pub(super) incident: Vec<Vec<usize>>,
    /// The core's columns at each terminal (a cut's row has terms on those only: scanning
    /// every column at a terminal made adding a cut on a large complete graph cost more than
    /// solving the LP).
    pub(super) core_incident: Vec<Vec<usize>>,
    /// Terminals of the terminal graph.
    terminals: usize,
}

pub(super) enum LpResult {
    /// Infeasible, with HiGHS's dual ray (a Farkas certificate, by row) if it gave one.
    Infeasible { ray: Option<Vec<f64>> },
    /// The time limit ended the solve first.
    TimedOut,
    /// A bounded solve ([`Lp::solve_bounded`]) ended before an answer: where its iteration
    /// limit left it, if it did (not at an answer HiGHS could not reach).
    Stopped(Option<Partial>),
    /// The optimum, its point and its reduced costs (zero for columns left out).
    Optimal {
        objective: f64,
        x: Vec<f64>,
        reduced: Vec<f64>,
        /// Row duals, in the order of [`Lp::rows`].
        duals: Vec<f64>,
    },
}

/// Where a bounded solve's iteration limit left the dual simplex.
#[derive(Debug, Clone)]
pub(super) struct Partial {
    /// The objective of its last basis's point (the dual simplex's bound so far, in floating
    /// point and before the columns outside the core are priced): an estimate, not a bound.
    pub(super) estimate: f64,
    /// The row duals of that basis: any duals bound the LP from below through
    /// [`Lp::safe_bound`], and these near `estimate`.
    pub(super) duals: Vec<f64>,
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
    /// The LP of `tour` with a row for each of the `cuts` marked `in_lp` (one flag a cut),
    /// holding the columns of `core` (every column without one).
    pub(super) fn new(
        tg: &TerminalGraph,
        tour: &TourModel,
        cuts: &[Cut],
        in_lp: &[bool],
        threads: Option<u32>,
        deadline: Until,
        core: Option<Vec<bool>>,
    ) -> Result<Lp> {
        let m = &tour.model;
        let mut ends = vec![(0, 0); m.columns.len()];
        let mut incident = vec![Vec::new(); tg.nodes.len()];
        for (p, col) in tg.pieces.iter().zip(&tour.piece_cols) {
            if let Some(c) = col {
                ends[c.0] = (p.a, p.b);
                incident[p.a].push(c.0);
                if p.b != p.a {
                    incident[p.b].push(c.0);
                }
            }
        }
        let mut lp = Lp {
            costs: m.dense_objective(),
            lower: m.columns.iter().map(|c| c.lower).collect(),
            upper: m.columns.iter().map(|c| c.upper).collect(),
            rows: Vec::new(),
            threads,
            model: None,
            local: Vec::new(),
            active: Vec::new(),
            changed: Vec::new(),
            node_fixes: Vec::new(),
            deadline,
            in_core: core.unwrap_or_else(|| vec![true; m.columns.len()]),
            in_highs: 0,
            cut_of: Vec::new(),
            age: Vec::new(),
            strict: false,
            ends,
            incident,
            core_incident: vec![Vec::new(); tg.nodes.len()],
            terminals: tg.nodes.len(),
        };
        // A column outside the core is at zero: one that cannot be is in it.
        for j in 0..lp.costs.len() {
            if lp.lower[j] > 0.0 {
                lp.in_core[j] = true;
            }
        }
        for j in 0..lp.costs.len() {
            if lp.in_core[j] {
                lp.add_core_incidence(j);
            }
        }
        // The cuts' rows go before the caps (where the model compiled with them had them).
        let caps_from = m
            .rows
            .iter()
            .position(|r| r.name.starts_with("cap_"))
            .unwrap_or(m.rows.len());
        for (i, row) in m.rows.iter().enumerate() {
            if i == caps_from {
                lp.push_cut_rows(tg, cuts, in_lp);
            }
            let terms = row.terms.iter().map(|&(c, a)| (c.0, a)).collect();
            let (lo, hi) = match row.sense {
                Sense::Le => (f64::NEG_INFINITY, row.rhs),
                Sense::Ge => (row.rhs, f64::INFINITY),
                Sense::Eq => (row.rhs, row.rhs),
            };
            lp.rows.push((terms, lo, hi));
            lp.cut_of.push(None);
            lp.age.push(0);
        }
        if caps_from == m.rows.len() {
            lp.push_cut_rows(tg, cuts, in_lp);
        }
        lp.rebuild()?;
        Ok(lp)
    }

    /// Appends the rows of the `cuts` marked `in_lp` to `rows`.
    fn push_cut_rows(&mut self, tg: &TerminalGraph, cuts: &[Cut], in_lp: &[bool]) {
        assert_eq!(cuts.len(), in_lp.len(), "one flag a cut");
        for (k, (cut, _)) in cuts.iter().zip(in_lp).enumerate().filter(|(_, c)| *c.1) {
            self.push_cut_row(tg, cut, k);
        }
    }

    /// Appends cut `index`'s row to `rows` (not to HiGHS), with terms on the core's columns.
    fn push_cut_row(&mut self, tg: &TerminalGraph, cut: &Cut, index: usize) {
        let sets = CutSets::new(cut, self.terminals);
        let terms = sets.terms(&self.core_incident, &self.ends, |j| !self.fixed_at_zero(j));
        self.rows.push((terms, cut_rhs(tg, cut), f64::INFINITY));
        self.cut_of.push(Some(CutRow { cut: index, sets }));
        self.age.push(0);
    }

    /// Lists core column `j` at its terminals.
    pub(super) fn add_core_incidence(&mut self, j: usize) {
        let (a, b) = self.ends[j];
        self.core_incident[a].push(j);
        if b != a {
            self.core_incident[b].push(j);
        }
    }

    /// Whether column `j` is fixed at zero for the whole search.
    pub(super) fn fixed_at_zero(&self, j: usize) -> bool {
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
            let col = problem.add_column(self.costs[j], self.lower[j]..=self.upper[j]);
            self.local[j] = Some(col.index());
            self.active.push(j);
        }
        let (lower, upper) = (&self.lower, &self.upper);
        for (terms, _, _) in &mut self.rows {
            terms.retain(|&(c, _)| !(lower[c] == 0.0 && upper[c] == 0.0));
        }
        let mut model = quiet_lp(problem, "the HiGHS LP")?;
        if let Some(t) = self.threads {
            model
                .try_set_option("threads", t as i32)
                .map_err(|e| Error::Solver(format!("setting HiGHS threads: {e:?}")))?;
        }
        if self.strict {
            set_strictness(&mut model, true)?;
        }
        self.model = Some(model);
        self.in_highs = 0;
        self.flush_rows()?;
        self.changed.clear();
        self.node_fixes.clear();
        Ok(())
    }

    /// Whether HiGHS solves without scaling and at its tightest primal feasibility tolerance.
    /// HiGHS checks feasibility on its scaled LP: an LP infeasible by a little (a cap just
    /// below the only walk's length) can come back optimal, with an integral point that breaks
    /// a row by more than rounding. Solved strictly, it is decided.
    pub(super) fn strict(&self) -> bool {
        self.strict
    }

    /// Solves strictly from now on, or as usual (see [`Lp::strict`]).
    pub(super) fn set_strict(&mut self, strict: bool) -> Result<()> {
        if self.strict != strict {
            self.strict = strict;
            set_strictness(self.model(), strict)?;
        }
        Ok(())
    }

    /// Whether some column is outside the core and not fixed at zero.
    pub(super) fn has_outside(&self) -> bool {
        (0..self.costs.len()).any(|j| !self.in_core[j] && !self.fixed_at_zero(j))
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
            highs_rows::change_column_bounds(self.model(), col, lo, hi)
                .expect("HiGHS changes the bounds of a column it holds");
        }
    }

    /// Adds the rows HiGHS does not hold yet, in one call.
    pub(super) fn flush_rows(&mut self) -> Result<()> {
        if self.in_highs == self.rows.len() {
            return Ok(());
        }
        let pending: Vec<LocalRow> = self.rows[self.in_highs..]
            .iter()
            .map(|(terms, lo, hi)| {
                let local = terms
                    .iter()
                    .filter_map(|&(c, a)| self.local[c].map(|col| (col, a)))
                    .collect();
                (local, *lo, *hi)
            })
            .collect();
        let model = self.model.as_mut().expect("the LP is kept between solves");
        highs_rows::add_rows(model, &pending)?;
        self.in_highs = self.rows.len();
        Ok(())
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

    /// Adds the row of `cut`, cut `index` of the search's list.
    /// HiGHS gets it at the next solve ([`Lp::flush_rows`]).
    pub(super) fn add_cut(&mut self, tg: &TerminalGraph, cut: &Cut, index: usize) {
        self.push_cut_row(tg, cut, index);
    }

    /// Adds the row `lo <= terms <= hi` (not a cut: never deleted); HiGHS gets it at the
    /// next solve.
    pub(super) fn add_ranged_row(&mut self, terms: Vec<(usize, f64)>, lo: f64, hi: f64) {
        self.rows.push((terms, lo, hi));
        self.cut_of.push(None);
        self.age.push(0);
    }

    /// Bytes the LP holds, estimated: its rows (terms and cut sets) and arrays by column, and
    /// HiGHS's copy. HiGHS holds its matrix by column, by row and partitioned (12 bytes a term
    /// each, and as much again while it checks the model), and its LU factor reserves about
    /// 236 bytes a term of the basis matrix (`HFactor::setupGeneral`: 1 + 2 + 2/3 + 6 + 6 + 4
    /// entries for the basis, the Markowitz copies, L, U and the updates), bounded by the
    /// terms of the whole matrix; and about 50 numbers a row and a column for the simplex.
    pub(super) fn bytes(&self) -> u64 {
        let mut terms = 0;
        let mut in_highs = 0;
        for ((row, _, _), cut) in self.rows.iter().zip(&self.cut_of) {
            terms += row.len();
            in_highs += match cut {
                Some(_) => row.len(),
                None => row.iter().filter(|t| self.local[t.0].is_some()).count(),
            };
        }
        let sets: usize = self.cut_of.iter().flatten().map(|c| c.sets.bytes()).sum();
        let rows = self.rows.len();
        let own = 16 * terms + sets + 96 * rows + 96 * self.costs.len();
        let highs = (60 + 236) * in_highs + 50 * 8 * (rows + self.active.len());
        (own + highs) as u64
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
        let out_of_time = || deadline.passed();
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

    /// [`Lp::solve`] within `iterations` simplex iterations: a solve the limit stops (or that
    /// ends neither optimal nor infeasible) is [`LpResult::Stopped`], not repeated.
    pub(super) fn solve_bounded(&mut self, iterations: u32) -> Result<LpResult> {
        if self.deadline.passed() {
            return Ok(LpResult::TimedOut);
        }
        highs_rows::limit_iterations(self.model(), Some(iterations))?;
        let solved = self.solve_once()?;
        highs_rows::limit_iterations(self.model(), None)?;
        Ok(solved.unwrap_or(LpResult::Stopped(None)))
    }

    /// One HiGHS run on the LP as it stands; `None` when it ends neither optimal, infeasible,
    /// nor at a limit.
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
                LpResult::Infeasible { ray: None }
            }));
        }
        // HiGHS stops at the deadline too: one LP of a 2,392-city root takes seconds.
        self.flush_rows()?;
        let left = self.deadline.at().map(|at| {
            at.saturating_duration_since(std::time::Instant::now())
                .as_secs_f64()
        });
        highs_rows::limit_next_run(self.model(), left)?;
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
            HighsModelStatus::Infeasible => LpResult::Infeasible {
                ray: dual_ray(&solved, self.rows.len()),
            },
            HighsModelStatus::ReachedTimeLimit => LpResult::TimedOut,
            HighsModelStatus::ReachedIterationLimit => {
                let solution = solved.get_solution();
                let estimate = self
                    .active
                    .iter()
                    .zip(solution.columns())
                    .map(|(&j, v)| self.costs[j] * v)
                    .sum();
                LpResult::Stopped(Some(Partial {
                    estimate,
                    duals: solution.dual_rows().to_vec(),
                }))
            }
            _ => {
                self.model = Some(highs::Model::from(solved));
                return Ok(None);
            }
        };
        self.model = Some(highs::Model::from(solved));
        Ok(Some(result))
    }
}

/// The dual ray HiGHS keeps for an infeasible LP of `rows` rows (a Farkas certificate: the
/// Lagrangian bound grows without limit along it), if it has one.
fn dual_ray(solved: &highs::SolvedModel, rows: usize) -> Option<Vec<f64>> {
    let mut has_ray: highs_sys::HighsInt = 0;
    let mut ray = vec![0.0; rows];
    // SAFETY: the pointer is the live HiGHS instance of `solved`; `ray` holds one value a row
    // of it, as Highs_getDualRay writes.
    let status =
        unsafe { highs_sys::Highs_getDualRay(solved.as_ptr(), &mut has_ray, ray.as_mut_ptr()) };
    (status == 0 && has_ray != 0 && ray.iter().all(|v| v.is_finite())).then_some(ray)
}

/// HiGHS's scaling and primal feasibility tolerance: off and `1e-10` when `strict`, its
/// defaults otherwise.
fn set_strictness(model: &mut highs::Model, strict: bool) -> Result<()> {
    let (scale, tolerance) = if strict { (0, 1e-10) } else { (2, 1e-7) };
    model
        .try_set_option("simplex_scale_strategy", scale)
        .and_then(|_| model.try_set_option("primal_feasibility_tolerance", tolerance))
        .map_err(|e| Error::Solver(format!("setting HiGHS's strictness: {e:?}")))
}
