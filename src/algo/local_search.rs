//! A good tour fast, for an upper bound: nearest neighbour and full 2-opt and Or-opt passes
//! (above [`FULL_PASSES_UP_TO`] nodes the greedy-edge tour, [`super::greedy_tour`], instead),
//! then iterated local search with double-bridge kicks and Lin-Kernighan and Or-opt moves
//! towards each node's alpha-nearest nodes ([`super::alpha_nearness`], under the penalties of
//! a 1-tree ascent, as in Helsgaun's LKH; [`super::neighbour_ils`]), then the full passes
//! again. A heuristic: no optimality claim.
//! Costs are a symmetric closure; the order starts at node 0 and, for a path, ends at a fixed
//! node.
//!
//! Complexity: `O(n^2)` for the lists, for each of the ascent's [`ALPHA_ASCENT`] 1-trees and
//! for each improving full pass; `kicks` kicks of a few local moves each. Deterministic for a
//! given `seed`.

use super::alpha_nearness::alpha_lists;
use super::greedy_tour::greedy_order;
use super::neighbour_ils::{improve_cycle, nearest_lists};
use super::one_tree::one_tree_ascent;

/// Where the order ends: back at node 0 (a cycle) or at a fixed node (a path from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ends {
    /// Back at node 0.
    Cycle,
    /// At node `end` (a path from node 0).
    Path {
        /// The last node.
        end: usize,
    },
}

impl Ends {
    /// The path's last node; `None` for a cycle.
    pub fn end(self) -> Option<usize> {
        match self {
            Ends::Cycle => None,
            Ends::Path { end } => Some(end),
        }
    }
}

/// Cost of an order (node 0 first), including the closing step of a cycle.
pub fn order_cost(order: &[usize], ends: Ends, cost: &impl Fn(usize, usize) -> f64) -> f64 {
    let mut c: f64 = order.windows(2).map(|w| cost(w[0], w[1])).sum();
    if ends == Ends::Cycle && order.len() > 1 {
        c += cost(order[order.len() - 1], order[0]);
    }
    c
}

/// Independent kicked searches [`good_order`] and [`improve_order`] run, from one start, each
/// with its own seed: on clustered instances one search's result depends on its seed by up
/// to 2 % (fl417, pr439), the best of several much less.
pub const SEARCHES: usize = 8;

/// Nodes up to which the search starts from nearest neighbour and full 2-opt and Or-opt
/// passes and ends with the passes on each search's tour. The passes cost `O(n^2)` each and
/// `O(n)` of them from nearest neighbour (under a second on 1,002 cities, 18 s on 2,392);
/// above this the search starts from the greedy-edge tour and passes once on the best.
/// Measured (40 kicks a node, three seeds each): on d1291, rl1304, fl1577 and d1655 the greedy
/// start left 0.33 % above the optimum on average, nearest neighbour with the passes 0.80 %;
/// on pr1002 the passes' start reached the optimum on all three seeds, the greedy one 0.22 %
/// above. Three times the kicks did not close those gaps (d1291, u1817, rl1889: under 0.01 %
/// of the length gained).
pub const FULL_PASSES_UP_TO: usize = 1200;

/// A locally optimal order of nodes `0..n` (node 0 first; the path's end last): the start
/// of [`FULL_PASSES_UP_TO`], then `kicks` double-bridge kicks shared by [`SEARCHES`]
/// searches in parallel towards each node's [`ALPHA_CANDIDATES`] alpha-nearest nodes (its
/// nearest where the costs hold no 1-tree), stopping early at `until` (deterministic without
/// it), then full 2-opt and Or-opt.
pub fn good_order(
    n: usize,
    ends: Ends,
    cost: impl Fn(usize, usize) -> f64 + Sync,
    kicks: usize,
    seed: u64,
    until: crate::cancel::Until,
) -> Vec<usize> {
    if n <= 3 {
        return trivial(n, ends);
    }
    let all: Vec<usize> = (0..n).collect();
    // The nearest lists only where the greedy start needs them, or the alpha lists fail.
    let nearest = (n > FULL_PASSES_UP_TO).then(|| nearest_lists(&all, &cost));
    let order = match &nearest {
        None => {
            let mut order = nearest_neighbour(n, ends, &cost);
            improve(&mut order, ends, &cost, until);
            order
        }
        Some(lists) => greedy_order(lists, &cost, ends.end()),
    };
    let lists = alpha_candidates(n, ends, &cost, &order, until)
        .or(nearest)
        .unwrap_or_else(|| nearest_lists(&all, &cost));
    improve_order(&order, ends, &cost, &lists, kicks, seed, until)
}

