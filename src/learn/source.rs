//! Where a solve's per-edge preferences come from: the graph, a model file, a preferences file
//! or the simulator.

use super::costs::{apply_model, apply_oracle, CostKind};
use crate::error::Result;
use crate::graph::Graph;
use crate::sim::Weather;

/// Where per-edge preferences come from when a graph does not carry its own.
#[derive(Debug, Clone, PartialEq)]
pub enum PreferenceSource {
    /// The graph's own preferences (or none).
    Graph,
    /// A model file's predictions under a weather.
    Model {
        /// The model file (agvplan JSON, or ONNX by the `.onnx` extension).
        path: std::path::PathBuf,
        /// How an ONNX model's output reads.
        reading: super::onnx::OnnxOutput,
        /// The weather the predictions are made for.
        weather: Weather,
    },
    /// A file of per-edge probabilities or costs ([`super::exchange`]).
    File {
        /// The preferences file (CSV).
        path: std::path::PathBuf,
    },
    /// The simulator's true failure probabilities under a weather.
    Oracle {
        /// The weather.
        weather: Weather,
    },
}

impl PreferenceSource {
    /// Sets `graph`'s preferences from this source, as `kind` costs.
    pub fn apply(&self, graph: &mut Graph, kind: CostKind) -> Result<()> {
        match self {
            PreferenceSource::Graph => Ok(()),
            PreferenceSource::Model {
                path,
                reading,
                weather,
            } => {
                let model = super::model_file::AnyModel::load(path, *reading)?;
                apply_model(graph, &model, model.feature_set(), *weather, kind)
            }
            PreferenceSource::File { path } => {
                super::exchange::apply_preferences_file(graph, path, kind)
            }
            PreferenceSource::Oracle { weather } => {
                apply_oracle(graph, &crate::sim::FailureModel::default(), *weather, kind)
            }
        }
    }
}
