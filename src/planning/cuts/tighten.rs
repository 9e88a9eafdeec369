//! Tightening: combs already in the LP moved, one node at a time, to combs the new point
//! violates (Applegate, Bixby, Chvátal and Cook, *The Traveling Salesman Problem: A
//! Computational Study*, Princeton 2006, among its "cut metamorphoses"; in Concorde as
//! `CCtsp_tighten_lp`).
//! agvplan's own reading:
//!
//! A comb's slack at a point is `Σ_S x(δ(S)) - (3k + 1)` over its handle and teeth. Adding a
//! node `v` to a set `S` changes `x(δ(S))` by `x(δ(v)) - 2 x(v, S)`, taking it out by
//! `2 x(v, S - v) - x(δ(v))`; only nodes on a set's boundary can lower it. From each comb
//! of the LP that the point meets with slack below [`TIGHT`], the move that lowers the slack
//! most is made while one does, and up to five moves that keep it are made
//! when none does (each node and set once, so this ends). A move is made only if the result
//! is still a comb: teeth pairwise disjoint, each with a node in the handle and one outside,
//! the same odd number of them; so every tightened comb is valid for every tour.
//!
//! Complexity: `O(E k)` to start a comb of `k` teeth, then `O(B d)` a move for `B` boundary
//! nodes of degree `d` in the support, at most `n` moves.

use super::support::Support;
use super::Cut;
use crate::planning::reduction::terminal_graph::TerminalGraph;

/// Combs of the LP whose slack at the point is below this are tightened.
pub const TIGHT: f64 = 0.1;
/// Moves that keep the slack, at most, a comb.
const PLATEAU_MOVES: usize = 5;
/// A tightened comb is returned only when the point violates it by more than this.
const VIOLATION: f64 = 1e-6;

/// A comb being tightened: its sets (0 the handle) by membership, their crossings, and for
/// each tooth how many of its nodes are in the handle and outside it.
struct Moving<'s> {
    adjacency: &'s [Vec<(usize, f64)>],
    degree: &'s [f64],
    member: Vec<Vec<bool>>,
    crossing: Vec<f64>,
    tooth_of: Vec<Option<usize>>,
    in_handle: Vec<usize>,
    out_of_handle: Vec<usize>,
    /// Whether each node is a candidate of each set (on its boundary once).
    candidate: Vec<Vec<bool>>,
    candidates: Vec<Vec<usize>>,
    /// Whether each node has been moved in or out of each set already.
    moved: Vec<Vec<bool>>,
}

impl<'s> Moving<'s> {
    fn new(adjacency: &'s [Vec<(usize, f64)>], degree: &'s [f64], cut: &Cut) -> Moving<'s> {
        let n = adjacency.len();
        let sets = cut.sets.len();
        let mut member = vec![vec![false; n]; sets];
        let mut tooth_of = vec![None; n];
        for (s, set) in cut.sets.iter().enumerate() {
            for &v in set {
                member[s][v] = true;
                if s > 0 {
                    tooth_of[v] = Some(s);
                }
            }
        }
        let mut moving = Moving {
            adjacency,
            degree,
            crossing: vec![0.0; sets],
            in_handle: vec![0; sets],
            out_of_handle: vec![0; sets],
            candidate: vec![vec![false; n]; sets],
            candidates: vec![Vec::new(); sets],
            moved: vec![vec![false; n]; sets],
            member,
            tooth_of,
        };
        for (s, set) in cut.sets.iter().enumerate().skip(1) {
            for &v in set {
                if moving.member[0][v] {
                    moving.in_handle[s] += 1;
                } else {
                    moving.out_of_handle[s] += 1;
                }
            }
        }
        for (a, next) in adjacency.iter().enumerate() {
            for &(b, x) in next {
                for s in 0..sets {
                    if moving.member[s][a] != moving.member[s][b] {
                        moving.crossing[s] += x / 2.0; // each pair is seen from both ends
                        moving.mark(s, a);
                    }
                }
            }
        }
        moving
    }

    /// Makes `v` a candidate of set `s`.
    fn mark(&mut self, s: usize, v: usize) {
        if !std::mem::replace(&mut self.candidate[s][v], true) {
            self.candidates[s].push(v);
        }
    }

    /// The change in `x(δ(S))` if `v` moved in or out of set `s`.
    fn gain(&self, s: usize, v: usize) -> f64 {
        let link: f64 = self.adjacency[v]
            .iter()
            .filter(|&&(w, _)| self.member[s][w])
            .map(|&(_, x)| x)
            .sum();
        if self.member[s][v] {
            2.0 * link - self.degree[v]
        } else {
            self.degree[v] - 2.0 * link
        }
    }

    /// Whether moving `v` in or out of set `s` leaves a comb.
    fn allowed(&self, s: usize, v: usize) -> bool {
        let inside = self.member[s][v];
        match (s, self.tooth_of[v]) {
            // Into or out of the handle: the tooth holding `v` keeps a node on each side.
            (0, Some(t)) if inside => self.in_handle[t] >= 2,
            (0, Some(t)) => self.out_of_handle[t] >= 2,
            (0, None) => true,
            // Out of its tooth: the tooth keeps a node on each side of the handle.
            (t, Some(u)) if inside && u == t => {
                if self.member[0][v] {
                    self.in_handle[t] >= 2
                } else {
                    self.out_of_handle[t] >= 2
                }
            }
            // Into a tooth: only a node of no tooth.
            (_, None) => !inside,
            _ => false,
        }
    }

    /// Moves `v` in or out of set `s`.
    fn apply(&mut self, s: usize, v: usize) {
        self.crossing[s] += self.gain(s, v);
        let joins = !self.member[s][v];
        self.member[s][v] = joins;
        self.moved[s][v] = true;
        if s == 0 {
            if let Some(t) = self.tooth_of[v] {
                let (from, to) = if joins {
                    (&mut self.out_of_handle[t], &mut self.in_handle[t])
                } else {
                    (&mut self.in_handle[t], &mut self.out_of_handle[t])
                };
                *from -= 1;
                *to += 1;
            }
        } else {
            self.tooth_of[v] = joins.then_some(s);
            let count = if self.member[0][v] {
                &mut self.in_handle[s]
            } else {
                &mut self.out_of_handle[s]
            };
            if joins {
                *count += 1;
            } else {
                *count -= 1;
            }
        }
        for i in 0..self.adjacency[v].len() {
            let w = self.adjacency[v][i].0;
            self.mark(s, w);
        }
    }

    /// The allowed move not made yet that lowers the slack most: `(gain, set, node)`.
    fn best_move(&self) -> Option<(f64, usize, usize)> {
        let mut best: Option<(f64, usize, usize)> = None;
        for (s, candidates) in self.candidates.iter().enumerate() {
            for &v in candidates {
                if self.moved[s][v] || !self.allowed(s, v) {
                    continue;
                }
                let gain = self.gain(s, v);
                if best.is_none_or(|(g, _, _)| gain < g - 1e-12) {
                    best = Some((gain, s, v));
                }
            }
        }
        best
    }

    /// The comb as a cut, its sets sorted.
    fn cut(&self, rhs: f64) -> Cut {
        let sets = self
            .member
            .iter()
            .map(|m| (0..m.len()).filter(|&v| m[v]).collect())
            .collect();
        Cut { sets, rhs }
    }
}

