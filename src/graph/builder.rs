//! Building a [`Graph`] while enforcing its rules; readers wrap the messages with file and line.

use super::{Edge, Graph, Node, NodeId};
use std::collections::HashSet;

/// Adds nodes and edges one by one, rejecting whatever breaks the model's rules.
///
/// ```
/// use agvplan::graph::{Edge, GraphBuilder};
/// let mut b = GraphBuilder::new();
/// let a = b.add_node("a", None).unwrap();
/// let c = b.add_node("c", None).unwrap();
/// b.add_edge(a, c, Edge { distance: 2.0, ..Edge::default() }).unwrap();
/// assert!(b.add_edge(c, a, Edge { distance: 3.0, ..Edge::default() }).is_err()); // parallel
/// assert_eq!(b.build().edge_count(), 1);
/// ```
#[derive(Debug, Default)]
pub struct GraphBuilder {
    graph: Graph,
    /// The joined pairs `(min, max)` by node index: the graph's own lookup walks a node's
    /// edge list, which on a complete graph makes building it cubic.
    pairs: HashSet<(usize, usize)>,
}

impl GraphBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a node; a repeated label is an error.
    pub fn add_node(&mut self, label: &str, coords: Option<[f64; 3]>) -> Result<NodeId, String> {
        if label.is_empty() {
            return Err("empty node label".into());
        }
        if self.graph.by_label.contains_key(label) {
            return Err(format!("node '{label}' is defined twice"));
        }
        if let Some(c) = coords {
            if c.iter().any(|x| !x.is_finite()) {
                return Err(format!("node '{label}' has a non-finite coordinate"));
            }
        }
        let id = self.graph.inner.add_node(Node {
            label: label.to_string(),
            coords,
        });
        self.graph.by_label.insert(label.to_string(), id);
        Ok(id)
    }

    /// The node with this label, added if new.
    pub fn node_or_insert(&mut self, label: &str) -> Result<NodeId, String> {
        match self.graph.find(label) {
            Some(id) => Ok(id),
            None => self.add_node(label, None),
        }
    }

    /// The node with `label`, if added.
    pub fn find(&self, label: &str) -> Option<NodeId> {
        self.graph.find(label)
    }

    /// Adds an edge; self-loops, parallel edges and bad costs are errors.
    pub fn add_edge(&mut self, u: NodeId, v: NodeId, edge: Edge) -> Result<(), String> {
        // The labels only for a message: a complete graph adds n^2 / 2 edges.
        let labels = || (self.graph.label(u), self.graph.label(v));
        if u == v {
            return Err(format!("self-loop at node '{}'", labels().0));
        }
        // Zero is valid data (co-located waypoints, TSPLIB's a280); negative or infinite is not.
        if !(edge.distance.is_finite() && edge.distance >= 0.0) {
            let (lu, lv) = labels();
            return Err(format!(
                "edge {lu}-{lv}: distance must be finite and >= 0, got {}",
                edge.distance
            ));
        }
        if let Some(p) = edge.preference {
            if !(p.is_finite() && p >= 0.0) {
                let (lu, lv) = labels();
                return Err(format!(
                    "edge {lu}-{lv}: preference must be finite and >= 0, got {p}"
                ));
            }
        }
        if let Some(s) = edge.max_slope {
            if !s.is_finite() {
                let (lu, lv) = labels();
                return Err(format!("edge {lu}-{lv}: max_slope must be finite, got {s}"));
            }
        }
        if let Some((k, x)) = edge.attributes.iter().find(|(_, x)| !x.is_finite()) {
            let (lu, lv) = labels();
            return Err(format!(
                "edge {lu}-{lv}: attribute '{k}' must be finite, got {x}"
            ));
        }
        let pair = (u.index().min(v.index()), u.index().max(v.index()));
        if !self.pairs.insert(pair) {
            let (lu, lv) = labels();
            return Err(format!(
                "parallel edge {lu}-{lv}: the pair is already joined (parallel edges are not allowed)"
            ));
        }
        self.graph.inner.add_edge(u, v, edge);
        Ok(())
    }

    /// Nodes added so far.
    pub fn build_len(&self) -> usize {
        self.graph.node_count()
    }

    /// The graph, with its adjacency built.
    pub fn build(self) -> Graph {
        self.graph
    }
}
