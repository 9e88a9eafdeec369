//! The paper's network: fully connected layers with ReLU between them and a sigmoid output,
//! trained on binary cross-entropy (in the stable form on logits) by mini-batch SGD with
//! momentum, with early stopping on the validation loss (best weights restored).
//!
//! Hand-written on ndarray: measured for this issue at about 7x the training speed of candle
//! for this size of network, with a build of seconds.

use super::data::{Samples, Standardizer};
use super::{Fit, Predict};
use crate::error::{Error, Result};
use ndarray::{Array1, Array2, Axis};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Unchecked hyper-parameters; [`MlpParams::check`] validates them.
///
/// Defaults: hidden widths `[32, 32, 32]` (with the output, 4 fully connected layers),
/// learning rate 0.05, momentum 0.9, batch size 64, at most 200 epochs, patience 10 epochs,
/// seed 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MlpParams {
    /// Widths of the hidden layers.
    pub hidden: Vec<usize>,
    /// SGD step size.
    pub learning_rate: f64,
    /// SGD momentum.
    pub momentum: f64,
    /// Mini-batch size.
    pub batch_size: usize,
    /// Most epochs.
    pub max_epochs: usize,
    /// Epochs without a better validation loss before stopping.
    pub patience: usize,
    /// Seed of the initialisation and the shuffling.
    pub seed: u64,
}

impl Default for MlpParams {
    fn default() -> Self {
        Self {
            hidden: vec![32, 32, 32],
            learning_rate: 0.05,
            momentum: 0.9,
            batch_size: 64,
            max_epochs: 200,
            patience: 10,
            seed: 1,
        }
    }
}

/// Hyper-parameters that passed [`MlpParams::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidMlpParams(MlpParams);

impl MlpParams {
    /// Validates the hyper-parameters.
    pub fn check(&self) -> Result<ValidMlpParams> {
        let bad = |m: &str| Err(Error::setting("mlp", m));
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return bad("hidden layer widths must be at least 1, and at least one layer is needed");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return bad("learning rate must be positive");
        }
        if !(0.0..1.0).contains(&self.momentum) {
            return bad("momentum must be in [0, 1)");
        }
        if self.batch_size == 0 || self.max_epochs == 0 || self.patience == 0 {
            return bad("batch size, epochs and patience must be at least 1");
        }
        Ok(ValidMlpParams(self.clone()))
    }
}

/// One fully connected layer: `out = in . w + b`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Layer {
    /// Weights, `inputs x outputs`.
    pub w: Array2<f64>,
    /// Biases.
    pub b: Array1<f64>,
}

/// The gradient of a layer's weights and biases.
pub type LayerGradient = (Array2<f64>, Array1<f64>);

/// A trained network with the standardisation of its training set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// Input standardisation, from the training set.
    pub standardizer: Standardizer,
    /// The layers, input to output.
    pub layers: Vec<Layer>,
}

/// How training went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainHistory {
    /// Epochs run.
    pub epochs: usize,
    /// The epoch whose weights were kept (least validation loss).
    pub best_epoch: usize,
    /// Training loss per epoch.
    pub train_loss: Vec<f64>,
    /// Validation loss per epoch.
    pub valid_loss: Vec<f64>,
    /// Wall-clock seconds of training.
    pub seconds: f64,
    /// Training rows processed per second.
    pub rows_per_second: f64,
}

fn sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// Binary cross-entropy of logit `z` against label `y`, stable for any `z`:
/// `max(z, 0) - z y + ln(1 + exp(-|z|))`.
pub fn bce_with_logit(z: f64, y: f64) -> f64 {
    z.max(0.0) - z * y + (-z.abs()).exp().ln_1p()
}

/// A standard normal draw (Box-Muller).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

impl Mlp {
    /// He-initialised layers `inputs -> hidden... -> 1`.
    fn init(
        inputs: usize,
        hidden: &[usize],
        standardizer: Standardizer,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let mut widths = vec![inputs];
        widths.extend_from_slice(hidden);
        widths.push(1);
        let layers = widths
            .windows(2)
            .map(|w| {
                let scale = (2.0 / w[0] as f64).sqrt();
                Layer {
                    w: Array2::from_shape_fn((w[0], w[1]), |_| scale * normal(rng)),
                    b: Array1::zeros(w[1]),
                }
            })
            .collect();
        Self {
            standardizer,
            layers,
        }
    }

