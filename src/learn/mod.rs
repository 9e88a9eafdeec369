//! Learners of autonomous feasibility: the paper's neural network, the logistic-regression
//! baseline and a random forest, their scores, model files, and the edge preference costs they give.

pub mod costs;
pub mod data;
pub mod decision;
pub mod decision_data;
pub mod decision_fit;
pub mod decision_model;
pub mod exchange;
pub mod forest;
pub mod logistic;
pub mod metrics;
pub mod mlp;
pub mod model_file;
pub mod onnx;
pub mod pfyl;
pub mod source;
pub mod spo_plus;
pub mod train;
pub mod train_decision;

pub use data::Samples;

use crate::error::Result;
use ndarray::Array2;

/// A model that predicts the probability that a traversal is feasible.
pub trait Predict {
    /// `p(feasible)` for each row of raw (unstandardised) features.
    fn predict_feasible(&self, x: &Array2<f64>) -> Vec<f64>;
}

/// Checked hyper-parameters that train a model.
pub trait Fit {
    /// The trained model.
    type Model: Predict;
    /// What training reports (loss curves, time).
    type History;
    /// Trains on `train`, using `valid` for early stopping where the learner has it;
    /// `progress(epoch, train_loss, valid_loss)` is called after each epoch.
    fn fit(
        &self,
        train: &Samples,
        valid: &Samples,
        progress: &mut dyn FnMut(usize, f64, f64),
    ) -> Result<(Self::Model, Self::History)>;
}
#[cfg(test)]
mod decision_tests;
