//! Candidate edges by alpha-nearness: how much the least 1-tree grows when it is made to hold
//! an edge (Helsgaun, "An effective implementation of the Lin-Kernighan traveling salesman
//! heuristic", EJOR 126, 2000, section 4.1).
//!
//! Under node penalties `π` the edge costs are `w(a, b) = c(a, b) + π_a + π_b`. The least
//! 1-tree is a spanning tree on `1..n` plus node 0's two cheapest edges. For `a, b >= 1`,
//! `α(a, b) = w(a, b) - β(a, b)`, with `β(a, b)` the heaviest edge on the tree's path between
//! them (0 for a tree edge); for node 0, `α(0, b) = w(0, b)` less its second cheapest edge (0
//! for the two). On clustered instances the nearest neighbours of a node all lie in its
//! cluster, while the edges between clusters that good tours need are near in `α`.
//!
//! Complexity: `O(n^2)` time (Prim, [`super::one_tree`]'s spanning tree, then each node's `β` row in one pass over the tree in
//! the order Prim added its nodes), `O(n)` memory beside the `k` candidates a node.

use super::one_tree::SpanningTree;

/// Each node's `k` nodes of least `α` under penalties `pi` (ties by cost, then index),
/// cheapest cost first (as neighbour lists of [`super::neighbour_ils`] must be); `cost`
/// symmetric, infinite where there is no edge (never a candidate). Empty lists for `n < 3`;
/// `None` if the finite edges hold no 1-tree.
///
/// ```
/// use agvplan::algo::alpha_nearness::alpha_lists;
/// // Two clusters on a line: the edge between them (1, 2) is in every 1-tree.
/// let x: [f64; 4] = [0.0, 1.0, 10.0, 11.0];
/// let lists = alpha_lists(4, &|a: usize, b: usize| (x[a] - x[b]).abs(), &[0.0; 4], 1).unwrap();
/// assert_eq!(lists[1], vec![0]);
/// assert_eq!(lists[2], vec![3]);
/// ```
pub fn alpha_lists(
    n: usize,
    cost: &impl Fn(usize, usize) -> f64,
    pi: &[f64],
    k: usize,
) -> Option<Vec<Vec<usize>>> {
    if n < 3 || k == 0 {
        return Some(vec![Vec::new(); n]);
    }
    let w = |a: usize, b: usize| cost(a, b) + pi[a] + pi[b];
    let mut tree = SpanningTree::new(n);
    tree.solve(w)?;
    let second = second_cheapest_at_zero(n, &w);
    if !second.is_finite() {
        return None;
    }
    // Below zero only by rounding; an edge that is not there is never a candidate.
    let alpha = |weight: f64, heaviest: f64| {
        if weight.is_finite() {
            (weight - heaviest).max(0.0)
        } else {
            f64::INFINITY
        }
    };
    let mut beta = vec![f64::NEG_INFINITY; n];
    let mut mark = vec![usize::MAX; n];
    let mut lists = Vec::with_capacity(n);
    let mut row: Vec<(f64, f64, usize)> = Vec::with_capacity(n);
    for a in 0..n {
        row.clear();
        if a == 0 {
            row.extend((1..n).map(|b| (alpha(w(0, b), second), cost(0, b), b)));
        } else {
            heaviest_on_paths_from(&tree, a, &w, &mut beta, &mut mark);
            row.push((alpha(w(a, 0), second), cost(a, 0), 0));
            row.extend(
                (1..n)
                    .filter(|&b| b != a)
                    .map(|b| (alpha(w(a, b), beta[b]), cost(a, b), b)),
            );
        }
        row.retain(|e| e.0.is_finite());
        lists.push(least(&mut row, k));
    }
    Some(lists)
}

/// The `k` least entries of `row` by `(α, cost, index)`, then sorted by cost (ties by
/// index): `O(len)` selection, `O(k log k)` sorting.
fn least(row: &mut Vec<(f64, f64, usize)>, k: usize) -> Vec<usize> {
    let by_alpha = |x: &(f64, f64, usize), y: &(f64, f64, usize)| {
        x.0.total_cmp(&y.0)
            .then(x.1.total_cmp(&y.1))
            .then(x.2.cmp(&y.2))
    };
    if row.len() > k {
        row.select_nth_unstable_by(k - 1, by_alpha);
        row.truncate(k);
    }
    row.sort_unstable_by(|x, y| x.1.total_cmp(&y.1).then(x.2.cmp(&y.2)));
    row.iter().map(|&(_, _, b)| b).collect()
}

/// Node 0's second cheapest edge weight (its two cheapest are in the 1-tree).
fn second_cheapest_at_zero(n: usize, w: &impl Fn(usize, usize) -> f64) -> f64 {
    let (mut first, mut second) = (f64::INFINITY, f64::INFINITY);
    for b in 1..n {
        let c = w(0, b);
        if c < first {
            second = first;
            first = c;
        } else if c < second {
            second = c;
        }
    }
    second
}