    /// Logits of standardised inputs, with every layer's pre-activation (for backprop).
    fn forward(&self, xs: &Array2<f64>) -> Vec<Array2<f64>> {
        let mut pre = Vec::with_capacity(self.layers.len());
        let mut a = xs.clone();
        for (i, layer) in self.layers.iter().enumerate() {
            let z = a.dot(&layer.w) + &layer.b;
            a = if i + 1 < self.layers.len() {
                z.mapv(|v| v.max(0.0))
            } else {
                z.clone()
            };
            pre.push(z);
        }
        pre
    }

    /// Logits of standardised inputs.
    pub fn logits_standardized(&self, xs: &Array2<f64>) -> Array1<f64> {
        self.forward(xs)
            .pop()
            .expect("at least one layer")
            .index_axis_move(Axis(1), 0)
    }

    /// Mean loss and its gradient for each layer's `(w, b)` on standardised inputs.
    pub fn loss_and_gradients(&self, xs: &Array2<f64>, y: &[f64]) -> (f64, Vec<LayerGradient>) {
        let n = xs.nrows() as f64;
        let pre = self.forward(xs);
        let z = pre.last().expect("layers");
        let loss = z
            .column(0)
            .iter()
            .zip(y)
            .map(|(&z, &y)| bce_with_logit(z, y))
            .sum::<f64>()
            / n;
        // d loss / d logit = (sigmoid(z) - y) / n.
        let dz = Array2::from_shape_fn((xs.nrows(), 1), |(i, _)| (sigmoid(z[[i, 0]]) - y[i]) / n);
        (loss, self.backprop_from(xs, &pre, dz))
    }

    /// Each layer's `(w, b)` gradient of `sum_i dz_i z_i`, `z` the logits of the standardised
    /// rows `xs` (`dz`: one row a row of `xs`, one column).
    pub(crate) fn backprop(&self, xs: &Array2<f64>, dz: Array2<f64>) -> Vec<LayerGradient> {
        let pre = self.forward(xs);
        self.backprop_from(xs, &pre, dz)
    }

    /// [`Mlp::backprop`] from the pre-activations `pre` of a forward pass.
    fn backprop_from(
        &self,
        xs: &Array2<f64>,
        pre: &[Array2<f64>],
        mut dz: Array2<f64>,
    ) -> Vec<LayerGradient> {
        let mut grads = vec![(Array2::zeros((0, 0)), Array1::zeros(0)); self.layers.len()];
        for l in (0..self.layers.len()).rev() {
            let input = if l == 0 {
                xs.clone()
            } else {
                pre[l - 1].mapv(|v| v.max(0.0))
            };
            grads[l] = (input.t().dot(&dz), dz.sum_axis(Axis(0)));
            if l > 0 {
                let da = dz.dot(&self.layers[l].w.t());
                dz = &da * &pre[l - 1].mapv(|v| if v > 0.0 { 1.0 } else { 0.0 });
            }
        }
        grads
    }

    fn mean_loss(&self, xs: &Array2<f64>, y: &[f64]) -> f64 {
        let z = self.logits_standardized(xs);
        z.iter()
            .zip(y)
            .map(|(&z, &y)| bce_with_logit(z, y))
            .sum::<f64>()
            / y.len().max(1) as f64
    }
}

impl Predict for Mlp {
    fn predict_feasible(&self, x: &Array2<f64>) -> Vec<f64> {
        self.logits_standardized(&self.standardizer.transform(x))
            .iter()
            .map(|&z| sigmoid(z))
            .collect()
    }
}

impl Fit for ValidMlpParams {
    type Model = Mlp;
    type History = TrainHistory;

