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

use super::support::{Neighbours, Support};
use super::Cut;
use std::collections::{BTreeMap, BTreeSet};

/// Combs of the LP whose slack at the point is below this are tightened.
pub const TIGHT: f64 = 0.1;
/// Moves that keep the slack, at most, a comb.
const PLATEAU_MOVES: usize = 5;
/// A tightened comb is returned only when the point violates it by more than this.
const VIOLATION: f64 = 1e-6;

/// A comb being tightened: its handle and teeth (each node in at most one tooth), their
/// crossings (0 the handle's), and for each tooth how many of its nodes are in the handle
/// and outside it. Sparse, so a comb costs what its sets and their neighbours hold.
struct Moving<'s> {
    adjacency: &'s [Vec<(usize, f64)>],
    degree: &'s [f64],
    handle: BTreeSet<usize>,
    tooth_of: BTreeMap<usize, usize>,
    crossing: Vec<f64>,
    in_handle: Vec<usize>,
    out_of_handle: Vec<usize>,
    /// Each set's candidates (its boundary, as it grows), and which they are.
    candidates: Vec<Vec<usize>>,
    candidate: BTreeSet<(usize, usize)>,
    /// The (set, node) moves made already.
    moved: BTreeSet<(usize, usize)>,
}

impl<'s> Moving<'s> {
    /// The comb `cut` to move; `None` if its teeth are not pairwise disjoint, each meeting the
    /// handle and leaving it (a blossom in Padberg and Rao's form may have teeth that share
    /// an end: valid, but not a comb to move).
    fn new(adjacency: &'s [Vec<(usize, f64)>], degree: &'s [f64], cut: &Cut) -> Option<Moving<'s>> {
        let sets = cut.sets.len();
        let mut moving = Moving {
            adjacency,
            degree,
            handle: cut.sets[0].iter().copied().collect(),
            tooth_of: BTreeMap::new(),
            crossing: vec![0.0; sets],
            in_handle: vec![0; sets],
            out_of_handle: vec![0; sets],
            candidates: vec![Vec::new(); sets],
            candidate: BTreeSet::new(),
            moved: BTreeSet::new(),
        };
        for (s, set) in cut.sets.iter().enumerate().skip(1) {
            for &v in set {
                if moving.tooth_of.insert(v, s).is_some() {
                    return None;
                }
                if moving.handle.contains(&v) {
                    moving.in_handle[s] += 1;
                } else {
                    moving.out_of_handle[s] += 1;
                }
            }
            if moving.in_handle[s] == 0 || moving.out_of_handle[s] == 0 {
                return None;
            }
        }
        for (s, set) in cut.sets.iter().enumerate() {
            for &v in set {
                for &(w, x) in &adjacency[v] {
                    if !moving.member(s, w) {
                        moving.crossing[s] += x;
                        moving.mark(s, v);
                        moving.mark(s, w);
                    }
                }
            }
        }
        Some(moving)
    }

    /// Whether `v` is in set `s`.
    fn member(&self, s: usize, v: usize) -> bool {
        if s == 0 {
            self.handle.contains(&v)
        } else {
            self.tooth_of.get(&v) == Some(&s)
        }
    }

    /// Makes `v` a candidate of set `s`.
    fn mark(&mut self, s: usize, v: usize) {
        if self.candidate.insert((s, v)) {
            self.candidates[s].push(v);
        }
    }

    /// The change in `x(δ(S))` if `v` moved in or out of set `s`.
    fn gain(&self, s: usize, v: usize) -> f64 {
        let link: f64 = self.adjacency[v]
            .iter()
            .filter(|&&(w, _)| self.member(s, w))
            .map(|&(_, x)| x)
            .sum();
        if self.member(s, v) {
            2.0 * link - self.degree[v]
        } else {
            self.degree[v] - 2.0 * link
        }
    }

    /// Whether moving `v` in or out of set `s` leaves a comb.
    fn allowed(&self, s: usize, v: usize) -> bool {
        let inside = self.member(s, v);
        match (s, self.tooth_of.get(&v).copied()) {
            // Into or out of the handle: the tooth holding `v` keeps a node on each side.
            (0, Some(t)) if inside => self.in_handle[t] >= 2,
            (0, Some(t)) => self.out_of_handle[t] >= 2,
            (0, None) => true,
            // Out of its tooth: the tooth keeps a node on each side of the handle.
            (t, Some(u)) if u == t => {
                if self.handle.contains(&v) {
                    self.in_handle[t] >= 2
                } else {
                    self.out_of_handle[t] >= 2
                }
            }
            // Into a tooth: only a node of no tooth.
            (_, None) => true,
            _ => false,
        }
    }

    /// Moves `v` in or out of set `s`.
    fn apply(&mut self, s: usize, v: usize) {
        self.crossing[s] += self.gain(s, v);
        let joins = !self.member(s, v);
        self.moved.insert((s, v));
        if s == 0 {
            if joins {
                self.handle.insert(v);
            } else {
                self.handle.remove(&v);
            }
            if let Some(&t) = self.tooth_of.get(&v) {
                let (from, to) = if joins {
                    (&mut self.out_of_handle[t], &mut self.in_handle[t])
                } else {
                    (&mut self.in_handle[t], &mut self.out_of_handle[t])
                };
                *from -= 1;
                *to += 1;
            }
        } else {
            if joins {
                self.tooth_of.insert(v, s);
            } else {
                self.tooth_of.remove(&v);
            }
            let count = if self.handle.contains(&v) {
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
                if self.moved.contains(&(s, v)) || !self.allowed(s, v) {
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
        let mut sets: Vec<Vec<usize>> = vec![Vec::new(); self.crossing.len()];
        sets[0] = self.handle.iter().copied().collect();
        for (&v, &t) in &self.tooth_of {
            sets[t].push(v);
        }
        let weights = vec![1; sets.len()];
        Cut { sets, weights, rhs }
    }
}

/// The combs of `cuts` (handle and at least 3 disjoint teeth) that the point `values` meets with slack
/// below [`TIGHT`], tightened into combs it violates by more than `1e-6`; most violated first,
/// none repeated, none already in `cuts`.
pub fn tightened(support: &Support, cuts: &[&Cut]) -> Vec<Cut> {
    let mut neighbours = Neighbours::new(support);
    let mut found: Vec<(f64, Cut)> = Vec::new();
    for &cut in cuts {
        let k = cut.sets.len().saturating_sub(1);
        if k < 3
            || !cut.is_unweighted()
            || cut.rhs != 3.0 * k as f64 + 1.0
            || -neighbours.shortfall(cut) >= TIGHT
        {
            continue;
        }
        let Some(mut moving) = Moving::new(neighbours.adjacency(), neighbours.degree(), cut) else {
            continue;
        };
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
        let shortfall = neighbours.shortfall(&tight);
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
    use crate::planning::solvers::test_tours::{pair_point, random_tour};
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
        let values = pair_point(&tg, &pairs);
        let off = Cut::comb(
            vec![0, 1, 2],
            vec![vec![0, 3, 4, 6], vec![1, 7], vec![2, 8]],
        );
        let support = Support::new(&tg, &values);
        assert!(support.shortfall(&off).abs() < 1e-9, "off by one: slack 0");
        let found = tightened(&support, &[&off]);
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
        assert!(tightened(&support, &[&Cut::subtour(vec![0, 1, 2]), &slack]).is_empty());
    }
}
