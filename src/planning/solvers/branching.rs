//! The column the branch and cut ([`super::branch_cut`]) branches on: reliability branching.
//!
//! Strong branching solves both children's LPs of a candidate column and keeps the column
//! whose weaker child bound rises most (the product of the two gains). It is the best rule
//! known for the TSP's search trees, and the most expensive: two LP solves a candidate, and
//! on TSPLIB's larger instances about 60 % of the search. Reliability branching (Achterberg,
//! Koch and Martin, "Branching rules revisited", Operations Research Letters 33, 2005) keeps
//! each column's pseudocosts (the mean bound gain per unit of change, up and down, observed
//! by strong branching) and strong-branches only on candidates whose pseudocosts rest on
//! fewer than [`RELIABLE`] observations; the others are scored by their pseudocosts. The
//! candidates are taken in the order of their estimated score; strong branching stops after
//! [`STRONG_CANDIDATES`] columns, or after [`LOOKAHEAD`] strong-branched ones in a row that
//! did not beat the best. With no observations yet every estimate is the product of the
//! distances to the two integers, so the first nodes strong-branch on the most fractional
//! columns, as plain strong branching does.
//!
//! Each strong-branched child's LP gets at most [`STRONG_ITERATIONS`] dual simplex
//! iterations from the parent's basis (Concorde bounds its strong branching the same way):
//! where the limit leaves the dual simplex estimates the child's bound for the choice.
//!
//! Pseudocosts and those estimates only steer the choice: a child's bound is a solved LP's,
//! a safe bound of a stopped LP's duals (the chosen column's children only), or its
//! parent's, never an estimate.

use super::tour_lp::{Lp, LpResult, INTEGRALITY};
use crate::error::Result;

/// Columns strong-branched at one node at most.
pub(super) const STRONG_CANDIDATES: usize = 10;
/// Observations each way after which a column's pseudocost replaces its strong branching.
pub(super) const RELIABLE: u32 = 4;
/// Dual simplex iterations a strong-branching child's LP gets at most: where the limit leaves
/// it steers the choice, and bounds the child only through its duals' safe bound. Concorde
/// takes 100 a candidate, then 500 more for the best (`TSP_BRANCH_STRONG_ITERATIONS`,
/// `..._EXTRA_ITERATIONS`); one pass of 500 proved pr299, gil262 and rd400 faster than 100
/// or no limit did (measured in one run of each, issue 38's notes).
pub(super) const STRONG_ITERATIONS: u32 = 500;
/// Strong-branched candidates in a row without a better score after which the search stops.
pub(super) const LOOKAHEAD: usize = 4;

/// Per column, the summed bound gains per unit of change and their count, up and down.
#[derive(Debug, Clone)]
pub(super) struct Pseudocosts {
    up: Vec<(f64, u32)>,
    down: Vec<(f64, u32)>,
    /// Over every column: summed gains per unit and count, up and down.
    total: [(f64, u32); 2],
}

impl Pseudocosts {
    /// No observations on `columns` columns.
    pub(super) fn new(columns: usize) -> Self {
        Self {
            up: vec![(0.0, 0); columns],
            down: vec![(0.0, 0); columns],
            total: [(0.0, 0); 2],
        }
    }

    /// Records that moving column `j` by `change > 0` (up if `up`) raised the bound by `gain`.
    fn record(&mut self, j: usize, up: bool, gain: f64, change: f64) {
        if !(gain.is_finite() && change > 0.0) {
            return;
        }
        let per_unit = gain.max(0.0) / change;
        let (column, total) = if up {
            (&mut self.up[j], &mut self.total[0])
        } else {
            (&mut self.down[j], &mut self.total[1])
        };
        column.0 += per_unit;
        column.1 += 1;
        total.0 += per_unit;
        total.1 += 1;
    }

    /// Whether column `j` has at least [`RELIABLE`] observations each way.
    fn reliable(&self, j: usize) -> bool {
        self.up[j].1 >= RELIABLE && self.down[j].1 >= RELIABLE
    }

    /// The estimated gain of moving `j` by `change` (up if `up`): its mean per-unit gain,
    /// else every column's, else 1.
    fn estimate(&self, j: usize, up: bool, change: f64) -> f64 {
        let ((sum, count), (all, all_count)) = if up {
            (self.up[j], self.total[0])
        } else {
            (self.down[j], self.total[1])
        };
        let per_unit = if count > 0 {
            sum / count as f64
        } else if all_count > 0 {
            all / all_count as f64
        } else {
            1.0
        };
        per_unit * change
    }
}

