//! Building a [`Graph`] while enforcing its rules; readers wrap the messages with file and line.

use super::{Edge, Graph, Node, NodeId};
use std::collections::HashMap;

/// Adds nodes and edges one by one, rejecting whatever breaks the model's rules.
///
/// ```
/// use agvplan::graph::{Edge, GraphBuilder};
/// let mut b = GraphBuilder::new();
/// let a = b.add_node("a", None).unwrap();
/// let c = b.add_node("c", None).unwrap();
/// b.add_edge(a, c, Edge { distance: 2.0, ..Edge::default() }).unwrap();
/// b.add_edge(c, a, Edge { distance: 3.0, ..Edge::default() }).unwrap(); // parallel: kept
/// assert!(b.add_edge(a, a, Edge::default()).is_err()); // a self-loop is not
/// let g = b.build();
/// assert_eq!((g.node_count(), g.edge_count(), g.input_edges().len()), (3, 3, 2));
/// assert!(g.is_subdivision(g.find("c~a~2").unwrap()));
/// ```
#[derive(Debug, Default)]
pub struct GraphBuilder {
    graph: Graph,
    /// The joined pairs `(min, max)` by node index and how many edges join them: the graph's
    /// own lookup walks a node's edge list, which on a complete graph makes building it cubic.
    pairs: HashMap<(usize, usize), usize>,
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
            subdivides: false,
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

    /// Adds an edge; self-loops and bad costs are errors. An edge parallel to one already
    /// added is subdivided (see [`Graph`]).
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
        let joined = self.pairs.entry(pair).or_insert(0);
        *joined += 1;
        if *joined > 1 {
            let k = *joined;
            return self.add_parallel(u, v, edge, k);
        }
        self.graph.inner.add_edge(u, v, edge);
        Ok(())
    }

    /// The `k`-th edge joining `u` and `v` (k >= 2), subdivided at a node `u~v~k` in the
    /// middle of its shape: `u - s` carries the edge, `s - v` is a zero-cost connector.
    fn add_parallel(&mut self, u: NodeId, v: NodeId, edge: Edge, k: usize) -> Result<(), String> {
        let label = format!("{}~{}~{k}", self.graph.label(u), self.graph.label(v));
        if self.graph.by_label.contains_key(&label) {
            return Err(format!(
                "parallel edge {}-{}: its subdividing node '{label}' would repeat a node label",
                self.graph.label(u),
                self.graph.label(v)
            ));
        }
        let (cu, cv) = (self.graph.node(u).coords, self.graph.node(v).coords);
        let (near, far) = split_shape(&edge.geometry);
        let coords = match (near.last(), cu, cv) {
            (_, Some(a), Some(b)) if edge.geometry.is_empty() => Some([
                0.5 * (a[0] + b[0]),
                0.5 * (a[1] + b[1]),
                0.5 * (a[2] + b[2]),
            ]),
            (Some(p), Some(a), Some(b)) => Some([p[0], p[1], 0.5 * (a[2] + b[2])]),
            _ => None,
        };
        let near = near[..near.len().saturating_sub(1)].to_vec();
        let s = self.add_node(&label, coords)?;
        self.graph.inner[s].subdivides = true;
        let connector = Edge {
            distance: 0.0,
            max_slope: edge.max_slope.map(|_| 0.0),
            preference: edge.preference.map(|_| 0.0),
            attributes: edge.attributes.clone(),
            geometry: far,
        };
        self.graph.inner.add_edge(
            u,
            s,
            Edge {
                geometry: near,
                ..edge
            },
        );
        self.graph.inner.add_edge(s, v, connector);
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

/// A shape split at its middle point: the points up to and including it, and the rest.
fn split_shape(shape: &[[f64; 2]]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    if shape.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let mid = shape.len() / 2;
    (shape[..=mid].to_vec(), shape[mid + 1..].to_vec())
}
