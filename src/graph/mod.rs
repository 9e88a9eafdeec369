//! The undirected terrain graph: labelled nodes with optional coordinates, edges with a distance and
//! optional slope, preference and hidden attributes.
//!
//! Each edge `e = {u, v}` gives two arcs: `2e` (from the edge's first endpoint to its second) and
//! `2e + 1` (back). The planner's variables live on arcs.

mod builder;
pub mod generate;

pub use builder::GraphBuilder;

use petgraph::graph::{EdgeIndex, NodeIndex, UnGraph};
use petgraph::visit::EdgeRef;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// Index of a node in a [`Graph`].
pub type NodeId = NodeIndex<u32>;
/// Index of an edge in a [`Graph`].
pub type EdgeId = EdgeIndex<u32>;

/// A waypoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// The label as written in the input file; unique in a graph.
    pub label: String,
    /// Optional coordinates `(x, y, z)` in metres (or the input's own unit).
    pub coords: Option<[f64; 3]>,
    /// True for the node that [`GraphBuilder`] puts inside a parallel edge (see
    /// [`Graph::is_subdivision`]); such a node is left out where a walk is printed.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub subdivides: bool,
}

/// An undirected edge between two distinct waypoints.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Edge {
    /// Length of the edge, finite and non-negative (0 between co-located waypoints).
    pub distance: f64,
    /// Steepest slope along the edge in degrees, if known.
    pub max_slope: Option<f64>,
    /// Preference cost (the second criterion), non-negative and finite, if known.
    pub preference: Option<f64>,
    /// Further named attributes (e.g. hidden terrain attributes); kept and written back unchanged.
    pub attributes: BTreeMap<String, f64>,
    /// The shape between the endpoints: interior points `(x, y)` in the graph's frame, from
    /// the first endpoint towards the second (e.g. an OpenStreetMap way); empty: straight.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub geometry: Vec<[f64; 2]>,
}

/// A directed use of an edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Arc {
    /// The edge the arc traverses.
    pub edge: EdgeId,
    /// Its tail.
    pub from: NodeId,
    /// Its head.
    pub to: NodeId,
}

impl Arc {
    /// Dense arc index: `2 * edge + (0 forward | 1 backward)`.
    pub fn index(&self, graph: &Graph) -> usize {
        let (a, _) = graph.endpoints(self.edge);
        2 * self.edge.index() + usize::from(a != self.from)
    }
}

/// An undirected graph with unique node labels, no self-loops and no parallel edges.
///
/// Parallel edges in the input are kept by subdividing: the second and later edges joining
/// `u` and `v` become `u - s` (the edge itself: its distance, preference and attributes) and
/// `s - v` (a *connector*: distance and preference 0), with `s` a node labelled `u~v~k` (the
/// `k`-th edge joining them, from 2) and marked [`Node::subdivides`]. Every engine then sees a
/// simple graph and stays exact: a walk of the multigraph and its walk here cost the same,
/// and no walk here costs less than the multigraph walk it prints as.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    inner: UnGraph<Node, Edge, u32>,
    by_label: HashMap<String, NodeId>,
}

