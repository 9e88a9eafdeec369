//! `agvplan.Graph`: a graph read from a file or built from numpy arrays of edges, its labels
//! kept; edges out as numpy arrays.

use crate::errors::{bad_argument, to_py};
use agvplan::graph::{Edge, EdgeId, GraphBuilder, NodeId};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::OnceLock;

/// An undirected graph with a distance (and optionally a preference) on every edge, nodes
/// named by labels. Edge ids are positions `0..edge_count` in the order the edges were given;
/// parallel edges are kept (the core subdivides them, out of sight: see the guide's maps
/// chapter).
#[pyclass(module = "agvplan", frozen)]
pub struct Graph {
    pub(crate) inner: agvplan::graph::Graph,
    /// The input's edges by edge id: the core edge carrying each, and its endpoints.
    input: Vec<(EdgeId, NodeId, NodeId)>,
    /// Each core node's index among the input's nodes ([`Graph::labels`]); subdividing
    /// nodes have none.
    position: Vec<Option<usize>>,
    /// The coordinate reference system of the nodes' `x`, `y`, if the source named one
    /// (OSMnx's `crs`); kept for [`to_networkx`](../agvplan/index.html).
    #[pyo3(get)]
    crs: Option<String>,
    /// `inner` without the edges' extra attributes and shapes, which no solve reads: the copy
    /// that per-call preferences are written into (cloning a terrain graph's attribute maps
    /// cost about a millisecond a call). Made on first use.
    plain: OnceLock<agvplan::graph::Graph>,
}

#[pymethods]
impl Graph {
    /// Reads a graph file: `.json`, `.tsp` (TSPLIB), `.tsv`/`.txt` edge list or `.geojson`
    /// (Nav2), or the format named by `format` (json, tsplib, edgelist, nav2).
    #[staticmethod]
    #[pyo3(signature = (path, format=None))]
    fn read(py: Python<'_>, path: PathBuf, format: Option<&str>) -> PyResult<Self> {
        let format = match format {
            None => None,
            Some(name) => Some(agvplan::io::GraphFormat::from_name(name).ok_or_else(|| {
                bad_argument(format!(
                    "unknown format '{name}' (json, tsplib, edgelist, nav2)"
                ))
            })?),
        };
        let inner = py
            .detach(|| agvplan::io::read_graph(&path, format))
            .map_err(to_py)?;
        Ok(Graph::of(inner))
    }

