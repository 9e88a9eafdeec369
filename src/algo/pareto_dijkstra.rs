//! One-to-all bi-objective shortest paths (label setting): every Pareto-optimal
//! `(distance, preference)` cost from a source to each node, each with a path.
//!
//! Labels are taken from a heap in lexicographic order; a label is kept (made permanent) only
//! if its preference is below that of every label already kept at its node, so the kept labels
//! of a node are exactly its Pareto set (one path per distinct cost vector). Complexity
//! `O(L log L + L deg)` for `L` labels created. Reference: E. Q. V. Martins, "On a
//! multicriteria shortest path problem", EJOR 16 (1984); the dominance test by the last kept
//! preference is that of BOA* (Hernandez et al., "A simple and fast bi-objective search
//! algorithm", ICAPS 2020).

use crate::graph::{EdgeId, NodeId};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A kept label: the costs of one Pareto-optimal path, and the label it extends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Label {
    /// Distance of the path to `node`.
    pub distance: f64,
    /// Preference of the path to `node`.
    pub preference: f64,
    /// Where the path ends.
    pub node: NodeId,
    /// Index of the previous label on the path, `u32::MAX` at the source.
    pub parent: u32,
}

/// All Pareto-optimal labels from one source.
#[derive(Debug, Clone)]
pub struct ParetoPaths {
    /// The searches' root.
    pub source: NodeId,
    /// Every non-dominated label, at every node.
    pub labels: Vec<Label>,
    /// Kept labels of each node, by increasing distance (so decreasing preference).
    pub at: Vec<Vec<u32>>,
}

impl ParetoPaths {
    /// Node sequence of the path of label `i`.
    pub fn path(&self, mut i: u32) -> Vec<NodeId> {
        let mut out = Vec::new();
        while i != u32::MAX {
            let l = self.labels[i as usize];
            out.push(l.node);
            i = l.parent;
        }
        out.reverse();
        out
    }
}

struct Entry {
    distance: f64,
    preference: f64,
    node: NodeId,
    parent: u32,
}

impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    // Reversed for a min-heap; ties by node then parent, so the result is deterministic.
    fn cmp(&self, o: &Self) -> Ordering {
        o.distance
            .total_cmp(&self.distance)
            .then(o.preference.total_cmp(&self.preference))
            .then(o.node.cmp(&self.node))
            .then(o.parent.cmp(&self.parent))
    }
}

/// Pareto sets from `source`; labels with distance above `max_distance` are not created.
pub fn pareto_paths(
    adjacency: &[Vec<(NodeId, EdgeId)>],
    source: NodeId,
    cost: impl Fn(EdgeId) -> (f64, f64),
    max_distance: f64,
) -> ParetoPaths {
    let n = adjacency.len();
    let mut best_pref = vec![f64::INFINITY; n];
    let mut labels: Vec<Label> = Vec::new();
    let mut at: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut heap = BinaryHeap::new();
    heap.push(Entry {
        distance: 0.0,
        preference: 0.0,
        node: source,
        parent: u32::MAX,
    });
    while let Some(e) = heap.pop() {
        let v = e.node.index();
        // Weakly dominated by a kept label (same or smaller distance, no larger preference).
        if e.preference >= best_pref[v] {
            continue;
        }
        best_pref[v] = e.preference;
        let id = labels.len() as u32;
        labels.push(Label {
            distance: e.distance,
            preference: e.preference,
            node: e.node,
            parent: e.parent,
        });
        at[v].push(id);
        for &(w, edge) in &adjacency[v] {
            let (dd, dp) = cost(edge);
            let (d, p) = (e.distance + dd, e.preference + dp);
            if d <= max_distance && p < best_pref[w.index()] {
                heap.push(Entry {
                    distance: d,
                    preference: p,
                    node: w,
                    parent: id,
                });
            }
        }
    }
    ParetoPaths { source, labels, at }
}