/// The combs of `cuts` (handle and at least 3 teeth) that the point `values` meets with slack
/// below [`TIGHT`], tightened into combs it violates by more than `1e-6`; most violated first,
/// none repeated, none already in `cuts`.
pub fn tightened(tg: &TerminalGraph, values: &[f64], cuts: &[&Cut]) -> Vec<Cut> {
    let support = Support::new(tg, values);
    let (adjacency, degree) = support.adjacency();
    let mut found: Vec<(f64, Cut)> = Vec::new();
    for &cut in cuts {
        let k = cut.sets.len().saturating_sub(1);
        if k < 3 || cut.rhs != 3.0 * k as f64 + 1.0 {
            continue;
        }
        let mut moving = Moving::new(&adjacency, &degree, cut);
        let slack = |m: &Moving| m.crossing.iter().sum::<f64>() - cut.rhs;
        if slack(&moving) >= TIGHT {
            continue;
        }
        let mut plateau = 0;
        while let Some((gain, s, v)) = moving.best_move() {
            if gain < -1e-9 {
                moving.apply(s, v);
            } else if gain <= 1e-9 && plateau < PLATEAU_MOVES {
                plateau += 1;
                moving.apply(s, v);
            } else {
                break;
            }
        }
        let tight = moving.cut(cut.rhs);
        let shortfall = support.shortfall(&tight);
        if shortfall > VIOLATION
            && tight != *cut
            && !cuts.contains(&&tight)
            && !found.iter().any(|(_, c)| *c == tight)
        {
            found.push((shortfall, tight));
        }
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    found.into_iter().map(|(_, c)| c).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::cuts::block_comb::is_comb;
    use crate::planning::solvers::test_tours::random_tour;
    use std::collections::BTreeMap;

    #[test]
    fn a_comb_one_node_off_is_moved_onto_the_violated_one() {
        // The prism with paths: triangles {0, 1, 2} and {3, 4, 5} at 1/2, paths 0-6-3, 1-7-4,
        // 2-8-5 at 1. The comb with handle {0, 1, 2} and teeth {0, 6}, {1, 7}, {2, 8} is
        // violated by 1; with 3 and 4 in the first tooth too it is not (slack 0): tightening
        // takes one of them out again (each is crossed once less then).
        let tg = random_tour(1, 9, true);
        let half = [(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5)];
        let one = [(0, 6), (3, 6), (1, 7), (4, 7), (2, 8), (5, 8)];
        let pairs: BTreeMap<(usize, usize), f64> = half
            .iter()
            .map(|&e| (e, 0.5))
            .chain(one.iter().map(|&e| (e, 1.0)))
            .collect();
        let values: Vec<f64> = tg
            .pieces
            .iter()
            .map(|p| {
                pairs
                    .get(&(p.a.min(p.b), p.a.max(p.b)))
                    .copied()
                    .unwrap_or(0.0)
            })
            .collect();
        let off = Cut::comb(
            vec![0, 1, 2],
            vec![vec![0, 3, 4, 6], vec![1, 7], vec![2, 8]],
        );
        let support = Support::new(&tg, &values);
        assert!(support.shortfall(&off).abs() < 1e-9, "off by one: slack 0");
        let found = tightened(&tg, &values, &[&off]);
        assert_eq!(found.len(), 1, "{found:?}");
        assert!(
            (support.shortfall(&found[0]) - 1.0).abs() < 1e-9,
            "{found:?}"
        );
        assert!(is_comb(9, &found[0].sets[0], &found[0].sets[1..]));
        // A subtour cut and a comb the point meets with slack 2 are left alone.
        let slack = Cut::comb(
            vec![0, 1, 2, 3, 4, 5],
            vec![vec![0, 6], vec![1, 7], vec![2, 8]],
        );
        assert!((support.shortfall(&slack) + 2.0).abs() < 1e-9);
        assert!(tightened(&tg, &values, &[&Cut::subtour(vec![0, 1, 2]), &slack]).is_empty());
    }
}
