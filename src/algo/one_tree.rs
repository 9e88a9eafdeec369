//! Held and Karp's 1-tree bound on the cost of a travelling-salesman tour, by subgradient
//! ascent on node penalties.
//!
//! A tour through nodes `0..n` is a 1-tree (a spanning tree on `1..n` plus two edges at node
//! 0) in which every node has degree 2. With a penalty `π_v` on each node, a tour costs the
//! same under `c(a, b) + π_a + π_b` less `2 Σ π`, so the least 1-tree under those costs, less
//! `2 Σ π`, bounds every tour from below for any `π`. The ascent moves `π` along the
//! subgradient `degree − 2` to raise that bound; at its best it equals the LP bound with every
//! subtour constraint (Held and Karp 1970), and wherever the ascent stops it is a valid bound.
//! A path from 0 to `end` is a tour with the closing step `end → 0` at cost 0: that edge is in
//! every 1-tree. Each 1-tree is Prim's algorithm on the dense costs, `O(n^2)` time, `O(n)`
//! memory beside the costs.
//! References: M. Held and R. M. Karp, "The traveling-salesman problem and minimum spanning
//! trees", Operations Research 18 (1970); T. Volgenant and R. Jonker, "A branch and bound
//! algorithm for the symmetric traveling salesman problem based on the 1-tree relaxation",
//! EJOR 9 (1982) (the step's mix of the last two subgradients).

use super::local_search::Ends;
use crate::cancel::Until;

/// Iterations without a better bound after which the step is halved.
const PATIENCE: usize = 50;
/// The step multiplier the ascent starts from and the one it stops below.
const FIRST_STEP: f64 = 2.0;
const LAST_STEP: f64 = 1e-3;

/// What the ascent proved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneTreeBound {
    /// Every tour costs at least this much.
    pub bound: f64,
    /// 1-trees solved.
    pub iterations: usize,
    /// Whether the last 1-tree was itself a tour (then `bound` is that tour's cost: optimal).
    pub is_tour: bool,
}

/// The best 1-tree bound found in at most `max_iterations` 1-trees, stopping early at `until`
/// (or a stop request, [`crate::interrupt`]) or once the bound reaches `upper` (the cost of a
/// known tour, which scales the steps). `cost(a, b)` is symmetric, infinite where there is no
/// edge. `None` when `n < 3`, when `upper` is not finite, or when the edges do not hold a
/// 1-tree.
///
/// ```
/// use agvplan::algo::local_search::Ends;
/// use agvplan::algo::one_tree::one_tree_bound;
/// // Four corners of a unit square: the tour around it costs 4, and the bound proves it.
/// let p = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
/// let cost = |a: usize, b: usize| f64::hypot(p[a].0 - p[b].0, p[a].1 - p[b].1);
/// let b = one_tree_bound(4, Ends::Cycle, cost, 4.0, 100, agvplan::cancel::Until::never()).unwrap();
/// assert!(b.bound <= 4.0 && b.bound > 4.0 - 1e-6);
/// ```
pub fn one_tree_bound(
    n: usize,
    ends: Ends,
    cost: impl Fn(usize, usize) -> f64,
    upper: f64,
    max_iterations: usize,
    until: Until,
) -> Option<OneTreeBound> {
    one_tree_ascent(n, ends, cost, upper, max_iterations, until).map(|(bound, _)| bound)
}

