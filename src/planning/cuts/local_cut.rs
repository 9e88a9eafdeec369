//! Local cuts (Applegate, Bixby, Chvátal and Cook, "TSP cuts which do not conform to the
//! template paradigm", 2001; "The Traveling Salesman Problem: A Computational Study", 2006,
//! chapter 10), on chunks of at most [`CHUNK`] terminals.
//!
//! A chunk of neighbouring terminals is kept and every other terminal shrunk into one more
//! node, the rest. A tour of the model (the closing step of an open walk counted as an edge)
//! shrinks to a connected closed walk through every node of this small graph: a point of its
//! graphical TSP polyhedron. The shrunk point `x*` (`x*_ij` the value between nodes `i` and
//! `j`) is separated from that polyhedron exactly ([`super::shrunk_separation`]); an
//! inequality `a y >= b` found there holds for the image of every tour, and is lifted back:
//! `x*_ij = x(G_i : G_j) = (x(δ(G_i)) + x(δ(G_j)) - x(δ(G_i ∪ G_j))) / 2` for the nodes'
//! terminal sets `G`, so twice the cut is a weighted sum of crossings ([`Cut::weights`]); a
//! single terminal's crossing is its degree, 2, and moves to the right-hand side.
//!
//! Complexity: at most [`MAX_CHUNKS`] chunks a call, each at most
//! [`super::shrunk_separation::MAX_WALKS`] small LPs and oracle calls of `O(2^t t^2)` for `t`
//! terminals in the chunk.

use super::shrunk_separation::{separate_shrunk, ShrunkCut};
use super::support::{Neighbours, Support};
use super::{Cut, TerminalSet};
use crate::cancel::Until;
use crate::error::Result;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use std::collections::{BTreeMap, BTreeSet};

/// Terminals in a chunk, the rest not counted. On ts225's root, at the same 100 s, chunks of
/// 14 closed 85 % of the subtour bound's gap and chunks of 16 closed 94.5 %; chunks of 10 found
/// nothing (`formulations/README.md`).
pub const CHUNK: usize = 16;
/// Chunks tried a call.
pub const MAX_CHUNKS: usize = 96;
/// Cuts returned a call, at most.
pub const MAX_FOUND: usize = 24;

/// Local cuts violated at `values`, most violated first, at most one a chunk; the chunks are
/// grown from each terminal in turn until [`MAX_CHUNKS`] were tried, [`MAX_FOUND`] cuts found
/// or `until` passes.
pub fn local_cuts(tg: &TerminalGraph, values: &[f64], until: &Until) -> Result<Vec<Cut>> {
    let support = Support::new(tg, values);
    let chunks = Chunks::of(&support);
    let mut tried: BTreeSet<Vec<usize>> = BTreeSet::new();
    let mut found: Vec<(f64, Cut)> = Vec::new();
    for seed in 0..support.n {
        if tried.len() >= MAX_CHUNKS || found.len() >= MAX_FOUND || until.passed() {
            break;
        }
        let chunk = chunks.grown_from(seed);
        if chunk.len() < 3 || !tried.insert(chunk.clone()) {
            continue;
        }
        if let Some((violation, cut)) = separate_shrunk(&chunks.shrink(&chunk), until)? {
            found.push((violation, chunks.lift(&chunk, &cut)));
        }
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    Ok(found.into_iter().map(|(_, c)| c).collect())
}

/// The support read for chunks, with each terminal's neighbours.
struct Chunks<'s> {
    support: &'s Support,
    neighbours: Neighbours,
}

