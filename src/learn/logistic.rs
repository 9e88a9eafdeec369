//! The logistic-regression baseline, fitted with linfa-logistic (which is built on ndarray 0.16:
//! the arrays cross that boundary through the renamed `ndarray16` dependency).
//!
//! Two traps of linfa-logistic are handled here: its default `alpha` is 1.0 (L2 on), so the
//! regularisation is an explicit parameter; and its probabilities are those of its `pos` class,
//! which is not always label 1, so the fitted coefficients are turned around when needed. The
//! stored model is our own (coefficients on standardised features), so loading needs no linfa.

use super::data::{Samples, Standardizer};
use super::{Fit, Predict};
use crate::error::{Error, Result};
use linfa::traits::Fit as _;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Unchecked parameters. Defaults: `alpha` (L2 weight) 1e-4, at most 200 iterations of
/// L-BFGS, gradient tolerance 1e-6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LogisticParams {
    /// L2 weight (linfa's `alpha`).
    pub alpha: f64,
    /// Most L-BFGS iterations.
    pub max_iterations: u64,
    /// Gradient norm at which the optimiser stops.
    pub gradient_tolerance: f64,
}

impl Default for LogisticParams {
    fn default() -> Self {
        Self {
            alpha: 1e-4,
            max_iterations: 200,
            gradient_tolerance: 1e-6,
        }
    }
}

/// Parameters that passed [`LogisticParams::check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidLogisticParams(LogisticParams);

impl LogisticParams {
    /// Validates the parameters.
    pub fn check(&self) -> Result<ValidLogisticParams> {
        if !(self.alpha.is_finite() && self.alpha >= 0.0) {
            return Err(Error::setting("alpha", "must be finite and >= 0"));
        }
        if self.max_iterations == 0
            || self.gradient_tolerance.is_nan()
            || self.gradient_tolerance <= 0.0
        {
            return Err(Error::setting(
                "max_iterations",
                "iterations must be >= 1 and the gradient tolerance > 0",
            ));
        }
        Ok(ValidLogisticParams(*self))
    }
}

/// `p(feasible) = sigmoid(weights . standardised(x) + intercept)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Logistic {
    /// Input standardisation, from the training set.
    pub standardizer: Standardizer,
    /// Weights of the standardised features (for `p(feasible)`).
    pub weights: Vec<f64>,
    /// Intercept (for `p(feasible)`).
    pub intercept: f64,
}

/// How the fit went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogisticHistory {
    /// Wall-clock seconds of the fit.
    pub seconds: f64,
}

impl Predict for Logistic {
    fn predict_feasible(&self, x: &ndarray::Array2<f64>) -> Vec<f64> {
        let xs = self.standardizer.transform(x);
        xs.rows()
            .into_iter()
            .map(|r| {
                let z: f64 =
                    r.iter().zip(&self.weights).map(|(a, w)| a * w).sum::<f64>() + self.intercept;
                1.0 / (1.0 + (-z).exp())
            })
            .collect()
    }
}

impl Fit for ValidLogisticParams {
    type Model = Logistic;
    type History = LogisticHistory;

    /// The validation set is not used (no early stopping); it is accepted for a common API.
    fn fit(
        &self,
        train: &Samples,
        _valid: &Samples,
        _progress: &mut dyn FnMut(usize, f64, f64),
    ) -> Result<(Logistic, LogisticHistory)> {
        let started = Instant::now();
        let standardizer = Standardizer::fit(&train.x);
        let xs = standardizer.transform(&train.x);
        let records = ndarray16::Array2::from_shape_vec(xs.dim(), xs.iter().copied().collect())
            .expect("same shape");
        let targets =
            ndarray16::Array1::from(train.y.iter().map(|&y| y as usize).collect::<Vec<_>>());
        let dataset = linfa::Dataset::new(records, targets);
        let p = self.0;
        let fitted = linfa_logistic::LogisticRegression::default()
            .alpha(p.alpha)
            .max_iterations(p.max_iterations)
            .gradient_tolerance(p.gradient_tolerance)
            .fit(&dataset)
            .map_err(|e| Error::Solver(format!("logistic regression (linfa) failed: {e}")))?;
        // linfa's probabilities are of its `pos` class; we want those of label 1.
        let sign = if fitted.labels().pos.class == 1 {
            1.0
        } else {
            -1.0
        };
        Ok((
            Logistic {
                standardizer,
                weights: fitted.params().iter().map(|w| sign * w).collect(),
                intercept: sign * fitted.intercept(),
            },
            LogisticHistory {
                seconds: started.elapsed().as_secs_f64(),
            },
        ))
    }
}