/// [`one_tree_bound`] with the penalties `π` of its best 1-tree.
pub fn one_tree_ascent(
    n: usize,
    ends: Ends,
    cost: impl Fn(usize, usize) -> f64,
    upper: f64,
    max_iterations: usize,
    until: Until,
) -> Option<(OneTreeBound, Vec<f64>)> {
    if n < 3 || !upper.is_finite() {
        return None;
    }
    let mut trees = OneTrees::new(n, ends);
    let mut pi = vec![0.0; n];
    let mut previous = vec![0.0; n];
    let mut best_pi = vec![0.0; n];
    let mut best = f64::NEG_INFINITY;
    let mut step = FIRST_STEP;
    let mut stale = 0;
    let mut iterations = 0;
    let mut is_tour = false;
    while iterations < max_iterations && step >= LAST_STEP {
        if iterations > 0 && until.passed() {
            break;
        }
        let value = trees.solve(&cost, &pi)?;
        iterations += 1;
        if value > best {
            best = value;
            best_pi.copy_from_slice(&pi);
            stale = 0;
        } else {
            stale += 1;
            if stale >= PATIENCE {
                step /= 2.0;
                stale = 0;
            }
        }
        let norm: f64 = trees.degree.iter().map(|&d| (d as f64 - 2.0).powi(2)).sum();
        if norm == 0.0 {
            is_tour = true;
            break;
        }
        if best >= upper {
            break;
        }
        // Volgenant and Jonker's direction: mostly this subgradient, partly the last one.
        let t = step * (upper - value) / norm;
        for v in 0..n {
            let g = trees.degree[v] as f64 - 2.0;
            let direction = 0.7 * g + 0.3 * previous[v];
            pi[v] += t * direction;
            previous[v] = g;
        }
    }
    // Sums of n floating-point terms: keep clear of their rounding.
    let scale: f64 = upper.abs().max(1.0);
    let bound = OneTreeBound {
        bound: best - 1e-9 * scale,
        iterations,
        is_tour,
    };
    Some((bound, best_pi))
}

/// The least spanning tree on nodes `1..n` under dense weights, by Prim's algorithm from
/// node 1 (`O(n^2)`), its buffers kept across solves; node 0 is left out (a 1-tree adds its
/// two edges).
pub(super) struct SpanningTree {
    key: Vec<f64>,
    /// Each node's parent (`usize::MAX` at node 1 and node 0).
    pub(super) parent: Vec<usize>,
    in_tree: Vec<bool>,
    /// The nodes in the order Prim added them: a parent before its children.
    pub(super) order: Vec<usize>,
}

impl SpanningTree {
    /// Buffers for `n` nodes.
    pub(super) fn new(n: usize) -> Self {
        Self {
            key: vec![f64::INFINITY; n],
            parent: vec![usize::MAX; n],
            in_tree: vec![false; n],
            order: Vec::with_capacity(n),
        }
    }

    /// The least tree on `1..n` under `weight`, its total weight (summed in Prim's order);
    /// `None` if the finite weights do not connect those nodes.
    pub(super) fn solve(&mut self, weight: impl Fn(usize, usize) -> f64) -> Option<f64> {
        let n = self.key.len();
        self.key.fill(f64::INFINITY);
        self.parent.fill(usize::MAX);
        self.in_tree.fill(false);
        self.order.clear();
        let mut total = 0.0;
        let mut next = 1;
        self.key[1] = 0.0;
        for _ in 1..n {
            let v = next;
            if !self.key[v].is_finite() {
                return None;
            }
            self.in_tree[v] = true;
            self.order.push(v);
            total += self.key[v];
            let mut least = f64::INFINITY;
            next = usize::MAX;
            for u in 1..n {
                if self.in_tree[u] {
                    continue;
                }
                let w = weight(v, u);
                if w < self.key[u] {
                    self.key[u] = w;
                    self.parent[u] = v;
                }
                if next == usize::MAX || self.key[u] < least {
                    least = self.key[u];
                    next = u;
                }
            }
        }
        Some(total)
    }
}

/// Buffers of the least 1-tree under penalties, kept across iterations.
struct OneTrees {
    n: usize,
    ends: Ends,
    tree: SpanningTree,
    /// Each node's degree in the last 1-tree (the closing step of a path counted).
    degree: Vec<u32>,
}

impl OneTrees {
    fn new(n: usize, ends: Ends) -> Self {
        Self {
            n,
            ends,
            tree: SpanningTree::new(n),
            degree: vec![0; n],
        }
    }

