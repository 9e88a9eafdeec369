//! Fast blossoms: combs (eq. R4) whose teeth are single edges, separated at a point that
//! meets eq. R1 and R2 by the heuristic of Padberg and Hong (1980) on the fractional edges
//! (M. W. Padberg and S. Hong, "On the symmetric travelling salesman problem: a
//! computational study", Math. Programming Study 12, 1980). Complexity `O(E log E)` a
//! threshold, three thresholds.
//!
//! With handle `H` and an odd set `F` of edges crossing it, eq. R4's form
//! `x(δ(H)) + Σ_{e∈F} x(δ(e)) >= 3|F| + 1` is, under the degree equations
//! (`x(δ({a, b})) = 4 - 2 x_ab`), `x(δ(H) \ F) + Σ_{e∈F} (1 - x_e) >= 1`: the Chvátal-Gomory
//! cut of the degree equations over `H` and the bounds `0 <= x_e <= 1`, so it is valid for
//! every tour whether or not the edges of `F` share ends (Padberg and Rao's form). Parallel
//! pieces count as one edge; the closing step of an open walk is an edge of value 1.

use super::support::Support;
use super::Cut;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use petgraph::unionfind::UnionFind;
use std::collections::BTreeMap;

/// A comb with single-edge teeth: its handle and teeth (sets of terminals, sorted); as a cut,
/// the crossings of all of them sum to at least `3 k + 1` for `k` teeth (eq. R4).
#[derive(Debug, Clone, PartialEq)]
pub struct Blossom {
    /// The handle.
    pub handle: Vec<usize>,
    /// The teeth, each the two ends of an edge.
    pub teeth: Vec<Vec<usize>>,
}

/// The comb with handle `inside` and the edges `teeth` (each crossing it) as its teeth, if the
/// point `pair` violates it by more than `1e-6` and it has an odd number `k >= 3` of teeth.
fn violated_comb(
    pair: &BTreeMap<(usize, usize), f64>,
    inside: &[bool],
    teeth: &[(usize, usize)],
) -> Option<Blossom> {
    let k = teeth.len();
    if k < 3 || k.is_multiple_of(2) {
        return None;
    }
    let crossing = |inside: &dyn Fn(usize) -> bool| -> f64 {
        pair.iter()
            .filter(|(&(a, b), _)| inside(a) != inside(b))
            .map(|(_, &v)| v)
            .sum()
    };
    let mut lhs = crossing(&|v| inside[v]);
    for &(a, b) in teeth {
        lhs += crossing(&|v| v == a || v == b);
    }
    if lhs >= 3.0 * k as f64 + 1.0 - 1e-6 {
        return None;
    }
    let handle: Vec<usize> = (0..inside.len()).filter(|&v| inside[v]).collect();
    let mut teeth: Vec<Vec<usize>> = teeth
        .iter()
        .map(|&(a, b)| vec![a.min(b), a.max(b)])
        .collect();
    teeth.sort_unstable();
    Some(Blossom { handle, teeth })
}

/// Combs violated at a point that satisfies eq. R1 and R2, by the heuristic of Padberg and
/// Hong (1980): each handle is a component of the edges with `eps < x < 1 - eps`, its teeth
/// the edges with `x >= 1 - eps` and one end in it; a node outside shared by two teeth joins
/// the handle. An odd number `k >= 3` of disjoint teeth gives a comb, kept if the point
/// violates it (checked on the point, so the thresholds `eps` only steer the search).
/// Parallel pieces count as one edge.
pub fn blossoms(tg: &TerminalGraph, values: &[f64]) -> Vec<Blossom> {
    let n = tg.nodes.len();
    let pair = Support::new(tg, values).pairs;
    let mut found: Vec<Blossom> = Vec::new();
    for eps in [1e-6, 0.1, 0.3] {
        let mut sets = UnionFind::<usize>::new(n);
        let mut fractional = vec![false; n];
        for (&(a, b), &v) in &pair {
            if v > eps && v < 1.0 - eps {
                sets.union(a, b);
                fractional[a] = true;
                fractional[b] = true;
            }
        }
        let mut handles: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for v in (0..n).filter(|&v| fractional[v]) {
            handles.entry(sets.find_mut(v)).or_default().push(v);
        }
        for handle in handles.into_values() {
            let mut inside = vec![false; n];
            for &v in &handle {
                inside[v] = true;
            }
            // Teeth; an outside node shared by two teeth joins the handle, until none is.
            let teeth = loop {
                let teeth: Vec<(usize, usize)> = pair
                    .iter()
                    .filter(|&(&(a, b), &v)| v >= 1.0 - eps && inside[a] != inside[b])
                    .map(|(&(a, b), _)| if inside[a] { (a, b) } else { (b, a) })
                    .collect();
                let mut outside: Vec<usize> = teeth.iter().map(|t| t.1).collect();
                outside.sort_unstable();
                let shared: Vec<usize> = outside
                    .windows(2)
                    .filter(|w| w[0] == w[1])
                    .map(|w| w[0])
                    .collect();
                if shared.is_empty() {
                    break teeth;
                }
                for v in shared {
                    inside[v] = true;
                }
            };
            let mut inner: Vec<usize> = teeth.iter().map(|t| t.0).collect();
            inner.sort_unstable();
            let disjoint = inner.windows(2).all(|w| w[0] != w[1]);
            let k = teeth.len();
            if k < 3 || k % 2 == 0 || !disjoint || inside.iter().all(|&i| i) {
                continue;
            }
            if let Some(cut) = violated_comb(&pair, &inside, &teeth) {
                if !found.contains(&cut) {
                    found.push(cut);
                }
            }
        }
    }
    found
}

