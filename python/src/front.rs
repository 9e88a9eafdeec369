//! `agvplan.pareto_front`: the exact Pareto front of a mission, its points as numpy arrays.

use crate::errors::to_py;
use crate::graph::Graph;
use crate::interruptible;
use crate::solve::Mandatory;
use agvplan::mission::Mission;
use agvplan::planning::{FrontMethod, FrontStatus};
use numpy::{PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

/// The exact Pareto front of a mission: its non-dominated walks by increasing distance (so
/// strictly decreasing preference). `status` is `complete`, or `time-limit` / `memory-limit`
/// (the points proven by then, each exact; others may be missing).
#[pyclass(module = "agvplan", frozen, get_all)]
pub struct Front {
    /// `complete`, `time-limit` or `memory-limit`.
    pub status: String,
    /// Each point's total distance.
    pub distance: Vec<f64>,
    /// Each point's total preference.
    pub preference: Vec<f64>,
    /// Each point's walk (node labels).
    pub walks: Vec<Vec<String>>,
    /// Pareto pieces between terminal pairs.
    pub pieces: usize,
    /// Seconds of the Pareto searches and of the DP.
    pub seconds: (f64, f64),
}

#[pymethods]
impl Front {
    /// The points as an `[n, 2]` array: distance, preference.
    fn to_numpy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<Vec<f64>> = self
            .distance
            .iter()
            .zip(&self.preference)
            .map(|(&d, &p)| vec![d, p])
            .collect();
        PyArray2::from_vec2(py, &rows).expect("rows of two")
    }

    /// The points as a pandas DataFrame (columns distance, preference, walk); needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas")?;
        let columns = pyo3::types::PyDict::new(py);
        columns.set_item("distance", self.distance.clone())?;
        columns.set_item("preference", self.preference.clone())?;
        columns.set_item("walk", self.walks.clone())?;
        pandas.call_method1("DataFrame", (columns,))
    }

    fn __len__(&self) -> usize {
        self.distance.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Front({} points, status={:?})",
            self.distance.len(),
            self.status
        )
    }
}

/// The exact Pareto front (distance, preference) of a mission (the graph's preferences, or
/// `preferences` by edge id), within `time_limit` seconds if given and the run's memory budget.
#[pyfunction]
#[pyo3(signature = (graph, start, end, mandatory=Mandatory::Labels(Vec::new()), *, preferences=None, time_limit=None))]
pub fn pareto_front(
    py: Python<'_>,
    graph: &Graph,
    start: &str,
    end: &str,
    mandatory: Mandatory,
    preferences: Option<PyReadonlyArray1<'_, f64>>,
    time_limit: Option<f64>,
) -> PyResult<Front> {
    let owned = match &preferences {
        Some(p) => Some(graph.with_preferences(p.as_slice()?)?),
        None => None,
    };
    let g = owned.as_ref().unwrap_or(&graph.inner);
    let spec = mandatory.spec();
    let front = interruptible::run(py, || {
        let mission = Mission::from_labels(g, start, end, &spec)?;
        agvplan::planning::pareto_front_within(
            g,
            &mission,
            FrontMethod::Auto,
            agvplan::memory::limit(),
            time_limit,
            None,
        )
    })?
    .map_err(to_py)?;
    let status = match front.status {
        FrontStatus::Complete => "complete",
        FrontStatus::TimeLimit => "time-limit",
        FrontStatus::MemoryLimit => "memory-limit",
    };
    Ok(Front {
        status: status.into(),
        distance: front.points.iter().map(|p| p.distance).collect(),
        preference: front.points.iter().map(|p| p.preference).collect(),
        walks: front
            .points
            .iter()
            .map(|p| g.walk_labels(&p.walk))
            .collect(),
        pieces: front.pieces,
        seconds: (front.reduction_seconds, front.dp_seconds),
    })
}
