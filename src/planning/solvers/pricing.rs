//! Pricing for the branch and cut's LP ([`super::tour_lp`]): the reduced costs of the columns
//! outside the core at a core optimum, the Lagrangian bound they give, and bringing the
//! columns of negative reduced cost into the core (Applegate, Bixby, Chvátal and Cook, "The
//! Traveling Salesman Problem: A Computational Study", 2006, ch. 12).

use super::cut_sets::CutSets;
use super::tour_lp::{CutRow, Lp};
use crate::error::Result;

/// What pricing the columns outside the core found at a core optimum.
pub(super) struct Pricing {
    /// Columns that entered the core (reduced cost below `-PRICING_TOLERANCE`).
    pub(super) entered: usize,
    /// A lower bound on the whole LP: the core optimum plus `min(0, rc_j) u_j` of every
    /// column outside (equal to it once nothing enters, up to the tolerance).
    pub(super) bound: f64,
    /// Reduced cost of every column: HiGHS's for the core, priced for the rest (a lower bound
    /// above zero for those screened out, [`Lp::screened_reduced_costs`]).
    pub(super) reduced: Vec<f64>,
}

/// A column outside the core enters when its reduced cost is below minus this (HiGHS's dual
/// feasibility tolerance); those between it and zero only lower [`Pricing::bound`].
const PRICING_TOLERANCE: f64 = 1e-7;
/// Columns entering the core per pricing at most (the most negative first).
const ENTERING_PER_PRICING: usize = 200;

/// A column outside the core whose screening bound is below this times the size of its terms
/// gets its reduced cost computed exactly (far above the rounding error of either sum).
const SCREENING_MARGIN: f64 = 1e-9;

impl Lp {
    /// Reduced cost `c_j - a_j y` of every column at the row duals `duals` (for columns fixed
    /// at zero, `c_j` less the rows that still have terms on them).
    pub(super) fn reduced_costs(&self, duals: &[f64]) -> Vec<f64> {
        let mut rc = self.costs.clone();
        for (terms, cut, y) in self.dual_rows(duals) {
            for &(j, a) in terms {
                rc[j] -= a * y;
            }
            // A cut row's terms are on the core: the columns outside from its sets.
            if let Some(sets) = cut {
                let outside = |j: usize| !self.in_core[j] && !self.fixed_at_zero(j);
                sets.for_each_crossing(&self.incident, &self.ends, outside, |j, w| rc[j] -= w * y);
            }
        }
        rc
    }

