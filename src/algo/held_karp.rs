//! Held-Karp dynamic programming over subsets, for the order in which to visit targets.
//!
//! Given the cost of going from the start to each target, between targets and from each target
//! to the end (each typically a shortest-path cost), finds the cheapest order to visit all
//! targets. Complexity `O(2^k k^2)` time and `O(2^k k)` memory for `k` targets.
//! Reference: M. Held and R. M. Karp, "A dynamic programming approach to sequencing problems",
//! J. SIAM 10 (1962).

use super::dijkstra::{dijkstra_with_adjacency, ShortestPaths};
use super::PathCost;
use crate::graph::{EdgeId, Graph, NodeId};
use crate::mission::Mission;
use std::cmp::Ordering;

/// Largest number of targets accepted (2^20 subsets).
pub const MAX_TARGETS: usize = 20;

/// A state not reached.
const NONE: u8 = u8::MAX;
/// A state reached straight from the start.
const FROM_START: u8 = u8::MAX - 1;

/// Cheapest visiting order of `k` targets: returns `(total cost, order)`, or `None` when some
/// leg is impossible (`None` costs). `k = 0` gives the direct start-to-end cost.
///
/// ```
/// use agvplan::algo::held_karp::held_karp;
/// // start 0, targets at 1 and 2 on a line, end at 3: go 1 then 2.
/// let pos = [1.0, 2.0];
/// let (cost, order) = held_karp(2, |i| Some(pos[i]), |i, j| Some((pos[i] - pos[j]) as f64).map(f64::abs),
///     |i| Some(3.0 - pos[i]), Some(3.0)).unwrap();
/// assert_eq!((cost, order), (3.0, vec![0, 1]));
/// ```
pub fn held_karp<C: PathCost>(
    k: usize,
    from_start: impl Fn(usize) -> Option<C>,
    between: impl Fn(usize, usize) -> Option<C>,
    to_end: impl Fn(usize) -> Option<C>,
    start_to_end: Option<C>,
) -> Option<(C, Vec<usize>)> {
    assert!(k <= MAX_TARGETS, "held_karp: at most {MAX_TARGETS} targets");
    if k == 0 {
        return start_to_end.map(|c| (c, Vec::new()));
    }
    let full = (1usize << k) - 1;
    let less = |a: &C, b: &C| a.total_cmp(b) == Ordering::Less;
    // best[mask * k + j]: cheapest walk from the start through exactly the targets in `mask`,
    // ending at target j (j in mask), valid where `parent` is not NONE. Each state is pulled
    // from those one target smaller, read in a row of `k`, where pushing to the larger subsets
    // wrote all over a table far larger than the caches at 20 targets (a street front at 20
    // mandatory nodes took 13.1 s instead of 18.2 s). Ties keep the smallest predecessor, as
    // pushing in order did.
    let mut best: Vec<C> = vec![C::infinity(); (full + 1) * k];
    let mut parent: Vec<u8> = vec![NONE; (full + 1) * k];
    // An impossible leg costs infinity: it never wins, so the inner loop needs no test.
    let legs: Vec<C> = (0..k * k)
        .map(|x| between(x / k, x % k).unwrap_or_else(C::infinity))
        .collect();
    for mask in 1..=full {
        let mut ends = mask;
        while ends != 0 {
            let j = ends.trailing_zeros() as usize;
            ends &= ends - 1;
            let slot = mask * k + j;
            let before = mask ^ (1 << j);
            if before == 0 {
                if let Some(c) = from_start(j) {
                    best[slot] = c;
                    parent[slot] = FROM_START;
                }
                continue;
            }
            let (mut cost, mut from_best) = (C::infinity(), NONE);
            let mut from = before;
            while from != 0 {
                let i = from.trailing_zeros() as usize;
                from &= from - 1;
                let cand = best[before * k + i] + legs[i * k + j];
                if less(&cand, &cost) {
                    cost = cand;
                    from_best = i as u8;
                }
            }
            best[slot] = cost;
            parent[slot] = from_best;
        }
    }
    let mut answer: Option<(C, usize)> = None;
    for j in 0..k {
        if parent[full * k + j] == NONE {
            continue;
        }
        if let Some(e) = to_end(j) {
            let total = best[full * k + j] + e;
            if answer.is_none_or(|(old, _)| less(&total, &old)) {
                answer = Some((total, j));
            }
        }
    }
    let (total, mut last) = answer?;
    let mut order = vec![last];
    let mut mask = full;
    while parent[mask * k + last] != FROM_START {
        let p = parent[mask * k + last] as usize;
        mask &= !(1 << last);
        last = p;
        order.push(last);
    }
    order.reverse();
    Some((total, order))
}
/// Shortest-path trees under one edge cost from some terminals of a mission (Dijkstra), so
/// that the searches one solve needs each run once, and the cheapest walk over them.
#[derive(Debug, Clone)]
pub struct TerminalTrees<C> {
    /// The sources, sorted.
    sources: Vec<NodeId>,
    /// `trees[i]`: the tree from `sources[i]`.
    trees: Vec<ShortestPaths<C>>,
}