/// The column to branch on and its children's bounds (up child first).
#[derive(Debug, Clone, Copy)]
pub(super) struct Branch {
    pub(super) column: usize,
    pub(super) value: f64,
    /// A solved child LP's bound (`INFINITY`: infeasible), or the parent's.
    pub(super) child_bounds: [f64; 2],
    /// A solved child LP's safe bound ([`super::safe_bound`]), `NEG_INFINITY` where there is
    /// none (the child's LP not solved, or infeasible).
    pub(super) child_safe: [f64; 2],
}

/// The score of a branching with child gains `gains`: their product, each at least a small
/// share of the bound (so that a child without gain does not make every score zero).
fn score(objective: f64, gains: [f64; 2]) -> f64 {
    let floor = 1e-6 * objective.abs().max(1.0);
    gains[0].max(floor).min(1e30) * gains[1].max(floor).min(1e30)
}

/// Chooses the branching at a node whose LP point `x` has value `objective`, under the
/// node's column bounds `fixes`; `pseudocosts` learns from the strong branching done. The
/// LP's bounds are left at some child's: the caller sets the next node's.
pub(super) fn choose(
    lp: &mut Lp,
    fixes: &[(usize, f64, f64)],
    x: &[f64],
    objective: f64,
    pseudocosts: &mut Pseudocosts,
) -> Result<Branch> {
    let estimated = |j: usize, v: f64, pc: &Pseudocosts| {
        let gains = [
            pc.estimate(j, true, v.ceil() - v),
            pc.estimate(j, false, v - v.floor()),
        ];
        score(objective, gains)
    };
    let mut candidates: Vec<(usize, f64, f64)> = x
        .iter()
        .enumerate()
        .filter(|(_, v)| (*v - v.round()).abs() > INTEGRALITY)
        .map(|(j, &v)| (j, v, estimated(j, v, pseudocosts)))
        .collect();
    candidates.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
    let mut chosen: Option<(f64, Branch, [ChildCertificate; 2])> = None;
    let (mut strong, mut without_better) = (0, 0);
    for &(j, v, estimate) in &candidates {
        let is_strong = !pseudocosts.reliable(j) && strong < STRONG_CANDIDATES;
        let (candidate_score, child_bounds, certificates) = if is_strong {
            strong += 1;
            let children = child_bounds(lp, fixes, j, v, objective)?;
            let gains = children.estimates.map(|e| e - objective);
            pseudocosts.record(j, true, gains[0], v.ceil() - v);
            pseudocosts.record(j, false, gains[1], v - v.floor());
            (
                score(objective, gains),
                children.bounds,
                children.certificates,
            )
        } else if pseudocosts.reliable(j) {
            let none = [ChildCertificate::None, ChildCertificate::None];
            (estimate, [objective; 2], none)
        } else {
            continue; // unreliable, and no strong branching left at this node
        };
        let branch = Branch {
            column: j,
            value: v,
            child_bounds,
            child_safe: [f64::NEG_INFINITY; 2],
        };
        if chosen.as_ref().is_none_or(|c| candidate_score > c.0) {
            chosen = Some((candidate_score, branch, certificates));
            without_better = 0;
        } else if is_strong {
            without_better += 1;
            if without_better >= LOOKAHEAD {
                break;
            }
        }
    }
    // The first candidate is always scored: strong-branched, or reliable.
    let (_, mut branch, certificates) = chosen.expect("a fractional point has a fractional column");
    branch.child_safe = children_safe(lp, fixes, &branch, &certificates);
    // A safe bound is a bound: a child its iteration limit stopped gets one here.
    for side in 0..2 {
        branch.child_bounds[side] = branch.child_bounds[side].max(branch.child_safe[side]);
    }
    Ok(branch)
}

/// What certifies one child's bound: the row multipliers of its solved LP (its duals, or its
/// dual ray when infeasible), for [`Lp::safe_bound`] once the child is chosen.
#[derive(Debug, Clone, Default)]
pub(super) enum ChildCertificate {
    /// The child's LP was not solved to an answer that certifies anything.
    #[default]
    None,
    /// Its duals at its optimum.
    Duals(Vec<f64>),
    /// Its dual ray (infeasible).
    Ray(Vec<f64>),
}

/// What strong branching learned of one candidate's two children (up child first).
struct Children {
    /// Each child's LP bound: `INFINITY` for an infeasible child, the parent's objective
    /// when its LP did not tell (out of time, or stopped by the iteration limit).
    bounds: [f64; 2],
    /// Each child's estimated bound, for the choice only: its bound, or where the iteration
    /// limit left its dual simplex.
    estimates: [f64; 2],
    /// What certifies each ([`ChildCertificate`]).
    certificates: [ChildCertificate; 2],
}

