//! From predictions to per-edge preference costs for the planner.

use super::data::FeatureSet;
use super::Predict;
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::sim::{EdgeConditions, Teacher, Weather};
use ndarray::Array2;

/// How a feasibility probability `p` becomes a cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CostKind {
    /// `1 - p`: the expected number of interventions; walks minimise its sum.
    Expected,
    /// `1` if `p < 0.5`, else `0`: the rounded prediction, as the paper classifies.
    Binary,
    /// `-ln p`: walks minimise it to maximise the probability of no intervention at all.
    Neglog,
}

/// Smallest probability fed to `-ln p`, so a certain failure costs about 20.7, not infinity.
pub const MIN_PROBABILITY: f64 = 1e-9;

impl CostKind {
    /// The cost of an edge traversed autonomously with probability `p_feasible`.
    pub fn cost(self, p_feasible: f64) -> f64 {
        match self {
            CostKind::Expected => (1.0 - p_feasible).clamp(0.0, 1.0),
            CostKind::Binary => f64::from(u8::from(p_feasible < 0.5)),
            CostKind::Neglog => -p_feasible.clamp(MIN_PROBABILITY, 1.0).ln(),
        }
    }
}

/// The features `set` of every edge under a weather, one row per edge (edge order).
pub fn edge_features(graph: &Graph, weather: Weather, set: FeatureSet) -> Result<Array2<f64>> {
    let mut x = Array2::zeros((graph.edge_count(), set.names().len()));
    for e in graph.edge_ids() {
        let edge = graph.edge(e);
        let slope = edge.max_slope.ok_or_else(|| {
            let (u, v) = graph.endpoints(e);
            Error::InvalidGraph(format!(
                "edge {}-{} has no max_slope: learned preferences need a terrain graph",
                graph.label(u),
                graph.label(v)
            ))
        })?;
        let row = [
            f64::from(weather.rain),
            f64::from(weather.fog),
            f64::from(weather.wind),
            slope,
            edge.distance,
        ];
        for (j, v) in row.iter().enumerate() {
            x[[e.index(), j]] = *v;
        }
        if set == FeatureSet::Extended {
            let c = EdgeConditions::of(edge)?;
            for (j, v) in [c.wetness, c.vegetation, c.exposure, c.roughness, c.stream]
                .iter()
                .enumerate()
            {
                x[[e.index(), 5 + j]] = *v;
            }
        }
    }
    Ok(x)
}

/// Sets every edge's preference from the predictions under `weather` of a model reading the
/// features `set`.
pub fn apply_model(
    graph: &mut Graph,
    model: &dyn Predict,
    set: FeatureSet,
    weather: Weather,
    kind: CostKind,
) -> Result<()> {
    let p = model.predict_feasible(&edge_features(graph, weather, set)?);
    if let Some(bad) = p.iter().find(|p| !(0.0..=1.0).contains(*p)) {
        return Err(Error::Solver(format!(
            "the model predicted {bad}, not a probability in [0, 1]"
        )));
    }
    let ids: Vec<_> = graph.edge_ids().collect();
    for (e, p) in ids.into_iter().zip(p) {
        graph.edge_mut(e).preference = Some(kind.cost(p));
    }
    graph.zero_connectors();
    Ok(())
}

/// Sets every edge's preference from the teacher's true failure probability (the oracle: what
/// no learner can beat).
pub fn apply_oracle(
    graph: &mut Graph,
    teacher: &dyn Teacher,
    weather: Weather,
    kind: CostKind,
) -> Result<()> {
    let ids: Vec<_> = graph.edge_ids().collect();
    for e in ids {
        if graph.is_connector(e) {
            graph.edge_mut(e).preference = Some(0.0);
            continue;
        }
        let c = EdgeConditions::of(graph.edge(e))?;
        let p = 1.0 - teacher.failure_probability(&c, weather);
        graph.edge_mut(e).preference = Some(kind.cost(p));
    }
    Ok(())
}