impl<C: PathCost + Send + Sync> TerminalTrees<C> {
    /// The trees from each of `sources` (duplicates taken once), on a graph given by its
    /// adjacency ([`Graph::adjacency`]). `O(|sources| (V + E) log V)`, the searches in parallel.
    pub fn compute(
        adjacency: &[Vec<(NodeId, EdgeId)>],
        sources: &[NodeId],
        cost: impl Fn(EdgeId) -> C + Copy + Sync,
    ) -> Self {
        use rayon::prelude::*;
        let mut sources = sources.to_vec();
        sources.sort();
        sources.dedup();
        let trees = sources
            .par_iter()
            .map(|&t| dijkstra_with_adjacency(adjacency, t, cost))
            .collect();
        Self { sources, trees }
    }

    /// The trees a walk of `mission` needs: from the start and from each target.
    pub fn for_walk(
        adjacency: &[Vec<(NodeId, EdgeId)>],
        mission: &Mission,
        cost: impl Fn(EdgeId) -> C + Copy + Sync,
    ) -> Self {
        let sources: Vec<NodeId> = mission.targets().chain([mission.start]).collect();
        Self::compute(adjacency, &sources, cost)
    }

    /// The tree from `source`, if it is one of the sources.
    pub fn tree(&self, source: NodeId) -> Option<&ShortestPaths<C>> {
        self.sources
            .binary_search(&source)
            .ok()
            .map(|i| &self.trees[i])
    }

    /// The cheapest walk of `mission` (its start and targets among the sources): [`held_karp`]
    /// over the targets, the legs expanded. `None` when a terminal is unreachable.
    ///
    /// # Panics
    /// If the start or a target is not a source.
    pub fn walk(&self, mission: &Mission) -> Option<(C, Vec<NodeId>)> {
        let targets: Vec<NodeId> = mission.targets().collect();
        let tree = |v: NodeId| self.tree(v).expect("the walk's terminals are sources");
        let from_start = tree(mission.start);
        let from_target: Vec<&ShortestPaths<C>> = targets.iter().map(|&t| tree(t)).collect();
        let (total, order) = held_karp(
            targets.len(),
            |j| from_start.cost[targets[j].index()],
            |i, j| from_target[i].cost[targets[j].index()],
            |j| from_target[j].cost[mission.end.index()],
            from_start.cost[mission.end.index()],
        )?;
        let mut walk = vec![mission.start];
        let mut legs: Vec<(&ShortestPaths<C>, NodeId)> = Vec::new();
        let mut tree = from_start;
        for &j in &order {
            legs.push((tree, targets[j]));
            tree = from_target[j];
        }
        legs.push((tree, mission.end));
        for (tree, to) in legs {
            let path = tree.path_to(to)?;
            walk.extend_from_slice(&path[1..]);
        }
        Some((total, walk))
    }
}

/// The cheapest walk of a mission under the additive edge cost `cost`, without a pass limit:
/// shortest paths from the start and from each target (Dijkstra), then [`held_karp`] over the
/// targets, the legs expanded. Exact: cut a walk at the first visit of each target and replace
/// each piece by a cheapest path between its ends. `None` when a terminal is unreachable.
/// Complexity `O(k (V + E) log V + 2^k k^2)` for `k` targets (at most [`MAX_TARGETS`]),
/// the Dijkstras in parallel. [`TerminalTrees`] keeps the trees for other walks.
pub fn terminal_walk<C: PathCost + Send + Sync>(
    graph: &Graph,
    mission: &Mission,
    cost: impl Fn(EdgeId) -> C + Copy + Sync,
) -> Option<(C, Vec<NodeId>)> {
    TerminalTrees::for_walk(&graph.adjacency(), mission, cost).walk(mission)
}
