//! The greedy-edge tour: candidate edges cheapest first, each taken when both its ends have
//! degree below 2 and it closes no cycle; the fragments left are then joined end to end, each
//! to the nearest free end of another (Bentley, "Fast algorithms for geometric traveling
//! salesman problems", ORSA J. Computing 4, 1992). A better start for Lin-Kernighan than
//! nearest neighbour (Johnson and McGeoch, "The traveling salesman problem: a case study in
//! local optimization", 1997). A heuristic: no optimality claim.
//!
//! Complexity: `O(m log m)` for the `m` candidate edges, then `O(n)` a join.

use petgraph::unionfind::UnionFind;

/// A cycle through every node of `lists` (indexed by node, each a node's candidate
/// neighbours), node 0 first; with `end`, the edge `(0, end)` is taken first and the order
/// ends at `end` (a path from 0). Ties are broken by node index: deterministic.
///
/// ```
/// use agvplan::algo::greedy_tour::greedy_order;
/// // Four corners of a unit square, each node's candidates every other node.
/// let p = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)];
/// let cost = |a: usize, b: usize| ((p[a].0 - p[b].0) as f64).hypot(p[a].1 - p[b].1);
/// let lists: Vec<Vec<usize>> = (0..4).map(|a| (0..4).filter(|&b| b != a).collect()).collect();
/// let order = greedy_order(&lists, &cost, None);
/// assert_eq!(order[0], 0);
/// let length: f64 = (0..4).map(|i| cost(order[i], order[(i + 1) % 4])).sum();
/// assert!((length - 4.0).abs() < 1e-12); // round the square, no diagonal
/// ```
pub fn greedy_order(
    lists: &[Vec<usize>],
    cost: &impl Fn(usize, usize) -> f64,
    end: Option<usize>,
) -> Vec<usize> {
    let n = lists.len();
    if n < 3 {
        return (0..n).collect();
    }
    let mut fragments = Fragments::new(n);
    if let Some(e) = end.filter(|&e| e != 0 && e < n) {
        fragments.join(0, e);
    }
    let mut edges: Vec<(f64, usize, usize)> = lists
        .iter()
        .enumerate()
        .flat_map(|(a, l)| l.iter().map(move |&b| (a.min(b), a.max(b))))
        .filter(|&(a, b)| a != b)
        .map(|(a, b)| (cost(a, b), a, b))
        .collect();
    edges.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    edges.dedup_by(|x, y| (x.1, x.2) == (y.1, y.2));
    for &(_, a, b) in &edges {
        if fragments.can_join(a, b) {
            fragments.join(a, b);
        }
    }
    fragments.join_the_rest(cost);
    let mut order = fragments.cycle_from(0);
    if let Some(e) = end {
        if order.get(1) == Some(&e) {
            order[1..].reverse(); // 0, end, ..., x -> 0, x, ..., end
        }
    }
    order
}

/// Paths under construction: each node's (at most two) neighbours and its fragment (a
/// union-find).
struct Fragments {
    neighbours: Vec<[usize; 2]>,
    degree: Vec<usize>,
    sets: UnionFind<usize>,
    joined: usize,
}

impl Fragments {
    fn new(n: usize) -> Self {
        Self {
            neighbours: vec![[usize::MAX; 2]; n],
            degree: vec![0; n],
            sets: UnionFind::new(n),
            joined: 0,
        }
    }

    fn can_join(&mut self, a: usize, b: usize) -> bool {
        self.degree[a] < 2 && self.degree[b] < 2 && self.sets.find_mut(a) != self.sets.find_mut(b)
    }

    fn join(&mut self, a: usize, b: usize) {
        self.sets.union(a, b);
        for (u, v) in [(a, b), (b, a)] {
            self.neighbours[u][self.degree[u]] = v;
            self.degree[u] += 1;
        }
        self.joined += 1;
    }

    /// The next node after `at` coming from `prev` (`usize::MAX` at a path's end).
    fn step(&self, prev: usize, at: usize) -> Option<usize> {
        self.neighbours[at][..self.degree[at]]
            .iter()
            .copied()
            .find(|&u| u != prev)
    }

    /// The other end of the path that `a` (an end) ends.
    fn other_end(&self, a: usize) -> usize {
        let (mut prev, mut at) = (usize::MAX, a);
        while let Some(next) = self.step(prev, at) {
            (prev, at) = (at, next);
        }
        at
    }

    /// Joins the fragments into one path: from a fragment's far end to the nearest free end of
    /// another, until one is left.
    fn join_the_rest(&mut self, cost: &impl Fn(usize, usize) -> f64) {
        let n = self.degree.len();
        while self.joined < n - 1 {
            let a = (0..n).find(|&v| self.degree[v] < 2).expect("a free end");
            let far = self.other_end(a);
            let home = self.sets.find_mut(a);
            let mut nearest: Option<(f64, usize)> = None;
            for v in 0..n {
                if self.degree[v] < 2 && self.sets.find_mut(v) != home {
                    let c = cost(far, v);
                    if nearest.is_none_or(|(best, _)| c < best) {
                        nearest = Some((c, v));
                    }
                }
            }
            let (_, b) = nearest.expect("another fragment");
            self.join(far, b);
        }
    }

    /// The cycle that closes the one path, read from `start`.
    fn cycle_from(&self, start: usize) -> Vec<usize> {
        let n = self.degree.len();
        let first = (0..n).find(|&v| self.degree[v] < 2).unwrap_or(start);
        let mut order = Vec::with_capacity(n);
        let (mut prev, mut at) = (usize::MAX, first);
        loop {
            order.push(at);
            match self.step(prev, at) {
                Some(next) if order.len() < n => (prev, at) = (at, next),
                _ => break,
            }
        }
        let zero = order.iter().position(|&v| v == start).expect("every node");
        order.rotate_left(zero);
        order
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn every_node_once_and_a_path_ends_at_its_end() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for n in [3usize, 4, 9, 40] {
            let p: Vec<(f64, f64)> = (0..n)
                .map(|_| (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)))
                .collect();
            let cost = |a: usize, b: usize| (p[a].0 - p[b].0).hypot(p[a].1 - p[b].1);
            // Three candidates each: fragments are left to join.
            let lists: Vec<Vec<usize>> = (0..n)
                .map(|a| {
                    let mut o: Vec<usize> = (0..n).filter(|&b| b != a).collect();
                    o.sort_by(|&x, &y| cost(a, x).total_cmp(&cost(a, y)));
                    o.truncate(3);
                    o
                })
                .collect();
            for end in [None, Some(n - 1)] {
                let order = greedy_order(&lists, &cost, end);
                let mut sorted = order.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>(), "n {n}");
                assert_eq!(order[0], 0);
                if let Some(e) = end {
                    assert_eq!(order[n - 1], e, "n {n}");
                }
            }
        }
    }
}
