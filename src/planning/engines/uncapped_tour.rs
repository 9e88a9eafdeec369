//! Tours for a stage without caps: the least-cost piece of each terminal pair serves, so the
//! stage is a plain travelling-salesman problem on the pairs' costs.
//!
//! The first tour comes from local search on those costs ([`good_order`]). Once the branch
//! and cut's root LP is solved, the search runs again from that tour with each terminal's
//! candidates chosen by the root's reduced costs instead of by cost, as LKH chooses them by
//! alpha-nearness (Helsgaun, "An effective implementation of the Lin-Kernighan traveling
//! salesman heuristic", EJOR 126, 2000): an edge of small reduced cost is likely in a good
//! tour even when it is not among a node's nearest few, like the links between clusters.
//! Heuristics: they give the search its incumbents and claim nothing.

use crate::algo::local_search::{good_order, improve_order, Ends};
use crate::algo::one_tree::{one_tree_bound, OneTreeBound};
use crate::cancel::Until;
use crate::planning::model::tour::TourModel;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use crate::planning::report::OneTreeReport;
use crate::planning::solvers::branch_cut::{BranchCutOutcome, RootLp};
use crate::planning::solvers::highs::MilpStatus;
use std::collections::HashMap;
use std::time::Instant;

/// Candidates a terminal's moves are tried towards in the search after the root LP.
const CANDIDATES: usize = 10;

/// Kicks a search makes, per terminal.
const KICKS_PER_TERMINAL: usize = 40;

/// 1-trees the bound's ascent solves at most.
const ONE_TREE_ITERATIONS: usize = 3000;

/// The least cost of each terminal pair over its usable pieces, by the model's objective.
pub(crate) struct PairCosts {
    n: usize,
    ends: Ends,
    cost: Vec<f64>,
}

impl PairCosts {
    /// The pairs' least costs in `tour`'s objective (infinite for a pair with no usable piece).
    pub(crate) fn new(tg: &TerminalGraph, tour: &TourModel) -> Self {
        let n = tg.nodes.len();
        let costs = tour.model.dense_objective();
        let cost = pair_minimum(tg, tour, |c| costs[c]);
        let ends = if tg.is_closed() {
            Ends::Cycle
        } else {
            Ends::Path { end: tg.end }
        };
        Self { n, ends, cost }
    }

    fn cost(&self, a: usize, b: usize) -> f64 {
        self.cost[a * self.n + b]
    }

    /// A local-search order of the terminals (start first, see [`good_order`]), stopping
    /// early at `until`.
    pub(crate) fn first_order(&self, until: Until) -> Vec<usize> {
        let kicks = KICKS_PER_TERMINAL * self.n;
        good_order(self.n, self.ends, |a, b| self.cost(a, b), kicks, 0, until)
    }

    /// `order` improved by local search with each terminal's [`CANDIDATES`] of least root
    /// reduced cost (a column the root LP uses counts 0), stopping early at `until`; never
    /// worse than `order`.
    pub(crate) fn polished_order(
        &self,
        tg: &TerminalGraph,
        tour: &TourModel,
        root: &RootLp,
        order: &[usize],
        until: Until,
    ) -> Vec<usize> {
        let n = self.n;
        let reduced = pair_minimum(tg, tour, |c| {
            if root.x[c] > 1e-9 {
                0.0
            } else {
                root.reduced[c].max(0.0)
            }
        });
        let lists: Vec<Vec<usize>> = (0..n)
            .map(|v| {
                let mut others: Vec<usize> = (0..n)
                    .filter(|&u| u != v && self.cost(v, u).is_finite())
                    .collect();
                let key = |u: usize| (reduced[v * n + u], self.cost(v, u));
                others.sort_by(|&a, &b| {
                    let (ka, kb) = (key(a), key(b));
                    ka.0.total_cmp(&kb.0)
                        .then(ka.1.total_cmp(&kb.1))
                        .then(a.cmp(&b))
                });
                others.truncate(CANDIDATES);
                // The moves expect each list sorted by cost.
                others
                    .sort_by(|&a, &b| self.cost(v, a).total_cmp(&self.cost(v, b)).then(a.cmp(&b)));
                others
            })
            .collect();
        let kicks = KICKS_PER_TERMINAL * n;
        let cost = |a: usize, b: usize| self.cost(a, b);
        improve_order(order, self.ends, &cost, &lists, kicks, 1, until)
    }

    /// Held and Karp's 1-tree bound on the stage ([`one_tree_bound`]), scaled by `upper`, the
    /// value of a tour; stopping early at `until`.
    pub(crate) fn one_tree_bound(&self, upper: f64, until: Until) -> Option<OneTreeBound> {
        let cost = |a: usize, b: usize| self.cost(a, b);
        one_tree_bound(self.n, self.ends, cost, upper, ONE_TREE_ITERATIONS, until)
    }

