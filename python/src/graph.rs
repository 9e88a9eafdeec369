//! `agvplan.Graph`: a graph read from a file or built from numpy arrays of edges, its labels
//! kept; edges out as numpy arrays.

use crate::errors::{bad_argument, to_py};
use agvplan::graph::{Edge, EdgeId, GraphBuilder};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::OnceLock;

/// An undirected graph with a distance (and optionally a preference) on every edge, nodes
/// named by labels. Edge ids are positions `0..edge_count` in the order the edges were given.
#[pyclass(module = "agvplan", frozen)]
pub struct Graph {
    pub(crate) inner: agvplan::graph::Graph,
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
    /// `distance[i]` and, if given, `preference[i]`.
    #[staticmethod]
    #[pyo3(signature = (u, v, distance, preference=None))]
    fn from_edges(
        u: Vec<Bound<'_, PyAny>>,
        v: Vec<Bound<'_, PyAny>>,
        distance: PyReadonlyArray1<'_, f64>,
        preference: Option<PyReadonlyArray1<'_, f64>>,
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
        let mut b = GraphBuilder::new();
        for i in 0..m {
            let label = |x: &Bound<'_, PyAny>| -> PyResult<String> { Ok(x.str()?.to_string()) };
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
        Ok(Graph::of(b.build()))
    }

    /// Nodes of the graph.
    #[getter]
    fn node_count(&self) -> usize {
        self.inner.node_count()
    }

    /// Edges of the graph.
    #[getter]
    fn edge_count(&self) -> usize {
        self.inner.edge_count()
    }

    /// The node labels, by node index.
    fn labels(&self) -> Vec<String> {
        self.inner
            .node_ids()
            .map(|v| self.inner.label(v).to_string())
            .collect()
    }

    /// The edges as numpy arrays: `u` and `v` (node indices into [`labels`]), `distance`,
    /// and `preference` (NaN where an edge has none), by edge id.
    fn edges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = &self.inner;
        let ends: Vec<(usize, usize)> = g
            .edge_ids()
            .map(|e| {
                let (a, b) = g.endpoints(e);
                (a.index(), b.index())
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
        d.set_item(
            "distance",
            PyArray1::from_iter(py, g.edge_ids().map(|e| g.distance(e))),
        )?;
        d.set_item(
            "preference",
            PyArray1::from_iter(
                py,
                g.edge_ids()
                    .map(|e| g.edge(e).preference.unwrap_or(f64::NAN)),
            ),
        )?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Graph({} nodes, {} edges)",
            self.inner.node_count(),
            self.inner.edge_count()
        )
    }
}

impl Graph {
    /// The Python graph of a library graph.
    pub(crate) fn of(inner: agvplan::graph::Graph) -> Self {
        Graph {
            inner,
            plain: OnceLock::new(),
        }
    }

    /// Checks `costs` as preferences by edge id: one an edge, each finite and >= 0.
    pub(crate) fn check_preferences(&self, costs: &[f64]) -> PyResult<()> {
        if costs.len() != self.inner.edge_count() {
            return Err(bad_argument(format!(
                "preferences has {} entries, the graph {} edges",
                costs.len(),
                self.inner.edge_count()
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
        for (i, &c) in costs.iter().enumerate() {
            g.edge_mut(EdgeId::new(i)).preference = Some(c);
        }
        g
    }

    /// [`Graph::check_preferences`], then [`Graph::with_checked_preferences`].
    pub(crate) fn with_preferences(&self, costs: &[f64]) -> PyResult<agvplan::graph::Graph> {
        self.check_preferences(costs)?;
        Ok(self.with_checked_preferences(costs))
    }
}
