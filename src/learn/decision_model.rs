//! The models that train through the decision ([`super::decision_fit`]): logistic regression
//! and the network, each seen as a parameter vector `theta`, the logits `z(x; theta)` of
//! standardised rows (`p(feasible) = sigmoid(z)`, predicted cost `1 - p`), and the gradient
//! of `sum_e g_e z_e` with respect to `theta` for per-edge weights `g` (backpropagation: the
//! decision loss's gradient with respect to the logits comes in as `g`).

use super::data::Standardizer;
use super::logistic::Logistic;
use super::mlp::{Layer, Mlp};
use ndarray::{Array1, Array2};

/// A model trained by [`super::decision_fit::fit_decision`].
pub trait DecisionModel: Clone + Sync {
    /// Its input standardisation (kept from the BCE fit).
    fn standardizer(&self) -> &Standardizer;
    /// Features it reads.
    fn inputs(&self) -> usize;
    /// Its parameters as one vector.
    fn theta(&self) -> Vec<f64>;
    /// The same model with parameters `theta` (as [`DecisionModel::theta`] orders them).
    fn with_theta(&self, theta: &[f64]) -> Self;
    /// The logit of each standardised row under `theta`.
    fn logits(&self, xs: &Array2<f64>, theta: &[f64]) -> Vec<f64>;
    /// `d (sum_e g_e z_e) / d theta`, `z` the logits of `xs` under `theta`.
    fn logit_gradient(&self, xs: &Array2<f64>, theta: &[f64], g: &[f64]) -> Vec<f64>;
}

impl DecisionModel for Logistic {
    fn standardizer(&self) -> &Standardizer {
        &self.standardizer
    }

    fn inputs(&self) -> usize {
        self.weights.len()
    }

    /// The weights, then the intercept.
    fn theta(&self) -> Vec<f64> {
        self.weights
            .iter()
            .copied()
            .chain([self.intercept])
            .collect()
    }

    fn with_theta(&self, theta: &[f64]) -> Self {
        let (weights, intercept) = theta.split_at(theta.len() - 1);
        Logistic {
            standardizer: self.standardizer.clone(),
            weights: weights.to_vec(),
            intercept: intercept[0],
        }
    }

    fn logits(&self, xs: &Array2<f64>, theta: &[f64]) -> Vec<f64> {
        let (weights, intercept) = theta.split_at(theta.len() - 1);
        xs.rows()
            .into_iter()
            .map(|r| r.iter().zip(weights).map(|(a, w)| a * w).sum::<f64>() + intercept[0])
            .collect()
    }

    fn logit_gradient(&self, xs: &Array2<f64>, theta: &[f64], g: &[f64]) -> Vec<f64> {
        let mut grad = vec![0.0; theta.len()];
        for (e, &chain) in g.iter().enumerate() {
            if chain == 0.0 {
                continue;
            }
            for (j, x) in xs.row(e).iter().enumerate() {
                grad[j] += chain * x;
            }
            grad[theta.len() - 1] += chain;
        }
        grad
    }
}

impl DecisionModel for Mlp {
    fn standardizer(&self) -> &Standardizer {
        &self.standardizer
    }

    fn inputs(&self) -> usize {
        self.layers.first().map_or(0, |l| l.w.nrows())
    }

    /// Layer by layer from the input: the weights (row-major), then the biases.
    fn theta(&self) -> Vec<f64> {
        self.layers
            .iter()
            .flat_map(|l| l.w.iter().chain(l.b.iter()).copied().collect::<Vec<f64>>())
            .collect()
    }

    fn with_theta(&self, theta: &[f64]) -> Self {
        let mut at = 0;
        let layers = self
            .layers
            .iter()
            .map(|l| {
                let (rows, cols) = l.w.dim();
                let w = Array2::from_shape_vec((rows, cols), theta[at..at + rows * cols].to_vec())
                    .expect("theta holds every weight");
                at += rows * cols;
                let b = Array1::from(theta[at..at + cols].to_vec());
                at += cols;
                Layer { w, b }
            })
            .collect();
        Mlp {
            standardizer: self.standardizer.clone(),
            layers,
        }
    }

    fn logits(&self, xs: &Array2<f64>, theta: &[f64]) -> Vec<f64> {
        self.with_theta(theta).logits_standardized(xs).to_vec()
    }

    fn logit_gradient(&self, xs: &Array2<f64>, theta: &[f64], g: &[f64]) -> Vec<f64> {
        let net = self.with_theta(theta);
        let dz = Array2::from_shape_fn((xs.nrows(), 1), |(i, _)| g[i]);
        net.backprop(xs, dz)
            .into_iter()
            .flat_map(|(w, b)| w.iter().chain(b.iter()).copied().collect::<Vec<f64>>())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::data::Standardizer;

    fn check_gradient<M: DecisionModel>(model: &M, xs: &Array2<f64>) {
        let theta = model.theta();
        assert_eq!(model.with_theta(&theta).theta(), theta, "theta round-trips");
        let g: Vec<f64> = (0..xs.nrows()).map(|e| 0.3 - 0.1 * e as f64).collect();
        let objective =
            |t: &[f64]| -> f64 { model.logits(xs, t).iter().zip(&g).map(|(z, g)| z * g).sum() };
        let grad = model.logit_gradient(xs, &theta, &g);
        for k in 0..theta.len() {
            let h = 1e-6;
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[k] += h;
            down[k] -= h;
            let numeric = (objective(&up) - objective(&down)) / (2.0 * h);
            assert!(
                (numeric - grad[k]).abs() < 1e-5 * (1.0 + numeric.abs()),
                "parameter {k}: {numeric} against {}",
                grad[k]
            );
        }
    }

    fn rows() -> Array2<f64> {
        Array2::from_shape_fn((6, 3), |(i, j)| ((i * 3 + j) as f64 * 0.7).sin())
    }

    fn standardizer() -> Standardizer {
        Standardizer {
            mean: vec![0.0; 3],
            std: vec![1.0; 3],
        }
    }

    #[test]
    fn the_logistic_gradient_matches_finite_differences() {
        let model = Logistic {
            standardizer: standardizer(),
            weights: vec![0.5, -0.2, 0.1],
            intercept: 0.3,
        };
        check_gradient(&model, &rows());
    }

    #[test]
    fn the_network_gradient_matches_finite_differences() {
        let layer = |rows: usize, cols: usize, seed: f64| Layer {
            w: Array2::from_shape_fn((rows, cols), |(i, j)| (seed + (i * cols + j) as f64).cos()),
            b: Array1::from_shape_fn(cols, |j| 0.1 * (seed + j as f64).sin()),
        };
        let model = Mlp {
            standardizer: standardizer(),
            layers: vec![layer(3, 4, 1.0), layer(4, 3, 2.0), layer(3, 1, 3.0)],
        };
        assert_eq!(model.inputs(), 3);
        check_gradient(&model, &rows());
    }
}
