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
    search(adjacency, source, cost, max_distance, None, None).expect("no deadline")
}

/// Completion bounds to a set of targets (one Dijkstra per target and criterion) for
/// [`pareto_paths_to`], and the slacks of boxes that every wanted piece lies in one of.
#[derive(Debug, Clone)]
pub struct TargetBounds {
    /// The targets.
    pub targets: Vec<NodeId>,
    /// `preference[i][v]`: the least preference of a path from node `v` to target `i`
    /// (infinite if none).
    pub preference: Vec<Vec<f64>>,
    /// `distance[i][v]`, likewise (empty without boxes).
    pub distance: Vec<Vec<f64>>,
    /// Slacks `(distance, preference)` of boxes: a wanted piece from `a` to target `t`
    /// exceeds the least distance and the least preference between them by at most the
    /// slacks of one of them (none: every piece is wanted).
    pub slacks: Vec<(f64, f64)>,
}

impl TargetBounds {
    /// The bounds on a graph whose edges can be walked both ways, with the pieces' box
    /// `slacks`. `O(|targets| m log n)`.
    pub fn new(
        adjacency: &[Vec<(NodeId, EdgeId)>],
        targets: &[NodeId],
        cost: impl Fn(EdgeId) -> (f64, f64) + Copy,
        slacks: Vec<(f64, f64)>,
    ) -> Self {
        let least = |criterion: fn((f64, f64)) -> f64| -> Vec<Vec<f64>> {
            targets
                .iter()
                .map(|&t| {
                    crate::algo::dijkstra::dijkstra_with_adjacency(adjacency, t, |e| {
                        criterion(cost(e))
                    })
                    .cost
                    .into_iter()
                    .map(|c| c.unwrap_or(f64::INFINITY))
                    .collect()
                })
                .collect()
        };
        Self {
            targets: targets.to_vec(),
            preference: least(|c| c.1),
            distance: if slacks.is_empty() {
                Vec::new()
            } else {
                least(|c| c.0)
            },
            slacks,
        }
    }
}

/// As [`pareto_paths`], exact at the `bounds`' targets only, for the pieces in the bounds'
/// boxes if it has some. A label is dropped when, for every target, its every extension there is
/// either dominated by a kept label of no more distance (the heap order: the target's least
/// preference so far is below the label's preference plus its least completion), or outside
/// every box (the label's cost plus its least completion exceeds the least cost from the
/// source by more than the box's slack in a criterion). Comparisons allow `1e-9` relative, so float summation order cannot
/// drop a wanted cost. Target pruning after Pulse and BOA* (Hernandez et al., ICAPS 2020).
/// `None` if `until` passes first.
pub fn pareto_paths_to(
    adjacency: &[Vec<(NodeId, EdgeId)>],
    source: NodeId,
    cost: impl Fn(EdgeId) -> (f64, f64),
    max_distance: f64,
    bounds: &TargetBounds,
    until: Option<std::time::Instant>,
) -> Option<ParetoPaths> {
    search(adjacency, source, cost, max_distance, Some(bounds), until)
}

fn search(
    adjacency: &[Vec<(NodeId, EdgeId)>],
    source: NodeId,
    cost: impl Fn(EdgeId) -> (f64, f64),
    max_distance: f64,
    bounds: Option<&TargetBounds>,
    until: Option<std::time::Instant>,
) -> Option<ParetoPaths> {
    let n = adjacency.len();
    let mut best_pref = vec![f64::INFINITY; n];
    let mut labels: Vec<Label> = Vec::new();
    let mut at: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut heap = BinaryHeap::new();
    let margin = |x: f64| 1e-9 * x.abs().max(1.0);
    let s = source.index();
    // Whether no extension of a label at `v` with costs `(d, p)` is wanted at any target.
    let useless = |best_pref: &[f64], v: usize, d: f64, p: f64| {
        bounds.is_some_and(|b| {
            b.targets.iter().enumerate().all(|(i, t)| {
                let reach = p + b.preference[i][v];
                if best_pref[t.index()] < reach - margin(reach) {
                    return true;
                }
                let reach_d = d + b.distance.get(i).map_or(0.0, |l| l[v]);
                !b.slacks.is_empty()
                    && b.slacks.iter().all(|(sd, sp)| {
                        let (dmax, pmax) = (sd + b.distance[i][s], sp + b.preference[i][s]);
                        reach_d > dmax + margin(dmax) || reach > pmax + margin(pmax)
                    })
            })
        })
    };
    heap.push(Entry {
        distance: 0.0,
        preference: 0.0,
        node: source,
        parent: u32::MAX,
    });
    let mut pops: u32 = 0;
    while let Some(e) = heap.pop() {
        pops = pops.wrapping_add(1);
        if pops.is_multiple_of(4096) && until.is_some_and(|u| std::time::Instant::now() >= u) {
            return None;
        }
        let v = e.node.index();
        // Weakly dominated by a kept label (same or smaller distance, no larger preference).
        if e.preference >= best_pref[v] || useless(&best_pref, v, e.distance, e.preference) {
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
            if d <= max_distance
                && p < best_pref[w.index()]
                && !useless(&best_pref, w.index(), d, p)
            {
                heap.push(Entry {
                    distance: d,
                    preference: p,
                    node: w,
                    parent: id,
                });
            }
        }
    }
    Some(ParetoPaths { source, labels, at })
}