    /// [`Self::one_tree_bound`] scaled by the tour `x` of `tour`, with its time.
    pub(crate) fn one_tree_report(
        &self,
        tour: &TourModel,
        x: &[f64],
        until: Until,
    ) -> Option<OneTreeReport> {
        let started = Instant::now();
        let b = self.one_tree_bound(tour.model.objective.eval(x), until)?;
        Some(OneTreeReport {
            bound: b.bound,
            iterations: b.iterations,
            seconds: started.elapsed().as_secs_f64(),
        })
    }

    /// The column values of the tour visiting the terminals in `order` (start first, the
    /// closing step implied for a cycle), each step by its least-distance piece; `None` if a
    /// step has no usable piece.
    pub(crate) fn values(
        &self,
        tg: &TerminalGraph,
        tour: &TourModel,
        order: &[usize],
    ) -> Option<Vec<f64>> {
        let mut order = order.to_vec();
        if self.ends == Ends::Cycle {
            order.push(order[0]);
        }
        let steps = least_distance_steps(tg, tour, &order)?;
        Some(tour_values(tour, &steps))
    }
}

/// The status and dual bound of a stage solved by `outcome`, with the 1-tree bound `one_tree`
/// ([`with_one_tree`]).
pub(crate) fn stage_bound(
    tour: &TourModel,
    outcome: &BranchCutOutcome,
    one_tree: Option<f64>,
) -> (MilpStatus, Option<f64>) {
    let integral =
        crate::planning::solvers::safe_bound::exactly_integral(&tour.model.dense_objective());
    let (status, objective, bound) = (outcome.status, outcome.objective, outcome.dual_bound);
    with_one_tree(status, objective, bound, one_tree, integral)
}

/// A search's status and dual bound with the 1-tree bound `one_tree` beside it: the higher
/// bound, and optimal when it reaches the best tour's value `objective` (with `integral`
/// costs, when it is above `objective - 1`). Only a search stopped by a limit changes.
pub(crate) fn with_one_tree(
    status: MilpStatus,
    objective: Option<f64>,
    dual_bound: Option<f64>,
    one_tree: Option<f64>,
    integral: bool,
) -> (MilpStatus, Option<f64>) {
    let stopped = matches!(status, MilpStatus::TimeLimit | MilpStatus::MemoryLimit);
    let (Some(o), Some(b), true) = (objective, one_tree, stopped) else {
        return (status, dual_bound);
    };
    let bound = dual_bound.map_or(b, |d| d.max(b)).min(o);
    let proves = if integral {
        bound > o - 1.0 + 1e-6
    } else {
        bound >= o - 1e-9 * o.abs().max(1.0)
    };
    if proves {
        (MilpStatus::Optimal, Some(o))
    } else {
        (status, Some(bound))
    }
}

/// The least `value` (of a column) over each terminal pair's usable pieces, as a symmetric
/// `n x n` matrix (infinite for a pair with none).
fn pair_minimum(tg: &TerminalGraph, tour: &TourModel, value: impl Fn(usize) -> f64) -> Vec<f64> {
    let n = tg.nodes.len();
    let mut least = vec![f64::INFINITY; n * n];
    for (i, p) in tg.pieces.iter().enumerate() {
        if let Some(c) = tour.piece_cols[i].filter(|_| available(tour, i)) {
            let v = least[p.a * n + p.b].min(value(c.0));
            least[p.a * n + p.b] = v;
            least[p.b * n + p.a] = v;
        }
    }
    least
}

/// The least-distance piece (then least preference; the first of equals) of each step of
/// `order`, if every step has a piece in the model. One pass over the pieces: on a complete
/// graph a pass per step would be cubic.
pub(crate) fn least_distance_steps(
    tg: &TerminalGraph,
    tour: &TourModel,
    order: &[usize],
) -> Option<Vec<usize>> {
    let pair = |a: usize, b: usize| (a.min(b), a.max(b));
    let mut best: HashMap<(usize, usize), Option<usize>> =
        order.windows(2).map(|w| (pair(w[0], w[1]), None)).collect();
    for (i, p) in tg.pieces.iter().enumerate() {
        let Some(slot) = best.get_mut(&(p.a, p.b)) else {
            continue;
        };
        if !available(tour, i) {
            continue;
        }
        let better = slot.is_none_or(|k| {
            let q = &tg.pieces[k];
            p.distance
                .total_cmp(&q.distance)
                .then(p.preference.total_cmp(&q.preference))
                .is_lt()
        });
        if better {
            *slot = Some(i);
        }
    }
    order.windows(2).map(|w| best[&pair(w[0], w[1])]).collect()
}

/// Whether piece `i` has a column that may be used.
pub(crate) fn available(tour: &TourModel, i: usize) -> bool {
    tour.piece_cols[i].is_some_and(|c| tour.model.columns[c.0].upper > 0.0)
}

