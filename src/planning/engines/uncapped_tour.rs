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
use crate::planning::model::tour::TourModel;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use crate::planning::solvers::branch_cut::RootLp;
use std::collections::HashMap;
use std::time::Instant;

/// Candidates a terminal's moves are tried towards in the search after the root LP.
const CANDIDATES: usize = 10;

/// Kicks a search makes, per terminal.
const KICKS_PER_TERMINAL: usize = 40;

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
    pub(crate) fn first_order(&self, until: Option<Instant>) -> Vec<usize> {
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
        until: Option<Instant>,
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
    fn the_polished_tour_is_a_tour_no_worse_than_the_first() {
        for seed in 0..6 {
            let closed = seed % 2 == 0;
            let tg = random_tour(seed, 60, closed);
            let tour = compile(&tg, StageObjective::Distance, &[], &[]);
            let pairs = PairCosts::new(&tg, &tour);
            let first = pairs.first_order(None);
            let limits = SearchLimits {
                node_limit: Some(1),
                ..SearchLimits::default()
            };
            let at_root = branch_and_cut(&tg, &tour, &mut Vec::new(), None, &limits).unwrap();
            let root = at_root.root.expect("the root LP is solved");
            let polished = pairs.polished_order(&tg, &tour, &root, &first, None);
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
                pairs.polished_order(&tg, &tour, &root, &first, None)
            );
        }
    }
}