/// Candidates a node in the kicked searches: its nodes of least alpha-nearness.
pub const ALPHA_CANDIDATES: usize = 8;

/// 1-trees of the subgradient ascent whose penalties the alpha-nearness is taken under.
/// Measured with `good_order` alone on the TSPLIB distances, 40 kicks a node, against each
/// node's 10 nearest as the candidates: seed 0, the first tour's mean excess over the optimum
/// fell from 0.18 % to 0.086 % on the 18 instances of 1,002 to 2,392 cities (d1655 0.33 % to
/// 0.014 %, fl1400 0.85 % to 0.18 %; worse on u1817, 0.26 % to 0.36 %, and pr2392, 0.15 % to
/// 0.21 %) and from 0.031 % to 0.009 % on 13 instances of 225 to 783 cities; seeds 1 and 2
/// on ten of the first 18, from 0.30 % to 0.12 % (worse on pr2392 and u1432). 300 1-trees take 4 s on 2,392
/// cities.
pub const ALPHA_ASCENT: usize = 300;

/// Each node's [`ALPHA_CANDIDATES`] nodes of least alpha-nearness ([`alpha_lists`]) under
/// the penalties of [`ALPHA_ASCENT`] 1-trees scaled by `order`'s cost; `None` if the finite
/// costs hold no 1-tree (then the nearest neighbours serve).
fn alpha_candidates(
    n: usize,
    ends: Ends,
    cost: &impl Fn(usize, usize) -> f64,
    order: &[usize],
    until: crate::cancel::Until,
) -> Option<Vec<Vec<usize>>> {
    let upper = order_cost(order, ends, cost);
    let (_, pi) = one_tree_ascent(n, ends, cost, upper, ALPHA_ASCENT, until)?;
    alpha_lists(n, cost, &pi, ALPHA_CANDIDATES)
}

/// The best of [`SEARCHES`] kicked searches from `order` (node 0 first; the path's end last),
/// `kicks` kicks in all, moves towards the candidates in `lists` (see [`improve_cycle`]),
/// stopping early at `until`; then the full 2-opt and Or-opt moves. Never worse than `order`.
/// Deterministic for a given `seed` when `until` does not stop it.
pub fn improve_order(
    order: &[usize],
    ends: Ends,
    cost: &(impl Fn(usize, usize) -> f64 + Sync),
    lists: &[Vec<usize>],
    kicks: usize,
    seed: u64,
    until: crate::cancel::Until,
) -> Vec<usize> {
    use rayon::prelude::*;
    // The path's closing step (end, 0) stays: the cycle less it is the path.
    let fixed = ends.end().map(|end| (end, 0));
    let per_search = kicks.div_ceil(SEARCHES);
    // The full passes on each search's tour, or on the best only (see FULL_PASSES_UP_TO).
    let each_passes = order.len() <= FULL_PASSES_UP_TO;
    let searched: Vec<(f64, Vec<usize>)> = (0..SEARCHES as u64)
        .into_par_iter()
        .map(|i| {
            let seed = seed.wrapping_mul(SEARCHES as u64).wrapping_add(i);
            let mut found = improve_cycle(order, fixed, cost, lists, per_search, seed, until);
            if let Ends::Path { end } = ends {
                if found.get(1) == Some(&end) {
                    found[1..].reverse(); // 0, end, ..., x -> 0, x, ..., end
                }
            }
            if each_passes {
                improve(&mut found, ends, cost, until);
            }
            (order_cost(&found, ends, cost), found)
        })
        .collect();
    // The first of the least cost: the same whatever order the threads finish in.
    let given = (order_cost(order, ends, cost), order.to_vec());
    let mut best = std::iter::once(given)
        .chain(searched)
        .reduce(|best, next| if next.0 < best.0 { next } else { best })
        .map(|(_, o)| o)
        .expect("at least the given order");
    if !each_passes {
        improve(&mut best, ends, cost, until);
    }
    best
}

fn trivial(n: usize, ends: Ends) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    if let Ends::Path { end } = ends {
        order.retain(|&v| v != end);
        if n > 0 && end != 0 {
            order.push(end);
        }
    }
    order
}

fn nearest_neighbour(n: usize, ends: Ends, cost: &impl Fn(usize, usize) -> f64) -> Vec<usize> {
    let end = ends.end();
    let mut seen = vec![false; n];
    seen[0] = true;
    if let Some(e) = end {
        seen[e] = true;
    }
    let mut order = vec![0];
    while order.len() < n - usize::from(end.is_some()) {
        let at = *order.last().expect("non-empty");
        let next = (0..n)
            .filter(|&v| !seen[v])
            .min_by(|&a, &b| cost(at, a).total_cmp(&cost(at, b)))
            .expect("an unvisited node remains");
        seen[next] = true;
        order.push(next);
    }
    if let Some(e) = end {
        order.push(e);
    }
    order
}

