//! Terminal reduction: the Pareto pieces between terminals, and a cache of them for replanning.
//!
//! Terminals are the start, the mandatory nodes and the end. Cut any walk at the first visit of
//! each target (mandatory node besides the start): each piece joins two terminals, and replacing
//! it by a piece between the same terminals that is no worse in both criteria keeps the walk
//! valid and no worse. So the Pareto-optimal pieces between terminal pairs, one bi-objective
//! label-setting search per terminal ([`pareto_paths`]), are all an exact engine needs.
//!
//! [`PieceCache`] keeps those searches across replans. After a change that only makes edges
//! costlier or removes them, a search stays exact at every node none of whose Pareto pieces uses
//! a changed edge: those pieces keep their costs and every other path only gets worse. A change
//! that makes an edge cheaper can create new Pareto pieces anywhere, so it empties the cache.

use super::lex_trees::LexTrees;
use super::piece_boxes::{piece_boxes, FrontBoxes};
use crate::algo::label_budget::LabelBudget;
use crate::algo::pareto_dijkstra::{
    pareto_paths, pareto_paths_to, ParetoPaths, Stopped, TargetBounds,
};
use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use std::collections::{HashMap, HashSet};
use std::sync::Arc;
use std::time::Instant;

/// One search per source terminal: the targets in `mission.targets()` order, then the start.
#[derive(Debug, Clone)]
pub struct ParetoTrees {
    pub targets: Vec<NodeId>,
    pub trees: Vec<Arc<ParetoPaths>>,
    /// Searches taken from a [`PieceCache`] rather than run.
    pub reused: usize,
    pub seconds: f64,
}

impl ParetoTrees {
    /// Bytes the searches hold (their labels and per-node lists).
    pub fn bytes(&self) -> u64 {
        self.trees
            .iter()
            .map(|t| {
                (t.labels.len() * std::mem::size_of::<crate::algo::pareto_dijkstra::Label>()
                    + t.at.iter().map(|a| 24 + 4 * a.len()).sum::<usize>()) as u64
            })
            .sum()
    }

    /// Runs a search from the start and from each target; labels beyond `max_distance` are
    /// not created (exact for every walk of distance at most `max_distance`). An error if the
    /// searches would hold more than `memory_limit` bytes of labels, or `cancel` stops them
    /// (read for its cancel token only: these searches have no deadline).
    pub fn compute(
        graph: &Graph,
        mission: &Mission,
        max_distance: f64,
        memory_limit: u64,
        cancel: Until,
    ) -> Result<ParetoTrees> {
        let no_deadline = cancel.with_at(None);
        Self::compute_until(
            graph,
            mission,
            max_distance,
            memory_limit,
            None,
            no_deadline,
        )?
        .ok_or(Error::Interrupted)
    }

    /// As [`ParetoTrees::compute`] and [`ParetoTrees::cached`] (with `cache`), stopping at
    /// `until`'s deadline too: `Ok(None)` if it passed first (a capped stage under a time
    /// limit then ends without a walk of its own), an error on a cancel request or the memory
    /// limit.
    pub fn compute_until(
        graph: &Graph,
        mission: &Mission,
        max_distance: f64,
        memory_limit: u64,
        cache: Option<&mut PieceCache>,
        until: Until,
    ) -> Result<Option<ParetoTrees>> {
        let max_distance = if cache.is_some() {
            f64::INFINITY
        } else {
            max_distance
        };
        let scope = SearchScope {
            lex: None,
            max_distance,
            front: None,
            until,
            memory_limit,
        };
        match Self::build(graph, mission, scope, cache) {
            Ok(trees) => Ok(Some(trees)),
            Err(Stopped::Deadline) if !until.cancelled() => Ok(None),
            Err(stopped) => Err(over_budget(stopped)),
        }
    }

    /// As [`ParetoTrees::compute`], only the pieces of walks below the `front`'s corners
    /// (the boxes of [`piece_boxes`], leg by leg) if there is a front, the completion bounds
    /// read off `lex`. Stops if `until` passes first or the searches would hold more than
    /// `memory_limit` bytes of labels.
    pub(crate) fn compute_in_boxes(
        graph: &Graph,
        mission: &Mission,
        lex: &LexTrees,
        max_distance: f64,
        front: Option<&FrontBoxes>,
        until: Until,
        memory_limit: u64,
    ) -> std::result::Result<ParetoTrees, Stopped> {
        let scope = SearchScope {
            lex: Some(lex),
            max_distance,
            front,
            until,
            memory_limit,
        };
        Self::build(graph, mission, scope, None)
    }

