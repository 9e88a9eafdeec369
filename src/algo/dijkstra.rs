//! Dijkstra's single-source shortest paths with a closure for edge costs.
//!
//! Complexity `O((V + E) log V)` with a binary heap. Exact for non-negative costs, including
//! lexicographic pairs ([`super::Lex`]), since lexicographic order is compatible with addition.
//! Reference: E. W. Dijkstra, "A note on two problems in connexion with graphs", Numerische
//! Mathematik 1 (1959). Ties are broken by node index, so results are deterministic.

use super::PathCost;
use crate::graph::{EdgeId, Graph, NodeId};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Shortest-path tree from one source.
#[derive(Debug, Clone)]
pub struct ShortestPaths<C> {
    /// The tree's root.
    pub source: NodeId,
    /// Cost to each node, `None` if unreachable.
    pub cost: Vec<Option<C>>,
    /// Last step `(previous node, edge)` on a shortest path to each node.
    pub pred: Vec<Option<(NodeId, EdgeId)>>,
}

impl<C: PathCost> ShortestPaths<C> {
    /// Node sequence from the source to `target`, or `None` if unreachable.
    pub fn path_to(&self, target: NodeId) -> Option<Vec<NodeId>> {
        self.cost[target.index()]?;
        let mut path = vec![target];
        let mut v = target;
        while let Some((u, _)) = self.pred[v.index()] {
            path.push(u);
            v = u;
        }
        path.reverse();
        Some(path)
    }
}

struct Entry<C> {
    cost: C,
    node: NodeId,
}

impl<C: PathCost> PartialEq for Entry<C> {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl<C: PathCost> Eq for Entry<C> {}
impl<C: PathCost> PartialOrd for Entry<C> {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl<C: PathCost> Ord for Entry<C> {
    // Reversed: BinaryHeap is a max-heap and we want the smallest cost first.
    fn cmp(&self, o: &Self) -> Ordering {
        o.cost
            .total_cmp(&self.cost)
            .then_with(|| o.node.cmp(&self.node))
    }
}

/// Shortest paths from `source` with `cost(edge)` as the length of each edge (both directions).
///
/// ```
/// use agvplan::algo::dijkstra::dijkstra;
/// let g = agvplan::io::edgelist::parse("a b 1\nb c 1\na c 3\n", None).unwrap();
/// let sp = dijkstra(&g, g.find("a").unwrap(), |e| g.distance(e));
/// assert_eq!(sp.cost[g.find("c").unwrap().index()], Some(2.0));
/// ```
pub fn dijkstra<C: PathCost>(
    graph: &Graph,
    source: NodeId,
    cost: impl Fn(EdgeId) -> C,
) -> ShortestPaths<C> {
    let adjacency = graph.adjacency();
    dijkstra_with_adjacency(&adjacency, source, cost)
}

/// As [`dijkstra`], with a precomputed adjacency (see [`Graph::adjacency`]) for repeated calls.
pub fn dijkstra_with_adjacency<C: PathCost>(
    adjacency: &[Vec<(NodeId, EdgeId)>],
    source: NodeId,
    cost: impl Fn(EdgeId) -> C,
) -> ShortestPaths<C> {
    search(adjacency.len(), source, |u| {
        adjacency[u.index()].iter().map(|&(v, e)| (v, e, cost(e)))
    })
}

/// As [`dijkstra`], on an adjacency that holds each edge's cost beside it
/// ([`costed_adjacency`]): for many searches on a dense graph, where reading each edge's cost
/// from the graph costs a cache miss per edge scanned.
///
/// ```
/// use agvplan::algo::dijkstra::{costed_adjacency, dijkstra, dijkstra_costed};
/// let g = agvplan::io::edgelist::parse("a b 1\nb c 1\na c 3\n", None).unwrap();
/// let a = g.find("a").unwrap();
/// let adjacency = costed_adjacency(&g, |e| g.distance(e));
/// let sp = dijkstra_costed(&adjacency, a);
/// assert_eq!(sp.cost, dijkstra(&g, a, |e| g.distance(e)).cost);
/// assert_eq!(sp.cost[g.find("c").unwrap().index()], Some(2.0));
/// ```
pub fn dijkstra_costed<C: PathCost>(
    adjacency: &[Vec<(NodeId, EdgeId, C)>],
    source: NodeId,
) -> ShortestPaths<C> {
    search(adjacency.len(), source, |u| {
        adjacency[u.index()].iter().copied()
    })
}

/// Each node's `(neighbour, edge, cost(edge))`, in [`Graph::adjacency`] order.
pub fn costed_adjacency<C: PathCost>(
    graph: &Graph,
    cost: impl Fn(EdgeId) -> C,
) -> Vec<Vec<(NodeId, EdgeId, C)>> {
    graph
        .node_ids()
        .map(|u| {
            graph
                .neighbours(u)
                .into_iter()
                .map(|(v, e)| (v, e, cost(e)))
                .collect()
        })
        .collect()
}

/// The search on `n` nodes, `neighbours(u)` giving each edge out of `u` with its cost.
fn search<C: PathCost, I: Iterator<Item = (NodeId, EdgeId, C)>>(
    n: usize,
    source: NodeId,
    neighbours: impl Fn(NodeId) -> I,
) -> ShortestPaths<C> {
    let mut best: Vec<Option<C>> = vec![None; n];
    let mut pred = vec![None; n];
    let mut done = vec![false; n];
    let mut heap = BinaryHeap::new();
    best[source.index()] = Some(C::zero());
    heap.push(Entry {
        cost: C::zero(),
        node: source,
    });
    while let Some(Entry { cost: c, node: u }) = heap.pop() {
        if done[u.index()] {
            continue;
        }
        done[u.index()] = true;
        for (v, e, w) in neighbours(u) {
            if done[v.index()] {
                continue;
            }
            let candidate = c + w;
            let better = match best[v.index()] {
                None => true,
                Some(old) => candidate.total_cmp(&old) == Ordering::Less,
            };
            if better {
                best[v.index()] = Some(candidate);
                pred[v.index()] = Some((u, e));
                heap.push(Entry {
                    cost: candidate,
                    node: v,
                });
            }
        }
    }
    ShortestPaths {
        source,
        cost: best,
        pred,
    }
}
