//! Cut rows leaving the branch and cut's LP ([`super::tour_lp::Lp`]): those slack for long,
//! deleted in place before a solve. Any cut is valid, so bounds stay valid without them; the
//! search adds one back when it is violated again.

use super::highs_rows;
use super::tour_lp::Lp;
use crate::error::Result;

impl Lp {
    /// Cut rows whose dual has been zero for at least `age` optimal solves in a row.
    pub(super) fn aged_cuts(&self, age: u32) -> usize {
        (0..self.rows.len())
            .filter(|&i| self.cut_of[i].is_some() && self.age[i] >= age)
            .count()
    }

    /// The cuts whose rows have a nonzero dual in `duals` (the last solve's): the LP without
    /// the other cut rows has the same optimum, as these duals stay feasible for its dual.
    pub(super) fn binding_cuts(&self, duals: &[f64]) -> Vec<usize> {
        self.cut_of
            .iter()
            .zip(duals)
            .filter(|&(_, &y)| y != 0.0)
            .filter_map(|(cut, _)| cut.as_ref().map(|c| c.cut))
            .collect()
    }

    /// Deletes the cut rows counted by [`Lp::aged_cuts`] from HiGHS's LP in place (its basis
    /// kept) and returns their cuts.
    pub(super) fn drop_aged(&mut self, age: u32) -> Result<Vec<usize>> {
        self.flush_rows()?;
        let aged: Vec<usize> = (0..self.rows.len())
            .filter(|&i| self.cut_of[i].is_some() && self.age[i] >= age)
            .collect();
        if aged.is_empty() {
            return Ok(Vec::new());
        }
        highs_rows::delete_rows(self.model(), &aged)?;
        let dropped = aged
            .iter()
            .map(|&i| self.cut_of[i].as_ref().expect("an aged row is a cut").cut)
            .collect();
        let mut keep = vec![true; self.rows.len()];
        for &i in &aged {
            keep[i] = false;
        }
        let kept = |k: &mut std::slice::Iter<bool>| *k.next().expect("one flag a row");
        let mut k = keep.iter();
        self.rows.retain(|_| kept(&mut k));
        let mut k = keep.iter();
        self.cut_of.retain(|_| kept(&mut k));
        let mut k = keep.iter();
        self.age.retain(|_| kept(&mut k));
        self.in_highs = self.rows.len();
        Ok(dropped)
    }
}