impl Blossom {
    /// The blossom as a cut (eq. R4).
    pub fn into_cut(self) -> Cut {
        Cut::comb(self.handle, self.teeth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::solvers::test_tours::{permute, random_tour};

    /// The crossings of the blossom's sets at the point with these pair values, less `3 k + 1`.
    fn slack(cut: &Blossom, value: &dyn Fn(usize, usize) -> f64, n: usize) -> f64 {
        let crossing = |set: &[usize]| -> f64 {
            let mut c = 0.0;
            for a in 0..n {
                for b in a + 1..n {
                    if set.contains(&a) != set.contains(&b) {
                        c += value(a, b);
                    }
                }
            }
            c
        };
        let k = cut.teeth.len() as f64;
        crossing(&cut.handle) + cut.teeth.iter().map(|t| crossing(t)).sum::<f64>() - (3.0 * k + 1.0)
    }

    #[test]
    fn the_prism_point_violates_a_blossom_that_every_tour_meets() {
        // Triangles 0-1-2 and 3-4-5 at 1/2, edges 0-3, 1-4, 2-5 at 1: every degree 2, every
        // subtour cut met, and the blossom with handle {0, 1, 2} violated (4 against 10).
        let tg = random_tour(1, 6, true);
        let half = [(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5)];
        let one = [(0, 3), (1, 4), (2, 5)];
        let prism = |a: usize, b: usize| {
            let e = (a.min(b), a.max(b));
            if half.contains(&e) {
                0.5
            } else if one.contains(&e) {
                1.0
            } else {
                0.0
            }
        };
        let values: Vec<f64> = tg.pieces.iter().map(|p| prism(p.a, p.b)).collect();
        let found = blossoms(&tg, &values);
        assert!(!found.is_empty());
        for cut in &found {
            assert!(slack(cut, &prism, 6) < -0.5, "{cut:?}");
            assert_eq!(cut.teeth.len(), 3, "{cut:?}");
            // Every tour through the 6 nodes meets it (the 120 orders from node 0: each of the
            // 60 cycles both ways).
            let mut order = [1, 2, 3, 4, 5];
            let mut tours = 0;
            permute(&mut order, 0, &mut |o| {
                let cycle: Vec<usize> = std::iter::once(0).chain(o.iter().copied()).collect();
                let used = |a: usize, b: usize| -> f64 {
                    let hit = (0..6).any(|i| {
                        let (u, v) = (cycle[i], cycle[(i + 1) % 6]);
                        (u.min(v), u.max(v)) == (a.min(b), a.max(b))
                    });
                    f64::from(u8::from(hit))
                };
                assert!(slack(cut, &used, 6) >= -1e-9, "{cut:?} cuts off {cycle:?}");
                tours += 1;
            });
            assert_eq!(tours, 120);
        }
        // A tour violates nothing.
        let tour: Vec<f64> = tg
            .pieces
            .iter()
            .map(|p| f64::from(u8::from(p.b == p.a + 1 || (p.a, p.b) == (0, 5))))
            .collect();
        assert!(blossoms(&tg, &tour).is_empty());
    }
}
