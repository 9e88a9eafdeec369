//! Pricing for the branch and cut's LP ([`super::tour_lp`]): the reduced costs of the columns
//! outside the core at a core optimum, the Lagrangian bound they give, and bringing the
//! columns of negative reduced cost into the core (Applegate, Bixby, Chvátal and Cook, "The
//! Traveling Salesman Problem: A Computational Study", 2006, ch. 12).

use super::tour_lp::{CutRow, Lp};
use crate::error::Result;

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

impl Lp {
    /// Reduced cost `c_j - a_j y` of every column at the row duals `duals` (for columns fixed
    /// at zero, `c_j` less the rows that still have terms on them).
    pub(super) fn reduced_costs(&self, duals: &[f64]) -> Vec<f64> {
        let mut rc = self.costs.clone();
        for (((terms, _, _), cut), &y) in self.rows.iter().zip(&self.cut_of).zip(duals) {
            if y == 0.0 {
                continue;
            }
            for &(j, a) in terms {
                rc[j] -= a * y;
            }
            // A cut row's terms are on the core: the columns outside from its sets.
            if let Some(CutRow { sets, .. }) = cut {
                let outside = |j: usize| !self.in_core[j] && !self.fixed_at_zero(j);
                sets.for_each_crossing(&self.incident, &self.ends, outside, |j, w| rc[j] -= w * y);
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
        // Every row in HiGHS first: a row's HiGHS index is then its position.
        self.flush_rows()?;
        let mut factors: Vec<Vec<(usize, f64)>> = vec![Vec::new(); js.len()];
        let rows = self.rows.iter_mut().zip(&self.cut_of).enumerate();
        for (row, ((terms, _, _), cut)) in rows {
            match cut {
                // The entering columns' terms, from the cut's sets (kept in column order).
                Some(CutRow { sets, .. }) => {
                    let before = terms.len();
                    for (k, &j) in js.iter().enumerate() {
                        let (a, b) = self.ends[j];
                        let c = sets.coefficient(a, b);
                        if c != 0.0 {
                            factors[k].push((row, c));
                            terms.push((j, c));
                        }
                    }
                    if terms.len() > before {
                        terms.sort_unstable_by_key(|t| t.0);
                    }
                }
                None => {
                    for &(j, a) in terms.iter() {
                        if slot[j] != usize::MAX {
                            factors[slot[j]].push((row, a));
                        }
                    }
                }
            }
        }
        for (&j, f) in js.iter().zip(factors) {
            let (cost, lo, hi) = (self.costs[j], self.lower[j], self.upper[j]);
            let col = super::highs_rows::add_column(self.model(), cost, (lo, hi), &f)?;
            self.local[j] = Some(col);
            self.active.push(j);
            self.in_core[j] = true;
            self.add_core_incidence(j);
        }
        Ok(())
    }
}