    /// Each row whose dual in `duals` is not zero, in order: its terms, its sets if it is a
    /// cut, and its dual.
    fn dual_rows<'s>(
        &'s self,
        duals: &'s [f64],
    ) -> impl Iterator<Item = (&'s [(usize, f64)], Option<&'s CutSets>, f64)> + 's {
        self.rows
            .iter()
            .zip(&self.cut_of)
            .zip(duals)
            .filter(|(_, &y)| y != 0.0)
            .map(|(((terms, _, _), cut), &y)| {
                (terms.as_slice(), cut.as_ref().map(|c: &CutRow| &c.sets), y)
            })
    }

    /// [`Lp::reduced_costs`] where it matters for pricing, in a fraction of the time: exact
    /// (the same sums in the same order) for the core's columns and for every column outside
    /// whose reduced cost may be below zero, and for the other columns outside a lower bound
    /// on it that is above zero. A piece `(a, b)` crosses a set only with one end on its
    /// smaller side, so with `p_v` the duals times the positive weights of the cut sets whose
    /// smaller side holds `v`, `c_j - (model rows) - p_a - p_b` bounds its reduced cost from
    /// below, in `O(1)` a column; only the columns it does not show to be above zero are
    /// summed over the cut rows. Work `O(nonzeros of the model rows + cut sides * columns kept
    /// at each terminal)`, where the exact sums cost `O(cut sides * degree)`.
    pub(super) fn screened_reduced_costs(&self, duals: &[f64]) -> Vec<f64> {
        let n = self.costs.len();
        let mut base = self.costs.clone();
        let mut size: Vec<f64> = self.costs.iter().map(|c| c.abs()).collect();
        let mut potential = vec![0.0; self.incident.len()];
        for (terms, cut, y) in self.dual_rows(duals) {
            for &(j, a) in terms {
                base[j] -= a * y;
                size[j] += (a * y).abs();
            }
            if let Some(sets) = cut {
                sets.add_potential(y, &mut potential);
            }
        }
        let outside = |j: usize| !self.in_core[j] && !self.fixed_at_zero(j);
        let mut exact = vec![false; n];
        let mut exact_incident: Vec<Vec<usize>> = vec![Vec::new(); self.incident.len()];
        for j in (0..n).filter(|&j| outside(j)) {
            let (a, b) = self.ends[j];
            let screen = base[j] - potential[a] - potential[b];
            let scale = size[j] + potential[a] + potential[b];
            if screen < SCREENING_MARGIN * scale.max(1.0) {
                exact[j] = true;
                exact_incident[a].push(j);
                if b != a {
                    exact_incident[b].push(j);
                }
            } else {
                base[j] = screen;
            }
        }
        // The exact sums, row by row as in `reduced_costs`, on the columns the screen kept.
        let mut rc = base;
        for j in (0..n).filter(|&j| exact[j]) {
            rc[j] = self.costs[j];
        }
        for (terms, cut, y) in self.dual_rows(duals) {
            for &(j, a) in terms.iter().filter(|t| exact[t.0]) {
                rc[j] -= a * y;
            }
            if let Some(sets) = cut {
                sets.for_each_crossing(
                    &exact_incident,
                    &self.ends,
                    |_| true,
                    |j, w| {
                        rc[j] -= w * y;
                    },
                );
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
        let mut rc = self.screened_reduced_costs(duals);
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

    /// Sets the reduced costs in `reduced` of the columns outside the core to their exact
    /// values at `duals` ([`Lp::reduced_costs`]), where pricing may have left lower bounds.
    pub(super) fn exact_outside(&self, duals: &[f64], reduced: &mut [f64]) {
        if !self.has_outside() {
            return;
        }
        let exact = self.reduced_costs(duals);
        for (j, r) in reduced.iter_mut().enumerate() {
            if !self.in_core[j] && !self.fixed_at_zero(j) {
                *r = exact[j];
            }
        }
    }

    /// The Lagrangian bound of a core optimum, without pricing anything in.
    pub(super) fn corrected_bound(&self, objective: f64, duals: &[f64]) -> f64 {
        if !self.has_outside() {
            return objective;
        }
        objective + self.outside_correction(&self.screened_reduced_costs(duals))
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

#[cfg(test)]
mod tests {
    use super::super::branch_cut::{branch_and_cut, SearchLimits};
    use super::super::test_tours::{index_order_tour, lp_with, random_tour};
    use super::super::tour_lp::{core_columns, LpResult};
    use crate::planning::model::formulation::StageObjective;
    use crate::planning::model::tour::compile;
    use rand::{Rng, SeedableRng};

    /// On LPs with a small core and the cuts of a solved instance, at their optimal duals
    /// and at random ones of either sign: the screened reduced costs are the exact ones,
    /// bit for bit, wherever those are below zero, on the core and on columns fixed at zero;
    /// elsewhere a lower bound above zero.
    #[test]
    fn screened_reduced_costs_are_exact_where_they_can_be_negative() {
        let (mut screened_out, mut summed) = (0, 0);
        for seed in 0..8 {
            let tg = random_tour(seed, 30, seed % 2 == 0);
            let tour = compile(&tg, StageObjective::Distance, &[], &[]);
            let mut cuts = Vec::new();
            branch_and_cut(&tg, &tour, &mut cuts, None, &SearchLimits::default()).unwrap();
            assert!(!cuts.is_empty(), "seed {seed}: cuts to price");
            let costs = tour.model.dense_objective();
            let first = index_order_tour(&tg);
            let core = core_columns(&tg, &tour, &costs, Some(&first), Some(2));
            let mut lp = lp_with(&tg, &tour, &cuts, &vec![true; cuts.len()], core);
            let Ok(LpResult::Optimal { duals, .. }) = lp.solve() else {
                panic!("seed {seed}: the core LP with the index-order tour is feasible");
            };
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let random: Vec<f64> = duals.iter().map(|_| rng.random_range(-3.0..5.0)).collect();
            for y in [duals, random] {
                let exact = lp.reduced_costs(&y);
                let screened = lp.screened_reduced_costs(&y);
                for (j, (&e, &s)) in exact.iter().zip(&screened).enumerate() {
                    let outside = !lp.in_core[j] && !lp.fixed_at_zero(j);
                    if !outside || e < 0.0 || s == e {
                        assert_eq!(s.to_bits(), e.to_bits(), "seed {seed}, column {j}");
                        summed += usize::from(outside);
                    } else {
                        assert!(s > 0.0 && s <= e + 1e-9, "seed {seed}, column {j}: {s} {e}");
                        screened_out += 1;
                    }
                }
            }
        }
        assert!(screened_out > 0 && summed > 0, "{screened_out} {summed}");
    }
}
