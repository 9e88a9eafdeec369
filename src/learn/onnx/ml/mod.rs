//! ONNX-ML operators (domain `ai.onnx.ml`, <https://onnx.ai/onnx/operators/#ai-onnx-ml>)
//! that scikit-learn (skl2onnx), XGBoost and LightGBM (onnxmltools) export.

mod array_feature_extractor;
mod binarizer;
mod imputer;
mod linear_classifier;
mod linear_regressor;
mod normalizer;
mod post_transform;
mod scaler;
mod tree_ensemble;
mod tree_ensemble_classifier;
mod tree_ensemble_regressor;
mod zipmap;

use super::operator::{BuildError, Built, NodeContext};

/// The ONNX-ML operator `op_type`, or [`BuildError::Unsupported`].
pub fn build(op_type: &str, node: &NodeContext) -> Built {
    match op_type {
        "Scaler" => scaler::Scaler::build(node),
        "Imputer" => imputer::Imputer::build(node),
        "Normalizer" => normalizer::Normalizer::build(node),
        "Binarizer" => binarizer::Binarizer::build(node),
        "LinearClassifier" => linear_classifier::LinearClassifier::build(node),
        "LinearRegressor" => linear_regressor::LinearRegressor::build(node),
        "TreeEnsembleClassifier" => tree_ensemble_classifier::TreeEnsembleClassifier::build(node),
        "TreeEnsembleRegressor" => tree_ensemble_regressor::TreeEnsembleRegressor::build(node),
        "ZipMap" => zipmap::ZipMap::build(node),
        "ArrayFeatureExtractor" => Ok(Box::new(array_feature_extractor::ArrayFeatureExtractor)),
        _ => Err(BuildError::Unsupported),
    }
}