/// The column values of a tour given by its steps' pieces.
pub(crate) fn tour_values(tour: &TourModel, steps: &[usize]) -> Vec<f64> {
    let mut x = vec![0.0; tour.model.columns.len()];
    for &p in steps {
        if let Some(c) = tour.piece_cols[p] {
            x[c.0] += 1.0;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::model::formulation::StageObjective;
    use crate::planning::model::tour::compile;
    use crate::planning::solvers::branch_cut::{branch_and_cut, SearchLimits};
    use crate::planning::solvers::test_tours::random_tour;

    #[test]
    fn the_one_tree_bound_raises_a_stopped_search_bound_and_can_prove_it() {
        let stopped = MilpStatus::TimeLimit;
        // Higher than the search's: it is the bound.
        let (s, b) = with_one_tree(stopped, Some(100.0), Some(90.0), Some(95.0), true);
        assert_eq!((s, b), (stopped, Some(95.0)));
        // Lower: the search's stays.
        let (s, b) = with_one_tree(stopped, Some(100.0), Some(90.0), Some(80.0), true);
        assert_eq!((s, b), (stopped, Some(90.0)));
        // No bound from the search (its root stopped before an LP): the 1-tree's.
        let (s, b) = with_one_tree(MilpStatus::MemoryLimit, Some(100.0), None, Some(80.0), true);
        assert_eq!((s, b), (MilpStatus::MemoryLimit, Some(80.0)));
        // Within 1 of an integral tour: proven.
        let (s, b) = with_one_tree(stopped, Some(100.0), Some(90.0), Some(99.5), true);
        assert_eq!((s, b), (MilpStatus::Optimal, Some(100.0)));
        // Not with float costs.
        let (s, b) = with_one_tree(stopped, Some(100.0), Some(90.0), Some(99.5), false);
        assert_eq!((s, b), (stopped, Some(99.5)));
        // A finished search is left as it is.
        let (s, b) = with_one_tree(
            MilpStatus::Optimal,
            Some(100.0),
            Some(100.0),
            Some(99.0),
            true,
        );
        assert_eq!((s, b), (MilpStatus::Optimal, Some(100.0)));
    }

    #[test]
    fn the_one_tree_bound_lies_below_the_proven_optimum() {
        for seed in 0..6 {
            let closed = seed % 2 == 0;
            let tg = random_tour(seed, 40, closed);
            let tour = compile(&tg, StageObjective::Distance, &[], &[]);
            let pairs = PairCosts::new(&tg, &tour);
            let solved =
                branch_and_cut(&tg, &tour, &mut Vec::new(), None, &SearchLimits::default())
                    .unwrap();
            assert_eq!(solved.status, MilpStatus::Optimal);
            let optimum = solved.objective.unwrap();
            let first = pairs.first_order(Until::never());
            let x = pairs.values(&tg, &tour, &first).unwrap();
            let b = pairs
                .one_tree_bound(tour.model.objective.eval(&x), Until::never())
                .expect("a complete graph holds 1-trees");
            assert!(
                b.bound <= optimum + 1e-9,
                "seed {seed}: {} > {optimum}",
                b.bound
            );
            assert!(
                b.bound >= 0.9 * optimum,
                "seed {seed}: {} far below {optimum}",
                b.bound
            );
        }
    }

    #[test]
    fn the_polished_tour_is_a_tour_no_worse_than_the_first() {
        for seed in 0..6 {
            let closed = seed % 2 == 0;
            let tg = random_tour(seed, 60, closed);
            let tour = compile(&tg, StageObjective::Distance, &[], &[]);
            let pairs = PairCosts::new(&tg, &tour);
            let first = pairs.first_order(Until::never());
            let limits = SearchLimits {
                node_limit: Some(1),
                ..SearchLimits::default()
            };
            let at_root = branch_and_cut(&tg, &tour, &mut Vec::new(), None, &limits).unwrap();
            let root = at_root.root.expect("the root LP is solved");
            let polished = pairs.polished_order(&tg, &tour, &root, &first, Until::never());
            let value = |order: &[usize]| -> f64 {
                let x = pairs
                    .values(&tg, &tour, order)
                    .expect("every pair has a piece");
                tour.model.objective.eval(&x)
            };
            assert!(value(&polished) <= value(&first), "seed {seed}");
            assert!(value(&polished) >= root.objective - 1e-6, "seed {seed}");
            let mut sorted = polished.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..60).collect::<Vec<_>>(), "seed {seed}");
            assert_eq!(polished[0], 0);
            if !closed {
                assert_eq!(polished.last(), Some(&tg.end));
            }
            // The same for the same input.
            assert_eq!(
                polished,
                pairs.polished_order(&tg, &tour, &root, &first, Until::never())
            );
        }
    }
}