/// 2-opt and Or-opt moves until neither improves or `until` passes (each full pass costs
/// `O(n^2)`: 18 s from a nearest-neighbour tour of 2,392 cities). Node 0 stays first and a
/// path's end last.
fn improve(
    order: &mut Vec<usize>,
    ends: Ends,
    cost: &impl Fn(usize, usize) -> f64,
    until: crate::cancel::Until,
) {
    let n = order.len();
    let closed = ends == Ends::Cycle;
    // Edges are (order[p], order[p + 1]) for p in 0..m, with order[n] = order[0] for a cycle.
    let m = if closed { n } else { n - 1 };
    let at = |o: &[usize], p: usize| o[p % n];
    let tol = |c: f64| 1e-10 * c.abs().max(1.0);
    loop {
        let mut improved = false;
        // 2-opt: replace edges p and q by (p, q) and (p+1, q+1), reversing p+1..=q.
        for p in 0..m {
            if until.passed() {
                return;
            }
            for q in p + 2..m {
                if closed && p == 0 && q == m - 1 {
                    continue;
                }
                let (a, b) = (at(order, p), at(order, p + 1));
                let (c, d) = (at(order, q), at(order, q + 1));
                let delta = cost(a, c) + cost(b, d) - cost(a, b) - cost(c, d);
                if delta < -tol(cost(a, b) + cost(c, d)) {
                    order[p + 1..=q].reverse();
                    improved = true;
                }
            }
        }
        // Or-opt: move a segment of 1 to 3 nodes (not node 0, not the path's end) elsewhere.
        'segments: for len in 1..=3 {
            let last_free = if closed { n - 1 } else { n - 2 };
            for s in 1..=last_free {
                let e = s + len - 1;
                if until.passed() {
                    break 'segments;
                }
                if e > last_free {
                    break;
                }
                let (prev, next) = (order[s - 1], at(order, e + 1));
                let (first, last) = (order[s], order[e]);
                let removed = cost(prev, first) + cost(last, next) - cost(prev, next);
                for p in 0..m {
                    if p + 1 >= s && p <= e {
                        continue; // an edge touching the segment
                    }
                    let (u, v) = (at(order, p), at(order, p + 1));
                    let added = cost(u, first) + cost(last, v) - cost(u, v);
                    let added_rev = cost(u, last) + cost(first, v) - cost(u, v);
                    let (gain, reverse) = if added_rev < added {
                        (removed - added_rev, true)
                    } else {
                        (removed - added, false)
                    };
                    if gain > tol(removed) {
                        let mut seg: Vec<usize> = order.drain(s..=e).collect();
                        if reverse {
                            seg.reverse();
                        }
                        // Insert after the node u, whose position shifted if it came after s.
                        let pos = if p < s { p + 1 } else { p + 1 - len };
                        for (i, v) in seg.into_iter().enumerate() {
                            order.insert(pos + i, v);
                        }
                        improved = true;
                        break 'segments;
                    }
                }
            }
        }
        if !improved {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a circle: the optimal cycle goes round it.
    fn circle(n: usize) -> impl Fn(usize, usize) -> f64 {
        move |a, b| {
            let angle = |i: usize| 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            let (xa, ya) = (angle(a).cos(), angle(a).sin());
            let (xb, yb) = (angle(b).cos(), angle(b).sin());
            ((xa - xb).powi(2) + (ya - yb).powi(2)).sqrt()
        }
    }

    #[test]
    fn finds_the_round_tour_on_a_circle_and_keeps_the_ends() {
        // A scrambled labelling of 12 points on a circle.
        let perm = [0usize, 7, 3, 10, 1, 5, 11, 8, 2, 9, 4, 6];
        let base = circle(12);
        let cost = |a: usize, b: usize| base(perm[a], perm[b]);
        let order = good_order(12, Ends::Cycle, cost, 20, 1, crate::cancel::Until::never());
        let optimum = 12.0 * base(0, 1);
        assert!((order_cost(&order, Ends::Cycle, &cost) - optimum).abs() < 1e-9);
        assert_eq!(order[0], 0);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..12).collect::<Vec<_>>());
        let path = good_order(
            12,
            Ends::Path { end: 5 },
            cost,
            20,
            1,
            crate::cancel::Until::never(),
        );
        assert_eq!((path[0], path[11]), (0, 5));
        let mut sorted = path.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..12).collect::<Vec<_>>());
    }
}
