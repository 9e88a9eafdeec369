//! One-to-all bi-objective shortest paths (label setting): every Pareto-optimal
//! `(distance, preference)` cost from a source to each node, each with a path.
//!
//! Labels are taken in lexicographic order; a label is kept (made permanent) only if its
//! preference is below that of every label already kept at its node, so the kept labels of a
//! node are exactly its Pareto set (one path per distinct cost vector). The heap holds one
//! candidate per node, the least extension still wanted there (bi-objective Dijkstra: A.
//! Sedeño-Noda and M. Colebrook, "A biobjective Dijkstra algorithm", EJOR 276, 2019), so it
//! stays at `n` entries. Complexity `O(N (log n + deg))` for `N` labels kept. References:
//! E. Q. V. Martins, "On a multicriteria shortest path problem", EJOR 16 (1984); the dominance
//! test by the last kept preference is that of BOA* (Hernandez et al., "A simple and fast
//! bi-objective search algorithm", ICAPS 2020).

use super::indexed_heap::IndexedHeap;
use super::label_budget::{LabelBudget, OverBudget};
use super::target_bounds::Pruning;
pub use super::target_bounds::{PieceBox, SourceBoxes, TargetBounds};
use crate::graph::{EdgeId, NodeId};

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

/// Why a search stopped before its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stopped {
    /// Its deadline passed.
    Deadline,
    /// The searches sharing its budget would hold more than it.
    Memory(OverBudget),
}

/// Bytes a kept label costs: the label, its index in its node's list and its costs again.
const LABEL_BYTES: u64 = (std::mem::size_of::<Label>() + 4 + 16) as u64;

/// Pareto sets from `source`; labels with distance above `max_distance` are not created.
/// Stops if `until` passes first, or once the searches sharing `budget` hold more than it.
pub fn pareto_paths(
    adjacency: &[Vec<(NodeId, EdgeId)>],
    source: NodeId,
    cost: impl Fn(EdgeId) -> (f64, f64),
    max_distance: f64,
    until: crate::cancel::Until,
    budget: &LabelBudget,
) -> Result<ParetoPaths, Stopped> {
    search(adjacency, source, cost, max_distance, None, until, budget)
}

/// As [`pareto_paths`], exact at the `bounds`' targets only, for the pieces in the bounds'
/// boxes if it has some for this source. A label is dropped when, for every target, its every
/// extension there is either dominated by a kept label of no more distance (the heap order:
/// the target's least preference so far is below the label's preference plus its least
/// completion), or outside every box (the label's cost plus its least completion exceeds a
/// box's limit in some criterion). Comparisons allow `1e-9` relative, so float summation order
/// cannot drop a wanted cost. Target pruning after Pulse and BOA* (Hernandez et al., ICAPS
/// 2020). Stops if `until` passes first, or once the searches sharing `budget` hold more
/// than it.
pub fn pareto_paths_to(
    adjacency: &[Vec<(NodeId, EdgeId)>],
    source: NodeId,
    cost: impl Fn(EdgeId) -> (f64, f64),
    max_distance: f64,
    bounds: &TargetBounds,
    until: crate::cancel::Until,
    budget: &LabelBudget,
) -> Result<ParetoPaths, Stopped> {
    search(
        adjacency,
        source,
        cost,
        max_distance,
        Some(bounds),
        until,
        budget,
    )
}