/// Strong branching on column `j` at value `v`: each child's LP solved within
/// [`STRONG_ITERATIONS`] from the parent's basis.
fn child_bounds(
    lp: &mut Lp,
    fixes: &[(usize, f64, f64)],
    j: usize,
    v: f64,
    objective: f64,
) -> Result<Children> {
    let (lo, hi) = lp.bounds_under(fixes, j);
    let mut children = Children {
        bounds: [objective; 2],
        estimates: [objective; 2],
        certificates: [ChildCertificate::None, ChildCertificate::None],
    };
    for (side, (clo, chi)) in [(v.ceil(), hi), (lo, v.floor())].into_iter().enumerate() {
        let mut child = fixes.to_vec();
        child.push((j, clo, chi));
        lp.set_bounds(&child);
        let solved = lp.solve_bounded(STRONG_ITERATIONS)?;
        let (bound, estimate) = match solved {
            // Infeasible on the core only: the columns outside might make it feasible.
            LpResult::Infeasible { .. } if lp.has_outside() => (objective, objective),
            LpResult::Infeasible { ray } => {
                if let Some(r) = ray {
                    children.certificates[side] = ChildCertificate::Ray(r);
                }
                (f64::INFINITY, f64::INFINITY)
            }
            LpResult::Optimal {
                objective: o,
                duals,
                ..
            } => {
                let bound = lp.corrected_bound(o, &duals).max(objective);
                children.certificates[side] = ChildCertificate::Duals(duals);
                (bound, bound)
            }
            // Stopped by the iteration limit: no bound until its duals' safe bound is
            // computed, for the chosen branching only ([`children_safe`]).
            LpResult::Stopped(Some(partial)) => {
                children.certificates[side] = ChildCertificate::Duals(partial.duals);
                (objective, partial.estimate.max(objective))
            }
            // Out of time, or stopped without duals: the parent's bound, still valid.
            LpResult::TimedOut | LpResult::Stopped(None) => (objective, objective),
        };
        children.bounds[side] = bound;
        children.estimates[side] = estimate;
    }
    Ok(children)
}

/// The safe bounds of the chosen branching's children (`NEG_INFINITY` where none): computed
/// for the chosen column only, not for every candidate strong branching tried.
fn children_safe(
    lp: &Lp,
    fixes: &[(usize, f64, f64)],
    branch: &Branch,
    certificates: &[ChildCertificate; 2],
) -> [f64; 2] {
    let j = branch.column;
    let (lo, hi) = lp.bounds_under(fixes, j);
    let sides = [(branch.value.ceil(), hi), (lo, branch.value.floor())];
    let mut safe = [f64::NEG_INFINITY; 2];
    for (side, (clo, chi)) in sides.into_iter().enumerate() {
        let mut child = fixes.to_vec();
        child.push((j, clo, chi));
        let bound = match &certificates[side] {
            ChildCertificate::Duals(y) => lp.safe_bound(y, &child).map(|s| s.value),
            ChildCertificate::Ray(r) => lp.safe_ray_bound(r, &child),
            ChildCertificate::None => None,
        };
        if let Some(b) = bound {
            safe[side] = b;
        }
    }
    safe
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudocosts_become_reliable_and_estimate_by_their_mean() {
        let mut pc = Pseudocosts::new(3);
        // No observation: one per unit.
        assert_eq!(pc.estimate(0, true, 0.5), 0.5);
        for gain in [1.0, 3.0, 2.0, 2.0] {
            pc.record(1, true, gain, 0.5);
            assert!(!pc.reliable(1));
            pc.record(1, false, 2.0 * gain, 0.5);
        }
        assert!(pc.reliable(1) && !pc.reliable(0));
        // Mean gain 2 per half unit: 4 a unit up, 8 down.
        assert_eq!(pc.estimate(1, true, 0.25), 1.0);
        assert_eq!(pc.estimate(1, false, 0.25), 2.0);
        // A column without observations takes every column's mean.
        assert_eq!(pc.estimate(2, false, 1.0), 8.0);
        // An infeasible child (infinite gain) is not an observation.
        pc.record(0, true, f64::INFINITY, 0.5);
        assert_eq!(pc.up[0].1, 0);
    }

    #[test]
    fn the_score_of_a_one_sided_gain_is_not_zero() {
        assert!(score(100.0, [0.0, 5.0]) > score(100.0, [0.0, 1.0]));
        assert!(score(100.0, [2.0, 2.0]) > score(100.0, [1.0, 3.0]));
    }
}