    fn fit(
        &self,
        train: &Samples,
        valid: &Samples,
        progress: &mut dyn FnMut(usize, f64, f64),
    ) -> Result<(Mlp, TrainHistory)> {
        let p = &self.0;
        if train.is_empty() || valid.is_empty() {
            return Err(Error::setting("data", "empty training or validation set"));
        }
        let started = Instant::now();
        let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
        let standardizer = Standardizer::fit(&train.x);
        let xt = standardizer.transform(&train.x);
        let xv = standardizer.transform(&valid.x);
        let yt: Vec<f64> = train.y.iter().map(|&v| f64::from(v)).collect();
        let yv: Vec<f64> = valid.y.iter().map(|&v| f64::from(v)).collect();
        let mut net = Mlp::init(xt.ncols(), &p.hidden, standardizer, &mut rng);
        let mut velocity: Vec<(Array2<f64>, Array1<f64>)> = net
            .layers
            .iter()
            .map(|l| (Array2::zeros(l.w.raw_dim()), Array1::zeros(l.b.len())))
            .collect();
        let mut best = (f64::INFINITY, 0usize, net.clone());
        let mut history = TrainHistory {
            epochs: 0,
            best_epoch: 0,
            train_loss: Vec::new(),
            valid_loss: Vec::new(),
            seconds: 0.0,
            rows_per_second: 0.0,
        };
        let mut order: Vec<usize> = (0..xt.nrows()).collect();
        for epoch in 1..=p.max_epochs {
            for i in (1..order.len()).rev() {
                let j = rng.random_range(0..=i);
                order.swap(i, j);
            }
            let mut epoch_loss = 0.0;
            for batch in order.chunks(p.batch_size) {
                let xb = xt.select(Axis(0), batch);
                let yb: Vec<f64> = batch.iter().map(|&i| yt[i]).collect();
                let (loss, grads) = net.loss_and_gradients(&xb, &yb);
                epoch_loss += loss * batch.len() as f64;
                for ((layer, v), (gw, gb)) in net.layers.iter_mut().zip(&mut velocity).zip(grads) {
                    v.0 = &v.0 * p.momentum - &(gw * p.learning_rate);
                    v.1 = &v.1 * p.momentum - &(gb * p.learning_rate);
                    layer.w += &v.0;
                    layer.b += &v.1;
                }
            }
            let train_loss = epoch_loss / xt.nrows() as f64;
            let valid_loss = net.mean_loss(&xv, &yv);
            history.train_loss.push(train_loss);
            history.valid_loss.push(valid_loss);
            history.epochs = epoch;
            progress(epoch, train_loss, valid_loss);
            if !valid_loss.is_finite() {
                return Err(Error::setting(
                    "learning_rate",
                    format!(
                        "the validation loss diverged at epoch {epoch}; lower the learning rate"
                    ),
                ));
            }
            if valid_loss < best.0 {
                best = (valid_loss, epoch, net.clone());
            } else if epoch - best.1 >= p.patience {
                break;
            }
        }
        history.best_epoch = best.1;
        history.seconds = started.elapsed().as_secs_f64();
        history.rows_per_second = (xt.nrows() * history.epochs) as f64 / history.seconds.max(1e-9);
        Ok((best.2, history))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bce_is_stable_and_correct() {
        assert!((bce_with_logit(0.0, 1.0) - 2f64.ln()).abs() < 1e-15);
        assert!(bce_with_logit(800.0, 1.0).abs() < 1e-12);
        assert!((bce_with_logit(-800.0, 1.0) - 800.0).abs() < 1e-9);
        assert!((bce_with_logit(2.0, 0.0) - (1.0 + 2f64.exp()).ln()).abs() < 1e-12);
    }

    #[test]
    fn gradients_match_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let std = Standardizer {
            mean: vec![0.0; 3],
            std: vec![1.0; 3],
        };
        let net = Mlp::init(3, &[4, 3], std, &mut rng);
        let x = Array2::from_shape_fn((6, 3), |_| normal(&mut rng));
        let y = [1.0, 0.0, 1.0, 1.0, 0.0, 0.0];
        let (_, grads) = net.loss_and_gradients(&x, &y);
        let h = 1e-6;
        let mut checked = 0;
        for (l, grad) in grads.iter().enumerate() {
            for idx in 0..net.layers[l].w.len() {
                let (r, c) = (idx / net.layers[l].w.ncols(), idx % net.layers[l].w.ncols());
                let (mut up, mut down) = (net.clone(), net.clone());
                up.layers[l].w[[r, c]] += h;
                down.layers[l].w[[r, c]] -= h;
                let numeric = (up.mean_loss(&x, &y) - down.mean_loss(&x, &y)) / (2.0 * h);
                assert!(
                    (numeric - grads[l].0[[r, c]]).abs() < 1e-6,
                    "w{l}[{r},{c}]: {numeric} vs {}",
                    grads[l].0[[r, c]]
                );
                checked += 1;
            }
            for j in 0..net.layers[l].b.len() {
                let (mut up, mut down) = (net.clone(), net.clone());
                up.layers[l].b[j] += h;
                down.layers[l].b[j] -= h;
                let numeric = (up.mean_loss(&x, &y) - down.mean_loss(&x, &y)) / (2.0 * h);
                assert!((numeric - grad.1[j]).abs() < 1e-6, "b{l}[{j}]");
                checked += 1;
            }
        }
        assert_eq!(checked, 3 * 4 + 4 + 4 * 3 + 3 + 3 + 1);
    }
}
