//! Cut rows leaving the branch and cut's LP ([`super::tour_lp::Lp`]): those slack for long,
//! purged by a rebuild between nodes, or deleted in place during the root's cutting loop.

use super::highs_rows;
use super::tour_lp::{Lp, LpRow};
use crate::error::Result;

impl Lp {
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
            match &self.cut_of[i] {
                Some(c) if self.age[i] >= age => purged.push(c.cut),
                _ => keep.push(i),
            }
        }
        let rows = std::mem::take(&mut self.rows);
        let mut slots: Vec<Option<LpRow>> = rows.into_iter().map(Some).collect();
        self.rows = keep
            .iter()
            .map(|&i| slots[i].take().expect("kept once"))
            .collect();
        let mut cut_of = std::mem::take(&mut self.cut_of);
        self.cut_of = keep.iter().map(|&i| cut_of[i].take()).collect();
        self.age = vec![0; keep.len()];
        self.rebuild()?;
        Ok(purged)
    }

    /// Deletes the cut rows counted by [`Lp::aged_cuts`] from HiGHS's LP in place (its basis
    /// kept, unlike [`Lp::purge`]) and returns their cuts.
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
