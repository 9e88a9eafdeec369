//! `agvplan.Replanner`: plan, then replan from where the vehicle is as edges close or grow
//! costlier and mandatory nodes appear, reusing the Pareto searches still valid.

use crate::errors::to_py;
use crate::graph::Graph;
use crate::interruptible;
use crate::plan::Plan;
use crate::solve::{Mandatory, Options};
use agvplan::mission::Mission;
use agvplan::planning::{Changes, ReplanRequest};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Plans and replans missions on one graph, keeping the engines' Pareto searches between plans
/// where no change touches them (an edge made cheaper clears them). The keywords are those of
/// `solve`; `preferences` (by edge id) replaces the graph's own.
#[pyclass(module = "agvplan")]
pub struct Replanner {
    inner: agvplan::planning::Replanner,
}

#[pymethods]
impl Replanner {
    #[new]
    #[pyo3(signature = (graph, *, objective="lex", eps=0.0, lam=1.0, probe="greedy", preferences=None, engine="auto", time_limit=None, lp_bound="auto"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        graph: &Graph,
        objective: &str,
        eps: f64,
        lam: f64,
        probe: &str,
        preferences: Option<PyReadonlyArray1<'_, f64>>,
        engine: &str,
        time_limit: Option<f64>,
        lp_bound: &str,
    ) -> PyResult<Self> {
        let options = Options::new(
            objective, eps, lam, probe, engine, time_limit, None, lp_bound,
        )?;
        let g = match &preferences {
            Some(p) => graph.with_preferences(p.as_slice()?)?,
            None => graph.inner.clone(),
        };
        let inner = agvplan::planning::Replanner::new(g, &options.settings).map_err(to_py)?;
        Ok(Replanner { inner })
    }

    /// Plans a walk from `start` to `end` through every `mandatory` node on the current graph.
    #[pyo3(signature = (start, end, mandatory=Mandatory::Labels(Vec::new())))]
    fn plan(
        &mut self,
        py: Python<'_>,
        start: &str,
        end: &str,
        mandatory: Mandatory,
    ) -> PyResult<Plan> {
        let spec = mandatory.spec();
        let inner = &mut self.inner;
        let report = interruptible::run(py, || {
            let mission = Mission::from_labels(inner.graph(), start, end, &spec)?;
            inner.plan(&mission)
        })?
        .map_err(to_py)?;
        Ok(Plan::of(self.inner.graph(), &report))
    }

    /// Applies the changes and plans the rest of the mission from `current` to `end`: the
    /// `mandatory` nodes and `new_mandatory` ones, less those `visited`. `blocked`: edges as
    /// `(u, v)` label pairs that can no longer be used; `recost`: `{(u, v): cost}` new
    /// preferences. The changes stay for later plans.
    #[pyo3(signature = (current, end, mandatory, *, visited=Vec::new(), blocked=Vec::new(), recost=None, new_mandatory=Vec::new()))]
    #[allow(clippy::too_many_arguments)]
    fn replan(
        &mut self,
        py: Python<'_>,
        current: String,
        end: String,
        mandatory: Vec<String>,
        visited: Vec<String>,
        blocked: Vec<(String, String)>,
        recost: Option<Bound<'_, PyAny>>,
        new_mandatory: Vec<String>,
    ) -> PyResult<Plan> {
        // A dict's items in its order, or a list of ((u, v), cost) pairs.
        let recost: Vec<((String, String), f64)> = match recost {
            None => Vec::new(),
            Some(r) => match r.cast::<PyDict>() {
                Ok(d) => d
                    .iter()
                    .map(|(k, v)| Ok((k.extract()?, v.extract()?)))
                    .collect::<PyResult<_>>()?,
                Err(_) => r.extract()?,
            },
        };
        let request = ReplanRequest {
            current,
            end,
            mandatory,
            visited,
            changes: Changes {
                blocked,
                recost,
                new_mandatory,
            },
        };
        let inner = &mut self.inner;
        let (_, report) = interruptible::run(py, || inner.replan(&request))?.map_err(to_py)?;
        Ok(Plan::of(self.inner.graph(), &report))
    }

    /// The graph with every change applied so far.
    #[getter]
    fn graph(&self) -> Graph {
        Graph::of(self.inner.graph().clone())
    }

    fn __repr__(&self) -> String {
        let g = self.inner.graph();
        format!(
            "Replanner({} nodes, {} edges)",
            g.node_count(),
            g.edge_count()
        )
    }
}
