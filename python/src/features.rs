//! `agvplan.features`: every edge's features under a weather, as `agvplan features` writes them.

use crate::errors::{bad_argument, to_py};
use crate::graph::Graph;
use agvplan::learn::data::FeatureSet;
use agvplan::sim::Weather;
use numpy::{PyArray2, ToPyArray};
use pyo3::prelude::*;

/// The features of every edge (rows by edge id) under `weather` = (rain, fog, wind), integers
/// 0..10: `set="paper"` gives the paper's five (rain, fog, wind, max slope, distance),
/// `"extended"` the columns of `agvplan features`. Returns (array, column names).
#[pyfunction]
#[pyo3(signature = (graph, weather, set="paper"))]
pub fn features<'py>(
    py: Python<'py>,
    graph: &Graph,
    weather: (i64, i64, i64),
    set: &str,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Vec<String>)> {
    let set = match set {
        "paper" => FeatureSet::Paper,
        "extended" => FeatureSet::Extended,
        other => {
            return Err(bad_argument(format!(
                "set '{other}' is not one of paper, extended"
            )))
        }
    };
    let w = Weather::new(weather.0, weather.1, weather.2).map_err(to_py)?;
    let x = py
        .detach(|| agvplan::learn::costs::edge_features(&graph.inner, w, set))
        .map_err(to_py)?;
    let names = set.names().iter().map(|s| s.to_string()).collect();
    Ok((x.to_pyarray(py), names))
}