    /// The least 1-tree's cost under `cost + π` less `2 Σ π`, its degrees in `self.degree`;
    /// `None` if the edges hold no 1-tree.
    fn solve(&mut self, cost: &impl Fn(usize, usize) -> f64, pi: &[f64]) -> Option<f64> {
        let n = self.n;
        let weight = |a: usize, b: usize| cost(a, b) + pi[a] + pi[b];
        let mut total = self.tree.solve(weight)?;
        self.degree.fill(0);
        for &v in &self.tree.order {
            let up = self.tree.parent[v];
            if up != usize::MAX {
                self.degree[v] += 1;
                self.degree[up] += 1;
            }
        }
        // Node 0's two edges: the closing step of a path and its cheapest other edge, or
        // the two cheapest edges of a cycle.
        let forced = self.ends.end();
        let (mut first, mut second) = ((f64::INFINITY, 0), (f64::INFINITY, 0));
        for u in 1..n {
            if Some(u) == forced {
                continue;
            }
            let w = weight(0, u);
            if w < first.0 {
                second = first;
                first = (w, u);
            } else if w < second.0 {
                second = (w, u);
            }
        }
        if let Some(end) = forced {
            second = (pi[0] + pi[end], end);
        }
        if !first.0.is_finite() || !second.0.is_finite() {
            return None;
        }
        total += first.0 + second.0;
        for u in [0, 0, first.1, second.1] {
            self.degree[u] += 1;
        }
        Some(total - 2.0 * pi.iter().sum::<f64>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::held_karp::held_karp;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    fn points(seed: u64, n: usize) -> Vec<(f64, f64)> {
        let mut rng = StdRng::seed_from_u64(seed);
        (0..n)
            .map(|_| (rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
            .collect()
    }

    /// The optimal tour (or path from 0 to `end`) by Held-Karp's DP, a second exact method.
    fn optimum(n: usize, ends: Ends, cost: &impl Fn(usize, usize) -> f64) -> f64 {
        let end = match ends {
            Ends::Cycle => 0,
            Ends::Path { end } => end,
        };
        let targets: Vec<usize> = (1..n).filter(|&v| v != end).collect();
        let k = targets.len();
        let (c, _) = held_karp(
            k,
            |i| Some(cost(0, targets[i])),
            |i, j| Some(cost(targets[i], targets[j])),
            |i| Some(cost(targets[i], end)),
            Some(cost(0, end)),
        )
        .unwrap();
        c
    }

    #[test]
    fn the_bound_is_below_the_optimum_and_close_to_it() {
        for seed in 0..12 {
            let n = 9 + (seed as usize % 4);
            let p = points(seed, n);
            let cost = |a: usize, b: usize| f64::hypot(p[a].0 - p[b].0, p[a].1 - p[b].1);
            let ends = if seed % 2 == 0 {
                Ends::Cycle
            } else {
                Ends::Path { end: n - 1 }
            };
            let opt = optimum(n, ends, &cost);
            let b = one_tree_bound(n, ends, cost, opt * 1.1, 2000, Until::never()).unwrap();
            assert!(b.bound <= opt + 1e-9, "seed {seed}: {} > {opt}", b.bound);
            // Held and Karp's bound is typically within a few per cent on random points.
            assert!(
                b.bound >= 0.9 * opt,
                "seed {seed}: {} far below {opt}",
                b.bound
            );
            if b.is_tour {
                assert!((b.bound - opt).abs() <= 1e-6 * opt, "seed {seed}");
            }
        }
    }

    #[test]
    fn a_path_bound_counts_the_closing_step_at_no_cost() {
        // On a line 0 - 1 - 2 - 3 a path from 0 to 3 costs 3 and a tour 6: the path's
        // bound must stay below 3, which a bound that priced the closing step would not.
        let cost = |a: usize, b: usize| (a as f64 - b as f64).abs();
        let path =
            one_tree_bound(4, Ends::Path { end: 3 }, cost, 3.0, 500, Until::never()).unwrap();
        assert!(path.bound <= 3.0 && path.bound > 3.0 - 1e-6, "{path:?}");
        let cycle = one_tree_bound(4, Ends::Cycle, cost, 6.0, 500, Until::never()).unwrap();
        assert!(cycle.bound <= 6.0 && cycle.bound > 6.0 - 1e-6, "{cycle:?}");
    }

    #[test]
    fn missing_edges_that_leave_no_one_tree_give_no_bound() {
        // Node 2 has no edge: no tree spans 1..n.
        let cost = |a: usize, b: usize| {
            if a == 2 || b == 2 {
                f64::INFINITY
            } else {
                1.0
            }
        };
        assert_eq!(
            one_tree_bound(4, Ends::Cycle, cost, 10.0, 50, Until::never()),
            None
        );
        assert_eq!(
            one_tree_bound(2, Ends::Cycle, |_, _| 1.0, 2.0, 50, Until::never()),
            None
        );
    }
}