    /// A graph from its edges: `u[i]`-`v[i]` (labels, any objects turned into strings) with
    /// `distance[i]` and, if given, `preference[i]`; two edges may join the same pair. `nodes`
    /// (labels) with `x` and `y` (arrays, NaN where unknown) give nodes their coordinates, in
    /// the reference system `crs` if named; nodes not in `nodes` come in order of first mention.
    #[staticmethod]
    #[pyo3(signature = (u, v, distance, preference=None, nodes=None, x=None, y=None, crs=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_edges(
        u: Vec<Bound<'_, PyAny>>,
        v: Vec<Bound<'_, PyAny>>,
        distance: PyReadonlyArray1<'_, f64>,
        preference: Option<PyReadonlyArray1<'_, f64>>,
        nodes: Option<Vec<Bound<'_, PyAny>>>,
        x: Option<PyReadonlyArray1<'_, f64>>,
        y: Option<PyReadonlyArray1<'_, f64>>,
        crs: Option<String>,
    ) -> PyResult<Self> {
        let distance = distance.as_array();
        let preference = preference.as_ref().map(|p| p.as_array());
        let m = distance.len();
        if u.len() != m || v.len() != m || preference.as_ref().is_some_and(|p| p.len() != m) {
            return Err(bad_argument(format!(
                "u, v, distance (and preference) must have one entry an edge: got {}, {}, {m}{}",
                u.len(),
                v.len(),
                preference
                    .as_ref()
                    .map_or(String::new(), |p| format!(", {}", p.len()))
            )));
        }
        let label = |x: &Bound<'_, PyAny>| -> PyResult<String> { Ok(x.str()?.to_string()) };
        let mut b = GraphBuilder::new();
        if let Some(nodes) = &nodes {
            let (x, y) = (
                x.as_ref().map(|a| a.as_array()),
                y.as_ref().map(|a| a.as_array()),
            );
            if x.as_ref().is_some_and(|a| a.len() != nodes.len())
                || y.as_ref().is_some_and(|a| a.len() != nodes.len())
                || x.is_some() != y.is_some()
            {
                return Err(bad_argument(
                    "x and y must both be given, with one entry a node of `nodes`",
                ));
            }
            for (i, node) in nodes.iter().enumerate() {
                let coords = match (&x, &y) {
                    (Some(x), Some(y)) if x[i].is_finite() && y[i].is_finite() => {
                        Some([x[i], y[i], 0.0])
                    }
                    _ => None,
                };
                b.add_node(&label(node)?, coords)
                    .map_err(|e| bad_argument(format!("node {i}: {e}")))?;
            }
        }
        for i in 0..m {
            let a = b
                .node_or_insert(&label(&u[i])?)
                .map_err(|e| bad_argument(format!("edge {i}: {e}")))?;
            let c = b
                .node_or_insert(&label(&v[i])?)
                .map_err(|e| bad_argument(format!("edge {i}: {e}")))?;
            let edge = Edge {
                distance: distance[i],
                preference: preference.as_ref().map(|p| p[i]),
                ..Edge::default()
            };
            b.add_edge(a, c, edge)
                .map_err(|e| bad_argument(format!("edge {i}: {e}")))?;
        }
        let mut graph = Graph::of(b.build());
        graph.crs = crs;
        Ok(graph)
    }

    /// A graph from a networkx graph: `agvplan.from_networkx` (which see), as a static
    /// method.
    #[staticmethod]
    #[pyo3(signature = (graph, distance="length", preference=None, directed=None))]
    fn from_networkx<'py>(
        py: Python<'py>,
        graph: Bound<'py, PyAny>,
        distance: &str,
        preference: Option<&str>,
        directed: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        py.import("agvplan")?
            .getattr("from_networkx")?
            .call1((graph, distance, preference, directed))
    }

    /// The nodes as the input gave them: `label` (list), `x` and `y` (numpy arrays, NaN
    /// where a node has no coordinates), by node index (the indices of [`Graph::edges`]).
    fn nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = &self.inner;
        let coord = |v: NodeId, k: usize| g.node(v).coords.map_or(f64::NAN, |c| c[k]);
        let d = PyDict::new(py);
        d.set_item("label", self.labels())?;
        d.set_item(
            "x",
            PyArray1::from_iter(py, self.input_nodes().map(|v| coord(v, 0))),
        )?;
        d.set_item(
            "y",
            PyArray1::from_iter(py, self.input_nodes().map(|v| coord(v, 1))),
        )?;
        Ok(d)
    }

    /// Nodes of the graph.
    #[getter]
    fn node_count(&self) -> usize {
        self.input_nodes().count()
    }

    /// Edges of the graph (parallel ones each counted).
    #[getter]
    fn edge_count(&self) -> usize {
        self.input.len()
    }

    /// The node labels, by node index.
    fn labels(&self) -> Vec<String> {
        self.input_nodes()
            .map(|v| self.inner.label(v).to_string())
            .collect()
    }

    /// The edges as numpy arrays: `u` and `v` (node indices into [`labels`]), `distance`,
    /// and `preference` (NaN where an edge has none), by edge id.
    fn edges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = &self.inner;
        let ends: Vec<(usize, usize)> = self
            .input
            .iter()
            .map(|&(_, a, b)| {
                // Input edges join input nodes only.
                let at = |v: NodeId| self.position[v.index()].unwrap_or(usize::MAX);
                (at(a), at(b))
            })
            .collect();
        let d = PyDict::new(py);
        d.set_item(
            "u",
            PyArray1::from_iter(py, ends.iter().map(|e| e.0 as u64)),
        )?;
        d.set_item(
            "v",
            PyArray1::from_iter(py, ends.iter().map(|e| e.1 as u64)),
        )?;
        let ids = || self.input.iter().map(|&(e, _, _)| e);
        d.set_item(
            "distance",
            PyArray1::from_iter(py, ids().map(|e| g.distance(e))),
        )?;
        d.set_item(
            "preference",
            PyArray1::from_iter(py, ids().map(|e| g.edge(e).preference.unwrap_or(f64::NAN))),
        )?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Graph({} nodes, {} edges)",
            self.input_nodes().count(),
            self.input.len()
        )
    }
}

impl Graph {
    /// The Python graph of a library graph.
    pub(crate) fn of(inner: agvplan::graph::Graph) -> Self {
        Graph {
            position: inner.input_node_positions(),
            input: inner.input_edges(),
            inner,
            crs: None,
            plain: OnceLock::new(),
        }
    }

    /// The input's nodes (those that do not subdivide a parallel edge), in order.
    fn input_nodes(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.inner
            .node_ids()
            .filter(|&v| !self.inner.is_subdivision(v))
    }

    /// Checks `costs` as preferences by edge id: one an edge, each finite and >= 0.
    pub(crate) fn check_preferences(&self, costs: &[f64]) -> PyResult<()> {
        if costs.len() != self.input.len() {
            return Err(bad_argument(format!(
                "preferences has {} entries, the graph {} edges",
                costs.len(),
                self.input.len()
            )));
        }
        if let Some(i) = costs.iter().position(|c| !(c.is_finite() && *c >= 0.0)) {
            return Err(bad_argument(format!(
                "preferences[{i}] is {}: a preference is finite and >= 0",
                costs[i]
            )));
        }
        Ok(())
    }

    /// A copy for planning with `costs` (checked by [`Graph::check_preferences`]) as edge `e`'s
    /// preference: the nodes, distances and slopes, not the extra attributes.
    pub(crate) fn with_checked_preferences(&self, costs: &[f64]) -> agvplan::graph::Graph {
        let plain = self.plain.get_or_init(|| {
            let mut g = self.inner.clone();
            for e in self.inner.edge_ids() {
                let edge = g.edge_mut(e);
                edge.attributes.clear();
                edge.geometry.clear();
            }
            g
        });
        let mut g = plain.clone();
        for (&(e, _, _), &c) in self.input.iter().zip(costs) {
            g.edge_mut(e).preference = Some(c);
        }
        g.zero_connectors();
        g
    }

    /// [`Graph::check_preferences`], then [`Graph::with_checked_preferences`].
    pub(crate) fn with_preferences(&self, costs: &[f64]) -> PyResult<agvplan::graph::Graph> {
        self.check_preferences(costs)?;
        Ok(self.with_checked_preferences(costs))
    }
}