/// `beta[b]`: the heaviest edge on `tree`'s path from `a` to each node `b >= 1` (`-inf` at
/// `a`). The path from `a` to the root first, then every other node from its parent in
/// Prim's order; `mark` tells the nodes of `a`'s path (holding `a`). `O(n)`.
fn heaviest_on_paths_from(
    tree: &SpanningTree,
    a: usize,
    w: &impl Fn(usize, usize) -> f64,
    beta: &mut [f64],
    mark: &mut [usize],
) {
    beta[a] = f64::NEG_INFINITY;
    mark[a] = a;
    let mut u = a;
    while tree.parent[u] != usize::MAX {
        let up = tree.parent[u];
        beta[up] = beta[u].max(w(u, up));
        mark[up] = a;
        u = up;
    }
    for &b in &tree.order {
        if mark[b] != a {
            let up = tree.parent[b];
            beta[b] = beta[up].max(w(up, b));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    /// `α` by definition: the least 1-tree forced to hold the edge, less the least 1-tree,
    /// by brute force (Kruskal with the edge taken first).
    fn alpha_by_definition(n: usize, w: &impl Fn(usize, usize) -> f64, a: usize, b: usize) -> f64 {
        let one_tree = |forced: Option<(usize, usize)>| -> f64 {
            let mut total = 0.0;
            // Node 0's two edges.
            let mut at_zero: Vec<(f64, usize)> = (1..n).map(|v| (w(0, v), v)).collect();
            at_zero.sort_by(|x, y| x.0.total_cmp(&y.0));
            let zero_forced = forced.filter(|&(p, _)| p == 0).map(|(_, q)| q);
            match zero_forced {
                Some(q) => {
                    let other = at_zero.iter().find(|&&(_, v)| v != q).unwrap().0;
                    total += w(0, q) + other;
                }
                None => total += at_zero[0].0 + at_zero[1].0,
            }
            let mut edges: Vec<(f64, usize, usize)> = (1..n)
                .flat_map(|p| (p + 1..n).map(move |q| (p, q)))
                .map(|(p, q)| (w(p, q), p, q))
                .collect();
            edges.sort_by(|x, y| x.0.total_cmp(&y.0));
            let mut comp: Vec<usize> = (0..n).collect();
            fn find(c: &mut [usize], v: usize) -> usize {
                let mut r = v;
                while c[r] != r {
                    r = c[r];
                }
                c[v] = r;
                r
            }
            if let Some((p, q)) = forced.filter(|&(p, _)| p != 0) {
                total += w(p, q);
                let (rp, rq) = (find(&mut comp, p), find(&mut comp, q));
                comp[rp] = rq;
            }
            for (c, p, q) in edges {
                let (rp, rq) = (find(&mut comp, p), find(&mut comp, q));
                if rp != rq {
                    comp[rp] = rq;
                    total += c;
                }
            }
            total
        };
        let (p, q) = (a.min(b), a.max(b));
        one_tree(Some((p, q))) - one_tree(None)
    }

    #[test]
    fn alpha_lists_hold_the_least_alpha_by_definition() {
        for seed in 0..20u64 {
            let mut rng = StdRng::seed_from_u64(seed);
            let n = 6 + (seed as usize % 7);
            let p: Vec<(f64, f64)> = (0..n)
                .map(|_| (rng.random_range(0.0..50.0), rng.random_range(0.0..50.0)))
                .collect();
            let pi: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
            let cost = |a: usize, b: usize| f64::hypot(p[a].0 - p[b].0, p[a].1 - p[b].1);
            let w = |a: usize, b: usize| cost(a, b) + pi[a] + pi[b];
            let k = 3;
            let lists = alpha_lists(n, &cost, &pi, k).unwrap();
            for (a, list) in lists.iter().enumerate() {
                let mut alphas: Vec<f64> = (0..n)
                    .filter(|&b| b != a)
                    .map(|b| alpha_by_definition(n, &w, a, b))
                    .collect();
                alphas.sort_by(f64::total_cmp);
                let kth = alphas[k - 1];
                assert_eq!(list.len(), k);
                for &b in list {
                    let alpha = alpha_by_definition(n, &w, a, b);
                    assert!(
                        alpha <= kth + 1e-9,
                        "seed {seed}: ({a}, {b}) α {alpha} > {kth}"
                    );
                }
                let costs: Vec<f64> = list.iter().map(|&b| cost(a, b)).collect();
                assert!(costs.windows(2).all(|c| c[0] <= c[1]), "sorted by cost");
            }
        }
    }

    #[test]
    fn missing_edges_are_never_candidates_and_a_cut_graph_has_no_lists() {
        // A 6-cycle's edges only.
        let ring = |a: usize, b: usize| {
            if (a + 1) % 6 == b || (b + 1) % 6 == a {
                1.0
            } else {
                f64::INFINITY
            }
        };
        let lists = alpha_lists(6, &ring, &[0.0; 6], 4).unwrap();
        for (a, list) in lists.iter().enumerate() {
            let mut sorted = list.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, {
                let mut ends = vec![(a + 1) % 6, (a + 5) % 6];
                ends.sort_unstable();
                ends
            });
        }
        // Two triangles, nothing between them.
        let apart = |a: usize, b: usize| if a / 3 == b / 3 { 1.0 } else { f64::INFINITY };
        assert!(alpha_lists(6, &apart, &[0.0; 6], 4).is_none());
    }
}