impl<'s> Chunks<'s> {
    fn of(support: &'s Support) -> Chunks<'s> {
        Chunks {
            support,
            neighbours: Neighbours::new(support),
        }
    }

    /// A chunk grown from `seed`, sorted: the terminal most joined to it added until it
    /// holds [`CHUNK`] terminals, or all but one (the rest), or nothing more is joined.
    fn grown_from(&self, seed: usize) -> Vec<usize> {
        let size = CHUNK.min(self.support.n - 1);
        let mut chunk = vec![seed];
        let mut joined: BTreeMap<usize, f64> = BTreeMap::new();
        let mut last = seed;
        while chunk.len() < size {
            for &(h, v) in &self.neighbours.adjacency()[last] {
                if !chunk.contains(&h) {
                    *joined.entry(h).or_default() += v;
                }
            }
            let most = joined
                .iter()
                .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(a.0)));
            let Some((&next, _)) = most else { break };
            joined.remove(&next);
            chunk.push(next);
            last = next;
        }
        chunk.sort_unstable();
        chunk
    }

    /// The point shrunk onto `chunk`'s terminals and the rest (the last node): the value
    /// between each pair of nodes.
    fn shrink(&self, chunk: &[usize]) -> Vec<Vec<f64>> {
        let t = chunk.len();
        let node = |v: usize| chunk.binary_search(&v).unwrap_or(t);
        let mut x = vec![vec![0.0; t + 1]; t + 1];
        for (&(a, b), &v) in &self.support.pairs {
            let (i, j) = (node(a), node(b));
            if i != j {
                x[i][j] += v;
                x[j][i] += v;
            }
        }
        x
    }

    /// The shrunk cut (`sum a_ij x*_ij >= b` over `i < j`) on `chunk`, lifted to the
    /// terminals as twice itself in crossings (module documentation). The rest is crossed as
    /// the chunk is, and the rest with terminal `v` as the chunk without `v`.
    fn lift(&self, chunk: &[usize], cut: &ShrunkCut) -> Cut {
        let t = chunk.len();
        let weight = |i: usize| -> i64 { (0..=t).filter(|&j| j != i).map(|j| cut.a[i][j]).sum() };
        let mut sets: Vec<(TerminalSet, i64)> = Vec::new();
        let mut rhs = 2 * cut.rhs;
        for i in 0..t {
            rhs -= 2 * weight(i); // a terminal's degree
        }
        if self.support.n - t == 1 {
            rhs -= 2 * weight(t);
        } else if weight(t) != 0 {
            sets.push((chunk.to_vec(), weight(t)));
        }
        for i in 0..t {
            for j in i + 1..=t {
                if cut.a[i][j] == 0 {
                    continue;
                }
                let union: TerminalSet = if j == t {
                    chunk.iter().copied().filter(|&v| v != chunk[i]).collect()
                } else {
                    vec![chunk[i], chunk[j]]
                };
                sets.push((union, -cut.a[i][j]));
            }
        }
        Cut {
            weights: sets.iter().map(|s| s.1 as i32).collect(),
            sets: sets.into_iter().map(|s| s.0).collect(),
            rhs: rhs as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::solvers::test_tours::{pair_point, random_tour};

    /// Two triangles at 1/2 joined by three paths at 1, on 8 terminals (6 and 7 on the path
    /// from 2 to 5): it meets every subtour cut and violates a comb.
    fn two_triangles() -> BTreeMap<(usize, usize), f64> {
        let mut pairs = BTreeMap::new();
        for (a, b) in [(0, 1), (0, 2), (1, 2), (3, 4), (3, 5), (4, 5)] {
            pairs.insert((a, b), 0.5);
        }
        for (a, b) in [(0, 3), (1, 4), (2, 6), (6, 7), (5, 7)] {
            pairs.insert((a, b), 1.0);
        }
        pairs
    }

    #[test]
    fn a_comb_violated_point_gives_a_local_cut_it_violates() {
        let tg = random_tour(1, 8, true);
        let pairs = two_triangles();
        let support = Support::new(&tg, &pair_point(&tg, &pairs));
        assert!(
            support.degrees().iter().all(|&d| (d - 2.0).abs() < 1e-9),
            "{:?}",
            support.degrees()
        );
        let cuts = local_cuts(&tg, &pair_point(&tg, &pairs), &Until::never()).unwrap();
        assert!(!cuts.is_empty());
        for cut in &cuts {
            assert!(support.shortfall(cut) > 1e-6, "{cut:?}");
        }
    }
}