    /// As [`ParetoTrees::compute`] without a bound, taking still-valid searches from `cache`
    /// and storing the new ones there (the new ones within `memory_limit` bytes of labels; a
    /// search that `cancel` stopped is not stored).
    pub fn cached(
        graph: &Graph,
        mission: &Mission,
        cache: &mut PieceCache,
        memory_limit: u64,
        cancel: Until,
    ) -> Result<ParetoTrees> {
        let no_deadline = cancel.with_at(None);
        let unbounded = f64::INFINITY;
        Self::compute_until(
            graph,
            mission,
            unbounded,
            memory_limit,
            Some(cache),
            no_deadline,
        )?
        .ok_or(Error::Interrupted)
    }

    /// The searches of `mission` within `scope`, through `cache` if there is one.
    fn build(
        graph: &Graph,
        mission: &Mission,
        scope: SearchScope,
        mut cache: Option<&mut PieceCache>,
    ) -> std::result::Result<ParetoTrees, Stopped> {
        let SearchScope {
            lex,
            max_distance,
            front,
            until,
            memory_limit,
        } = scope;
        let started = Instant::now();
        let budget = LabelBudget::new(memory_limit);
        let targets: Vec<NodeId> = mission.targets().collect();
        let needed = mission.terminals();
        let (own_adjacency, own_costs);
        let (adjacency, costs) = match lex {
            Some(l) => (&l.adjacency, &l.costs),
            None => {
                own_adjacency = graph.adjacency();
                own_costs = graph.edge_costs();
                (&own_adjacency, &own_costs)
            }
        };
        let cost = |e: crate::graph::EdgeId| costs[e.index()];
        let mut reused = 0;
        let sources: Vec<NodeId> = targets.iter().chain([&mission.start]).copied().collect();
        if cache.is_none() {
            // Exact at the terminals only (target pruning), so not for the cache: a replan may
            // ask a search for a node that was not a terminal. Searches run in parallel.
            use rayon::prelude::*;
            let mut bounds = match lex {
                Some(l) => l.target_bounds(&needed, front.is_some()),
                None => TargetBounds::new(adjacency, &needed, cost, front.is_some()),
            };
            if let Some(front) = front {
                bounds.boxes = piece_boxes(&bounds, mission, &sources, front);
            }
            let trees: std::result::Result<Vec<_>, Stopped> = sources
                .par_iter()
                .map(|&source| {
                    let bounds = &bounds;
                    pareto_paths_to(
                        adjacency,
                        source,
                        cost,
                        max_distance,
                        bounds,
                        until,
                        &budget,
                    )
                    .map(Arc::new)
                })
                .collect();
            return Ok(ParetoTrees {
                targets,
                trees: trees?,
                reused,
                seconds: started.elapsed().as_secs_f64(),
            });
        }
        let trees = sources
            .iter()
            .map(|&source| {
                if let Some(c) = cache.as_deref_mut() {
                    if let Some(tree) = c.get(source, &needed) {
                        reused += 1;
                        return Ok(tree);
                    }
                }
                let tree = Arc::new(pareto_paths(
                    adjacency,
                    source,
                    cost,
                    max_distance,
                    until,
                    &budget,
                )?);
                if let Some(c) = cache.as_deref_mut() {
                    c.insert(tree.clone());
                }
                Ok(tree)
            })
            .collect::<std::result::Result<_, Stopped>>()?;
        Ok(ParetoTrees {
            targets,
            trees,
            reused,
            seconds: started.elapsed().as_secs_f64(),
        })
    }

    /// Index of the start's search.
    pub fn start_tree(&self) -> usize {
        self.targets.len()
    }

    /// Pareto pieces (label indices of search `from`) to node `to`, by increasing distance.
    pub fn pieces(&self, from: usize, to: NodeId) -> &[u32] {
        &self.trees[from].at[to.index()]
    }

    /// Pieces from each search to each target and to the end.
    pub fn piece_count(&self, end: NodeId) -> usize {
        (0..self.trees.len())
            .map(|i| {
                self.targets
                    .iter()
                    .chain([&end])
                    .map(|&t| self.pieces(i, t).len())
                    .sum::<usize>()
            })
            .sum()
    }
}

