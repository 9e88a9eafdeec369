//! The support graph of an LP point on the terminal multigraph: each terminal pair with the
//! sum of its pieces' values, and the implicit end-start step of an open walk as a pair of
//! value 1. Every separator reads the point through it, so a cut's crossings here are its
//! left-hand side with the closing step counted as a used edge (the cut's full `rhs`).

use super::Cut;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use std::collections::BTreeMap;

/// Pair values below this are left out of the support.
const ZERO: f64 = 1e-9;

/// The support of a point: terminal pairs `(a, b)`, `a < b`, with positive value.
#[derive(Debug, Clone)]
pub struct Support {
    /// Terminals.
    pub n: usize,
    /// Each pair's value (parallel pieces summed, the closing step included).
    pub pairs: BTreeMap<(usize, usize), f64>,
}

impl Support {
    /// The support of the point whose piece values are `values`.
    pub fn new(tg: &TerminalGraph, values: &[f64]) -> Self {
        let mut pairs: BTreeMap<(usize, usize), f64> = BTreeMap::new();
        for (p, &v) in tg.pieces.iter().zip(values) {
            if v > ZERO {
                *pairs.entry((p.a.min(p.b), p.a.max(p.b))).or_default() += v;
            }
        }
        if !tg.is_closed() {
            *pairs.entry((0, tg.end)).or_default() += 1.0;
        }
        Support {
            n: tg.nodes.len(),
            pairs,
        }
    }

    /// The value crossing the set whose members are marked in `inside`.
    pub fn crossing(&self, inside: &[bool]) -> f64 {
        self.pairs
            .iter()
            .filter(|(&(a, b), _)| inside[a] != inside[b])
            .map(|(_, &v)| v)
            .sum()
    }

    /// Each terminal's degree: the value of its pairs.
    pub fn degrees(&self) -> Vec<f64> {
        let mut degree = vec![0.0; self.n];
        for (&(a, b), &x) in &self.pairs {
            degree[a] += x;
            degree[b] += x;
        }
        degree
    }

    /// How far the point falls short of `cut` (at most zero when it meets it).
    pub fn shortfall(&self, cut: &Cut) -> f64 {
        let mut inside = vec![false; self.n];
        let mut lhs = 0.0;
        for (set, weight) in cut.weighted_sets() {
            inside.iter_mut().for_each(|b| *b = false);
            for &v in set {
                inside[v] = true;
            }
            lhs += weight * self.crossing(&inside);
        }
        cut.rhs - lhs
    }
}

/// The support read by neighbours, for cuts' left-hand sides in time proportional to their
/// sets' degrees rather than to the support's size.
pub struct Neighbours {
    adjacency: Vec<Vec<(usize, f64)>>,
    degree: Vec<f64>,
    mark: Vec<bool>,
}

impl Neighbours {
    /// The neighbours of `support`'s terminals.
    pub fn new(support: &Support) -> Self {
        let mut adjacency: Vec<Vec<(usize, f64)>> = vec![Vec::new(); support.n];
        for (&(a, b), &x) in &support.pairs {
            adjacency[a].push((b, x));
            adjacency[b].push((a, x));
        }
        Neighbours {
            adjacency,
            degree: support.degrees(),
            mark: vec![false; support.n],
        }
    }

    /// Each terminal's neighbours with the pair's value.
    pub fn adjacency(&self) -> &[Vec<(usize, f64)>] {
        &self.adjacency
    }

    /// Each terminal's degree ([`Support::degrees`]).
    pub fn degree(&self) -> &[f64] {
        &self.degree
    }

    /// How far the point falls short of `cut`, as [`Support::shortfall`].
    pub fn shortfall(&mut self, cut: &Cut) -> f64 {
        let mut lhs = 0.0;
        for (set, weight) in cut.weighted_sets() {
            for &v in set {
                self.mark[v] = true;
            }
            for &v in set {
                lhs += weight
                    * self.adjacency[v]
                        .iter()
                        .filter(|&&(w, _)| !self.mark[w])
                        .map(|&(_, x)| x)
                        .sum::<f64>();
            }
            for &v in set {
                self.mark[v] = false;
            }
        }
        cut.rhs - lhs
    }
}