impl Graph {
    /// Nodes of the graph.
    pub fn node_count(&self) -> usize {
        self.inner.node_count()
    }
    /// Edges of the graph.
    pub fn edge_count(&self) -> usize {
        self.inner.edge_count()
    }
    /// Arcs (two per edge).
    pub fn arc_count(&self) -> usize {
        2 * self.inner.edge_count()
    }
    /// Node `id`.
    pub fn node(&self, id: NodeId) -> &Node {
        &self.inner[id]
    }
    /// Edge `id`.
    pub fn edge(&self, id: EdgeId) -> &Edge {
        &self.inner[id]
    }
    /// Edge `id`, to change its attributes.
    pub fn edge_mut(&mut self, id: EdgeId) -> &mut Edge {
        &mut self.inner[id]
    }
    /// The label of node `id`.
    pub fn label(&self, id: NodeId) -> &str {
        &self.inner[id].label
    }
    /// The node with this label, if any.
    pub fn find(&self, label: &str) -> Option<NodeId> {
        self.by_label.get(label).copied()
    }
    /// Endpoints of an edge, in the order they were added.
    pub fn endpoints(&self, id: EdgeId) -> (NodeId, NodeId) {
        self.inner
            .edge_endpoints(id)
            .expect("edge id belongs to this graph")
    }
    /// Every node id, in order.
    pub fn node_ids(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.inner.node_indices()
    }
    /// Every edge id, in order.
    pub fn edge_ids(&self) -> impl Iterator<Item = EdgeId> + '_ {
        self.inner.edge_indices()
    }
    /// The edge joining `u` and `v`, if any.
    pub fn find_edge(&self, u: NodeId, v: NodeId) -> Option<EdgeId> {
        self.inner.find_edge(u, v)
    }
    /// Distance and preference summed along a walk, step by step from its start; `None` if
    /// two consecutive nodes are not joined by an edge.
    pub fn walk_costs(&self, walk: &[NodeId]) -> Option<(f64, f64)> {
        walk.windows(2).try_fold((0.0, 0.0), |(d, p), w| {
            let e = self.find_edge(w[0], w[1])?;
            Some((d + self.distance(e), p + self.preference(e)))
        })
    }
    /// Arc with dense index `i` (see [`Arc::index`]).
    pub fn arc(&self, i: usize) -> Arc {
        let edge = EdgeId::new(i / 2);
        let (a, b) = self.endpoints(edge);
        if i.is_multiple_of(2) {
            Arc {
                edge,
                from: a,
                to: b,
            }
        } else {
            Arc {
                edge,
                from: b,
                to: a,
            }
        }
    }
    /// All arcs in dense index order.
    pub fn arcs(&self) -> impl Iterator<Item = Arc> + '_ {
        (0..self.arc_count()).map(|i| self.arc(i))
    }
    /// Arcs leaving `v`, as `(neighbour, edge)`, in a deterministic order (by edge index).
    pub fn neighbours(&self, v: NodeId) -> Vec<(NodeId, EdgeId)> {
        let mut out: Vec<(NodeId, EdgeId)> = self
            .inner
            .edges(v)
            .map(|e| {
                let other = if e.source() == v {
                    e.target()
                } else {
                    e.source()
                };
                (other, e.id())
            })
            .collect();
        out.sort_by_key(|&(_, e)| e);
        out
    }
    /// Compressed adjacency: for each node, the `(neighbour, edge)` pairs sorted by edge index.
    pub fn adjacency(&self) -> Vec<Vec<(NodeId, EdgeId)>> {
        self.node_ids().map(|v| self.neighbours(v)).collect()
    }
    /// Every edge's `(distance, preference)` by edge index (preference 0 when unset), packed
    /// for searches that read many edges.
    pub fn edge_costs(&self) -> Vec<(f64, f64)> {
        self.inner
            .edge_weights()
            .map(|e| (e.distance, e.preference.unwrap_or(0.0)))
            .collect()
    }
    /// True when every edge has a preference cost.
    pub fn has_preferences(&self) -> bool {
        self.inner.edge_weights().all(|e| e.preference.is_some())
    }
    /// Preference of an edge, 0 when unset (callers check [`Graph::has_preferences`] first).
    pub fn preference(&self, id: EdgeId) -> f64 {
        self.inner[id].preference.unwrap_or(0.0)
    }
    /// The distance of edge `id`.
    pub fn distance(&self, id: EdgeId) -> f64 {
        self.inner[id].distance
    }
    /// True when node `v` subdivides a parallel edge of the input (see [`Graph`]).
    pub fn is_subdivision(&self, v: NodeId) -> bool {
        self.inner[v].subdivides
    }
    /// True when edge `e` is the zero-cost half of a subdivided parallel edge (from the
    /// subdividing node on): its costs stay 0 whatever fills the others'.
    pub fn is_connector(&self, e: EdgeId) -> bool {
        self.is_subdivision(self.endpoints(e).0)
    }
    /// True when some input edge was parallel to another.
    pub fn has_subdivisions(&self) -> bool {
        self.inner.node_weights().any(|n| n.subdivides)
    }
    /// The input's edges, in input order: each as `(edge, u, v)` with `u`, `v` its endpoints in
    /// the input; a subdivided parallel edge is its first half (the one carrying its costs)
    /// and its far end; connectors are left out.
    pub fn input_edges(&self) -> Vec<(EdgeId, NodeId, NodeId)> {
        self.edge_ids()
            .filter(|&e| !self.is_connector(e))
            .map(|e| {
                let (u, v) = self.endpoints(e);
                (e, u, self.connector_after(e).map_or(v, |(w, _)| w))
            })
            .collect()
    }
    /// For the carrying half `e` of a subdivided parallel edge, the connector beyond its
    /// subdividing node: `(far end, connector)`; `None` for any other edge.
    fn connector_after(&self, e: EdgeId) -> Option<(NodeId, EdgeId)> {
        let s = self.endpoints(e).1;
        if !self.is_subdivision(s) {
            return None;
        }
        self.neighbours(s).into_iter().find(|&(_, c)| c != e)
    }
    /// Each node's index among the input's nodes (those that do not subdivide a parallel
    /// edge, in order), `None` for a subdividing node: the node numbering a caller that shows
    /// the input's graph uses.
    pub fn input_node_positions(&self) -> Vec<Option<usize>> {
        let mut next = 0;
        self.node_ids()
            .map(|v| {
                (!self.is_subdivision(v)).then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect()
    }
    /// The shape of input edge `e` ([`Graph::input_edges`]): a subdivided parallel edge's two
    /// halves joined again through its subdividing node, where they have a shape.
    pub fn input_shape(&self, e: EdgeId) -> Vec<[f64; 2]> {
        let mut shape = self.edge(e).geometry.clone();
        if let Some((_, c)) = self.connector_after(e) {
            let s = self.endpoints(e).1;
            let rest = &self.edge(c).geometry;
            if !(shape.is_empty() && rest.is_empty()) {
                if let Some(p) = self.node(s).coords {
                    shape.push([p[0], p[1]]);
                }
                shape.extend_from_slice(rest);
            }
        }
        shape
    }
    /// Sets every connector's preference (and distance) back to 0, after a fill of all edges.
    pub fn zero_connectors(&mut self) {
        let connectors: Vec<EdgeId> = self.edge_ids().filter(|&e| self.is_connector(e)).collect();
        for e in connectors {
            let edge = &mut self.inner[e];
            edge.distance = 0.0;
            if edge.preference.is_some() {
                edge.preference = Some(0.0);
            }
        }
    }
    /// A walk's labels as the input names its nodes: without the nodes that subdivide
    /// parallel edges (and without the repeat a stop at one leaves).
    pub fn walk_labels(&self, walk: &[NodeId]) -> Vec<String> {
        let mut out: Vec<String> = Vec::with_capacity(walk.len());
        let mut last: Option<NodeId> = None;
        for &v in walk {
            if self.is_subdivision(v) || last == Some(v) {
                continue;
            }
            out.push(self.label(v).to_string());
            last = Some(v);
        }
        out
    }
    /// The labels of the subdividing nodes a walk passes, in order: which of the parallel
    /// edges it took (a step between two nodes with no label here took the first edge
    /// joining them).
    pub fn walk_via(&self, walk: &[NodeId]) -> Vec<String> {
        walk.iter()
            .filter(|&&v| self.is_subdivision(v))
            .map(|&v| self.label(v).to_string())
            .collect()
    }
    /// `walk` without its detours into a parallel edge and straight back (`x, s, x` with `s`
    /// subdividing): they cost something and print as nothing.
    pub fn without_subdivision_detours(&self, walk: &[NodeId]) -> Vec<NodeId> {
        let mut out: Vec<NodeId> = Vec::with_capacity(walk.len());
        for &v in walk {
            let n = out.len();
            if n >= 2 && out[n - 1] != v && self.is_subdivision(out[n - 1]) && out[n - 2] == v {
                out.pop();
                continue;
            }
            out.push(v);
        }
        out
    }
    /// The underlying petgraph graph, for algorithms petgraph already provides.
    pub fn as_petgraph(&self) -> &UnGraph<Node, Edge, u32> {
        &self.inner
    }
    /// Nodes reachable from `source` (breadth-first search), as a membership vector.
    pub fn reachable_from(&self, source: NodeId) -> Vec<bool> {
        let mut seen = vec![false; self.node_count()];
        let mut bfs = petgraph::visit::Bfs::new(&self.inner, source);
        while let Some(v) = bfs.next(&self.inner) {
            seen[v.index()] = true;
        }
        seen
    }
}