/// What bounds the searches of one [`ParetoTrees`]: the completion bounds' trees (`lex`), the
/// longest walk wanted, the front's boxes, the deadline and the memory for labels.
struct SearchScope<'a> {
    lex: Option<&'a LexTrees>,
    max_distance: f64,
    front: Option<&'a FrontBoxes>,
    until: Until,
    memory_limit: u64,
}

/// A cached search with the nodes at which it is still exact.
#[derive(Debug, Clone)]
struct CachedTree {
    tree: Arc<ParetoPaths>,
    exact_at: Vec<bool>,
}

/// Unbounded Pareto searches kept between replans on graphs with the same nodes.
#[derive(Debug, Clone, Default)]
pub struct PieceCache {
    trees: HashMap<NodeId, CachedTree>,
}

impl PieceCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of cached searches.
    pub fn len(&self) -> usize {
        self.trees.len()
    }

    /// Whether no search is kept.
    pub fn is_empty(&self) -> bool {
        self.trees.is_empty()
    }

    /// The search from `source`, if cached and exact at every node of `needed`.
    pub fn get(&self, source: NodeId, needed: &[NodeId]) -> Option<Arc<ParetoPaths>> {
        let c = self.trees.get(&source)?;
        needed
            .iter()
            .all(|v| c.exact_at[v.index()])
            .then(|| c.tree.clone())
    }

    fn insert(&mut self, tree: Arc<ParetoPaths>) {
        let exact_at = vec![true; tree.at.len()];
        self.trees
            .insert(tree.source, CachedTree { tree, exact_at });
    }

    /// Records that the edges between these node pairs were removed or made costlier: each
    /// search stays exact only at nodes none of whose pieces uses one of them.
    pub fn costlier(&mut self, edges: &[(NodeId, NodeId)]) {
        let changed: HashSet<(NodeId, NodeId)> =
            edges.iter().map(|&(u, v)| (u.min(v), u.max(v))).collect();
        if changed.is_empty() {
            return;
        }
        for c in self.trees.values_mut() {
            // Parents come before children in label order, so one pass marks every label whose
            // path crosses a changed edge.
            let labels = &c.tree.labels;
            let mut crosses = vec![false; labels.len()];
            for (i, l) in labels.iter().enumerate() {
                if l.parent != u32::MAX {
                    let p = labels[l.parent as usize];
                    let edge = (p.node.min(l.node), p.node.max(l.node));
                    crosses[i] = crosses[l.parent as usize] || changed.contains(&edge);
                }
            }
            for (v, at) in c.tree.at.iter().enumerate() {
                if at.iter().any(|&i| crosses[i as usize]) {
                    c.exact_at[v] = false;
                }
            }
        }
    }

    /// Records that some edge became cheaper: no cached search can be trusted.
    pub fn cheaper(&mut self) {
        self.trees.clear();
    }
}

/// The error of searches without a deadline that stopped: their budget, or a cancel request.
fn over_budget(stopped: Stopped) -> Error {
    match stopped {
        Stopped::Memory(o) => Error::PieceMemoryLimit { limit: o.limit },
        Stopped::Deadline => Error::Interrupted,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_search_is_kept_only_where_no_piece_crosses_a_changed_edge() {
        // a - b - c and a - d: blocking b-c spoils the pieces from a to c, not those to d.
        let g = crate::io::edgelist::parse("a b 1 0\nb c 1 0\na d 1 0\n", None).unwrap();
        let id = |l: &str| g.find(l).unwrap();
        let m = Mission::new(id("a"), id("a"), vec![id("c"), id("d")]);
        let mut cache = PieceCache::new();
        let first = ParetoTrees::cached(&g, &m, &mut cache, u64::MAX, Until::never()).unwrap();
        assert_eq!((first.reused, cache.len()), (0, 3));
        cache.costlier(&[(id("c"), id("b"))]);
        assert!(cache.get(id("a"), &[id("a"), id("d")]).is_some());
        assert!(cache.get(id("a"), &[id("c")]).is_none());
        // From d, every piece to c crosses b-c as well; d's piece to a does not.
        assert!(cache.get(id("d"), &[id("a")]).is_some());
        assert!(cache.get(id("d"), &[id("c")]).is_none());
        let again = ParetoTrees::cached(
            &g,
            &Mission::new(id("a"), id("a"), vec![id("d")]),
            &mut cache,
            u64::MAX,
            Until::never(),
        )
        .unwrap();
        assert_eq!(again.reused, 2);
        cache.cheaper();
        assert!(cache.is_empty());
    }
}