/// The search: one candidate label per node in the heap (bi-objective Dijkstra, Sedeño-Noda
/// and Colebrook, EJOR 2019), which keeps the same labels, in the same order, as a heap of
/// every label created, in `O(n)` heap memory.
fn search(
    adjacency: &[Vec<(NodeId, EdgeId)>],
    source: NodeId,
    cost: impl Fn(EdgeId) -> (f64, f64),
    max_distance: f64,
    bounds: Option<&TargetBounds>,
    until: crate::cancel::Until,
    budget: &LabelBudget,
) -> Result<ParetoPaths, Stopped> {
    let n = adjacency.len();
    // Arcs out of and into each node (compressed rows) with their costs, and for each arc in
    // the next kept label of its tail still to extend along it: the labels before it are
    // ruled out at the head for good.
    let mut out_start = vec![0usize; n + 1];
    let mut into_start = vec![0usize; n + 1];
    for (v, arcs) in adjacency.iter().enumerate() {
        out_start[v + 1] = out_start[v] + arcs.len();
        for &(w, _) in arcs {
            into_start[w.index() + 1] += 1;
        }
    }
    for v in 0..n {
        into_start[v + 1] += into_start[v];
    }
    let mut out: Vec<(usize, f64, f64)> = Vec::with_capacity(out_start[n]);
    let mut into: Vec<(usize, f64, f64)> = vec![(0, 0.0, 0.0); into_start[n]];
    let mut fill = into_start.clone();
    for (u, arcs) in adjacency.iter().enumerate() {
        for &(w, e) in arcs {
            let (dd, dp) = cost(e);
            out.push((w.index(), dd, dp));
            into[fill[w.index()]] = (u, dd, dp);
            fill[w.index()] += 1;
        }
    }
    let mut next_of_arc = vec![0u32; into.len()];
    // Whether the label at an arc's pointer passed the target test once: re-tested only
    // when it becomes the node's label (the test is monotone).
    let mut wanted_at_arc = vec![false; into.len()];
    let mut best_pref = vec![f64::INFINITY; n];
    let mut labels: Vec<Label> = Vec::new();
    let mut at: Vec<Vec<u32>> = vec![Vec::new(); n];
    // The kept costs again, by node: the scans below read them in order.
    let mut kept_costs: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n];
    // One candidate per node, the least (distance, preference, parent) extension of a kept
    // label that nothing rules out; the heap orders the candidates.
    let mut candidate: Vec<(f64, f64, u32)> = vec![(0.0, 0.0, u32::MAX); n];
    let mut heap = IndexedHeap::new(n);
    let mut pruning = bounds.map(|b| Pruning::new(b, source, n));
    let mut useless = |best_pref: &[f64], v: usize, d: f64, p: f64| {
        pruning
            .as_mut()
            .is_some_and(|r| r.useless(best_pref, v, d, p))
    };
    heap.push_or_decrease(source.index() as u32, (0.0, 0.0));
    let mut pops: u32 = 0;
    // Labels already added to the budget.
    let mut reported = 0;
    while let Some((v, (distance, preference))) = heap.pop() {
        pops = pops.wrapping_add(1);
        if pops.is_multiple_of(4096) {
            if until.passed() {
                return Err(Stopped::Deadline);
            }
            let new = (labels.len() - reported) as u64;
            reported = labels.len();
            budget.add(new * LABEL_BYTES).map_err(Stopped::Memory)?;
        }
        let v = v as usize;
        // The candidate was not dominated at v when chosen, and v kept nothing since.
        let kept = !useless(&best_pref, v, distance, preference);
        if kept {
            best_pref[v] = preference;
            let id = labels.len() as u32;
            labels.push(Label {
                distance,
                preference,
                node: NodeId::new(v),
                parent: candidate[v].2,
            });
            at[v].push(id);
            kept_costs[v].push((distance, preference));
            for &(wi, dd, dp) in &out[out_start[v]..out_start[v + 1]] {
                let (d, p) = (distance + dd, preference + dp);
                let better = match heap.key(wi as u32) {
                    None => true,
                    Some(k) => (d, p) < k,
                };
                if better
                    && d <= max_distance
                    && p < best_pref[wi]
                    && !useless(&best_pref, wi, d, p)
                {
                    candidate[wi] = (d, p, id);
                    heap.push_or_decrease(wi as u32, (d, p));
                }
            }
        }
        // v's next candidate: over the arcs into v, the least extension still wanted. After a
        // candidate that failed the target test, every pointer is tested afresh.
        let mut best: Option<(f64, f64, u32)> = None;
        for a in into_start[v]..into_start[v + 1] {
            let (u, dd, dp) = into[a];
            let costs = &kept_costs[u];
            while let Some(&(ld, lp)) = costs.get(next_of_arc[a] as usize) {
                let (d, p) = (ld + dd, lp + dp);
                if d > max_distance {
                    // Later labels of u are longer still.
                    next_of_arc[a] = costs.len() as u32;
                    break;
                }
                if p < best_pref[v] && ((kept && wanted_at_arc[a]) || !useless(&best_pref, v, d, p))
                {
                    wanted_at_arc[a] = true;
                    let i = at[u][next_of_arc[a] as usize];
                    if best.is_none_or(|b| (d, p, i) < b) {
                        best = Some((d, p, i));
                    }
                    break;
                }
                next_of_arc[a] += 1;
                wanted_at_arc[a] = false;
            }
        }
        if let Some(b) = best {
            candidate[v] = b;
            heap.push_or_decrease(v as u32, (b.0, b.1));
        }
    }
    let new = (labels.len() - reported) as u64;
    budget.add(new * LABEL_BYTES).map_err(Stopped::Memory)?;
    Ok(ParetoPaths { source, labels, at })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use std::cmp::Ordering;
    use std::collections::BinaryHeap;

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

    /// The textbook label setting (Martins 1984): every created label in one heap.
    fn reference(
        adjacency: &[Vec<(NodeId, EdgeId)>],
        source: NodeId,
        cost: impl Fn(EdgeId) -> (f64, f64),
        max_distance: f64,
        bounds: Option<&TargetBounds>,
    ) -> ParetoPaths {
        let n = adjacency.len();
        let mut best_pref = vec![f64::INFINITY; n];
        let mut labels: Vec<Label> = Vec::new();
        let mut at: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut heap = BinaryHeap::new();
        let margin = |x: f64| 1e-9 * x.abs().max(1.0);
        let useless = |best_pref: &[f64], v: usize, d: f64, p: f64| {
            bounds.is_some_and(|b| {
                b.targets.iter().enumerate().all(|(i, t)| {
                    let reach = p + b.preference[i][v];
                    if best_pref[t.index()] < reach - margin(reach) {
                        return true;
                    }
                    let Some(from) = b.boxes.iter().find(|x| x.source == source) else {
                        return false;
                    };
                    let within = |limit: f64, reach: f64| reach <= limit + margin(limit);
                    from.boxes[i].iter().all(|x| {
                        !(within(x.distance, d + b.distance[i][v]) && within(x.preference, reach))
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
        while let Some(e) = heap.pop() {
            let v = e.node.index();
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
        ParetoPaths { source, labels, at }
    }

    #[test]
    fn one_candidate_a_node_keeps_the_labels_of_the_textbook_search() {
        // Small integer costs give many ties and equal cost vectors: the kept labels, their
        // order and their parents must still be the same, with and without target bounds.
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        for case in 0..300 {
            let n = rng.random_range(2..40);
            let g = crate::graph::generate::random_geometric(n, 4.0, 100.0, case);
            let adjacency = g.adjacency();
            let costs: Vec<(f64, f64)> = (0..g.edge_count())
                .map(|_| (rng.random_range(0..6) as f64, rng.random_range(0..6) as f64))
                .collect();
            let cost = |e: EdgeId| costs[e.index()];
            let source = NodeId::new(rng.random_range(0..n));
            let max_distance = if case % 3 == 0 { 12.0 } else { f64::INFINITY };
            let targets: Vec<NodeId> = (0..3)
                .map(|_| NodeId::new(rng.random_range(0..n)))
                .collect();
            // Boxes: none, or limits a little above the least costs from the source (and
            // none at all for one target).
            let mut bounds = TargetBounds::new(&adjacency, &targets, cost, case % 2 == 0);
            if case % 2 == 0 {
                let boxes = (0..targets.len())
                    .map(|i| {
                        let least = |c: usize| bounds.least(c, i, source);
                        let mut boxes = vec![
                            PieceBox {
                                distance: least(0) + 3.0,
                                preference: least(1) + 2.0,
                            },
                            PieceBox {
                                distance: least(0) + 1.0,
                                preference: least(1) + 5.0,
                            },
                        ];
                        if i == 1 && case % 4 == 0 {
                            boxes.clear();
                        }
                        boxes
                    })
                    .collect();
                bounds.boxes = vec![SourceBoxes { source, boxes }];
            }
            for b in [None, Some(&bounds)] {
                let unlimited = LabelBudget::unlimited();
                let fast = search(
                    &adjacency,
                    source,
                    cost,
                    max_distance,
                    b,
                    crate::cancel::Until::never(),
                    &unlimited,
                )
                .unwrap();
                let slow = reference(&adjacency, source, cost, max_distance, b);
                assert_eq!(fast.labels, slow.labels, "case {case}");
                assert_eq!(fast.at, slow.at, "case {case}");
            }
        }
    }

    #[test]
    fn a_search_stops_once_the_searches_sharing_its_budget_outgrow_it() {
        let g = crate::graph::generate::random_geometric(300, 4.0, 100.0, 7);
        let adjacency = g.adjacency();
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let costs: Vec<(f64, f64)> = (0..g.edge_count())
            .map(|_| {
                (
                    rng.random_range(1..20) as f64,
                    rng.random_range(0..20) as f64,
                )
            })
            .collect();
        let cost = |e: EdgeId| costs[e.index()];
        let source = NodeId::new(0);
        let whole = pareto_paths(
            &adjacency,
            source,
            cost,
            f64::INFINITY,
            crate::cancel::Until::never(),
            &LabelBudget::unlimited(),
        );
        let bytes = whole.unwrap().labels.len() as u64 * LABEL_BYTES;
        // Exactly its labels fit; a byte less does not, nor does a second search's share.
        let fits = LabelBudget::new(bytes);
        assert!(pareto_paths(
            &adjacency,
            source,
            cost,
            f64::INFINITY,
            crate::cancel::Until::never(),
            &fits
        )
        .is_ok());
        let again = pareto_paths(
            &adjacency,
            source,
            cost,
            f64::INFINITY,
            crate::cancel::Until::never(),
            &fits,
        );
        assert_eq!(
            again.unwrap_err(),
            Stopped::Memory(OverBudget { limit: bytes })
        );
        let short = LabelBudget::new(bytes - 1);
        let stopped = pareto_paths(
            &adjacency,
            source,
            cost,
            f64::INFINITY,
            crate::cancel::Until::never(),
            &short,
        );
        assert_eq!(
            stopped.unwrap_err(),
            Stopped::Memory(OverBudget { limit: bytes - 1 })
        );
    }
}
