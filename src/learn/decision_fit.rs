//! Decision-focused training of logistic regression and the network: their parameters moved by
//! SPO+ or PFYL ([`super::spo_plus`], [`super::pfyl`]) through the exact budget decision
//! ([`super::decision`]) on the instances of a [`DecisionSet`].
//!
//! A model ([`DecisionModel`]) predicts `p(feasible) = sigmoid(z(x; theta))` on standardised
//! features (`z = theta . [x; 1]` for logistic regression, the network's logit for the MLP);
//! the predicted cost of an edge is `c_hat = 1 - p` (the expected interventions, as the
//! planner uses it), so `d c_hat / d theta = -p (1 - p) d z / d theta`, the last factor by
//! backpropagation ([`DecisionModel::logit_gradient`]). Training starts from the model fitted
//! by binary cross-entropy (its standardisation kept), takes mini-batch SGD steps with
//! momentum, and keeps the weights of least observed interventions on a validation share of
//! the instances (observed costs: what a user has; an unbiased estimate of the expected ones,
//! since an instance's outcomes do not enter its prediction), the starting weights included, so that the
//! validation figure never ends above the BCE model's. The instances of a batch are solved in
//! parallel and summed in order: the same seed gives the same model.

use super::data::FeatureSet;
use super::decision::{dot, problems_of, Decision, DecisionProblem};
use super::decision_data::DecisionSet;
use super::decision_model::DecisionModel;
use super::pfyl::{pfyl, Perturbation};
use super::spo_plus::{spo_plus, LossGradient};
use crate::error::{Error, Result};
use ndarray::Array2;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The decision-focused loss.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DecisionLoss {
    /// SPO+ (Elmachtoub and Grigas).
    SpoPlus,
    /// The perturbed Fenchel-Young loss (Berthet et al.).
    Pfyl,
}

impl DecisionLoss {
    /// `spo+` or `pfyl`.
    pub fn name(self) -> &'static str {
        match self {
            DecisionLoss::SpoPlus => "spo+",
            DecisionLoss::Pfyl => "pfyl",
        }
    }
}

/// Unchecked parameters. Defaults: budget 0.3, at most 30 epochs, batches of 16 instances,
/// learning rate 3e-4 (chosen on the validation share of the new-map training maps: 1e-3 and
/// above left the validation figure worse after one epoch), momentum 0.9, patience 5 epochs, a quarter of the instances for
/// validation, PFYL's defaults ([`Perturbation`]), seed 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DecisionFitParams {
    /// The loss.
    pub loss: DecisionLoss,
    /// The decision's distance budget (lex eps).
    pub budget: f64,
    /// Most epochs.
    pub epochs: usize,
    /// Instances a step.
    pub batch: usize,
    /// SGD's step size.
    pub learning_rate: f64,
    /// SGD's momentum.
    pub momentum: f64,
    /// Epochs without a better validation regret before stopping.
    pub patience: usize,
    /// Share of the instances held out for validation.
    pub validation: f64,
    /// PFYL's samples and noise.
    pub perturbation: Perturbation,
    /// Weight of the binary cross-entropy of every edge's observed outcome (its observed cost
    /// as the label of a take-over) added to the decision loss, per instance: it anchors the
    /// scale of the predicted costs, which SPO+ on clipped costs would otherwise shrink
    /// towards zero (see [`super::spo_plus`]). 0: the decision loss alone.
    pub bce_weight: f64,
    /// Seed of the split, the batches and PFYL's noise.
    pub seed: u64,
}

impl Default for DecisionFitParams {
    fn default() -> Self {
        Self {
            loss: DecisionLoss::SpoPlus,
            budget: 0.3,
            epochs: 30,
            batch: 16,
            learning_rate: 3e-4,
            momentum: 0.9,
            patience: 5,
            validation: 0.25,
            perturbation: Perturbation::default(),
            bce_weight: 0.0,
            seed: 1,
        }
    }
}

impl DecisionFitParams {
    /// An error naming the first parameter out of range.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &str, why: &str| Err(Error::setting(name, why.to_string()));
        if !(0.0..=10.0).contains(&self.budget) {
            return bad("budget", "must be in [0, 10]");
        }
        if !(1..=10_000).contains(&self.epochs) {
            return bad("decision_epochs", "must be 1 to 10000");
        }
        if self.batch == 0 {
            return bad("batch", "must be at least 1");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return bad("decision_learning_rate", "must be finite and > 0");
        }
        if !(0.0..1.0).contains(&self.momentum) {
            return bad("momentum", "must be in [0, 1)");
        }
        if !(self.bce_weight.is_finite() && self.bce_weight >= 0.0) {
            return bad("bce_weight", "must be finite and >= 0");
        }
        if !(self.validation > 0.0 && self.validation < 1.0) {
            return bad("validation", "must be in (0, 1)");
        }
        self.perturbation.check()
    }
}

/// How decision-focused training went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecisionHistory {
    /// The parameters.
    pub params: DecisionFitParams,
    /// Mean training loss of each epoch.
    pub train_loss: Vec<f64>,
    /// Mean observed interventions of the validation instances' decisions before training
    /// (index 0) and after each epoch (the regret's argmin: the hindsight optimum it is measured
    /// from does not depend on the model).
    pub valid_interventions: Vec<f64>,
    /// The epoch whose weights were kept (0: the starting model's).
    pub best_epoch: usize,
    /// Instances for training and for validation.
    pub instances: [usize; 2],
    /// Decisions solved.
    pub solves: usize,
    /// Wall-clock seconds (not in the model file: the same seed gives the same file).
    #[serde(skip)]
    pub seconds: f64,
}

/// One instance ready for training: its problem, standardised features, observed costs and
/// their decision.
struct Prepared {
    problem: DecisionProblem,
    xs: Array2<f64>,
    costs: Vec<f64>,
    truth: Decision,
}

/// `start` trained by `params.loss` on `data`'s instances with the features `set`.
pub fn fit_decision<M: DecisionModel>(
    start: &M,
    data: &DecisionSet,
    set: FeatureSet,
    params: &DecisionFitParams,
    progress: &mut dyn FnMut(usize, f64, f64),
) -> Result<(M, DecisionHistory)> {
    params.check()?;
    let started = Instant::now();
    let prepared = prepare(start, data, set, params.budget)?;
    let mut order: Vec<usize> = (0..prepared.len()).collect();
    order.shuffle(&mut ChaCha8Rng::seed_from_u64(params.seed));
    let n_valid = ((prepared.len() as f64 * params.validation).round() as usize).max(1);
    if n_valid >= prepared.len() {
        return Err(Error::setting(
            "data",
            format!(
                "{} decision instances: training needs some besides the validation share",
                prepared.len()
            ),
        ));
    }
    let (valid, train) = order.split_at(n_valid);
    let mut theta = start.theta();
    let mut velocity = vec![0.0; theta.len()];
    let mut solves = prepared.len();
    let (start_cost, s) = validation_cost(start, &prepared, valid, &theta)?;
    solves += s;
    let mut history = DecisionHistory {
        params: *params,
        train_loss: Vec::new(),
        valid_interventions: vec![start_cost],
        best_epoch: 0,
        instances: [train.len(), valid.len()],
        solves: 0,
        seconds: 0.0,
    };
    let mut best = theta.clone();
    for epoch in 1..=params.epochs {
        let mut batches = train.to_vec();
        batches.shuffle(&mut ChaCha8Rng::seed_from_u64(
            params.seed ^ (epoch as u64) << 32,
        ));
        let mut total = 0.0;
        for batch in batches.chunks(params.batch) {
            let (loss, grad, s) = batch_gradient(start, &prepared, batch, &theta, params, epoch)?;
            solves += s;
            total += loss;
            for ((t, v), g) in theta.iter_mut().zip(&mut velocity).zip(&grad) {
                *v = params.momentum * *v - params.learning_rate * g / batch.len() as f64;
                *t += *v;
            }
        }
        let (r, s) = validation_cost(start, &prepared, valid, &theta)?;
        solves += s;
        history.train_loss.push(total / train.len() as f64);
        history.valid_interventions.push(r);
        progress(epoch, total / train.len() as f64, r);
        let least = history.valid_interventions[history.best_epoch];
        if r < least {
            history.best_epoch = epoch;
            best = theta.clone();
        } else if epoch - history.best_epoch >= params.patience {
            break;
        }
    }
    history.solves = solves;
    history.seconds = started.elapsed().as_secs_f64();
    Ok((start.with_theta(&best), history))
}

fn prepare<M: DecisionModel>(
    start: &M,
    data: &DecisionSet,
    set: FeatureSet,
    budget: f64,
) -> Result<Vec<Prepared>> {
    let problems = problems_of(data, budget)?;
    problems
        .into_par_iter()
        .enumerate()
        .map(|(i, problem)| {
            let inst = &data.instances[i];
            let xs = start.standardizer().transform(&data.features(i, set)?);
            if xs.ncols() != start.inputs() {
                return Err(Error::setting(
                    "features",
                    format!(
                        "the model reads {} features, the set {:?} has {}",
                        start.inputs(),
                        set,
                        xs.ncols()
                    ),
                ));
            }
            let truth = problem.solve(&inst.observed)?;
            Ok(Prepared {
                problem,
                xs,
                costs: inst.observed.clone(),
                truth,
            })
        })
        .collect()
}

/// The binary cross-entropy of probability `p` against the (possibly fractional) label `y`.
fn bce(p: f64, y: f64) -> f64 {
    let p = p.clamp(1e-12, 1.0 - 1e-12);
    -(y * p.ln() + (1.0 - y) * (1.0 - p).ln())
}

/// `p(feasible)` of each edge under `theta`.
fn probabilities<M: DecisionModel>(model: &M, xs: &Array2<f64>, theta: &[f64]) -> Vec<f64> {
    model
        .logits(xs, theta)
        .into_iter()
        .map(|z| 1.0 / (1.0 + (-z).exp()))
        .collect()
}

/// The batch's summed loss, summed gradient with respect to `theta`, and solves.
fn batch_gradient<M: DecisionModel>(
    model: &M,
    prepared: &[Prepared],
    batch: &[usize],
    theta: &[f64],
    params: &DecisionFitParams,
    epoch: usize,
) -> Result<(f64, Vec<f64>, usize)> {
    let parts: Vec<Result<(f64, Vec<f64>, usize)>> = batch
        .par_iter()
        .map(|&i| {
            let inst = &prepared[i];
            let p = probabilities(model, &inst.xs, theta);
            let c_hat: Vec<f64> = p.iter().map(|p| 1.0 - p).collect();
            let LossGradient {
                loss,
                gradient,
                solves,
            } = match params.loss {
                DecisionLoss::SpoPlus => spo_plus(&inst.problem, &c_hat, &inst.costs, &inst.truth)?,
                DecisionLoss::Pfyl => {
                    let seed = params.seed ^ ((epoch as u64) << 40) ^ (i as u64);
                    let mut rng = ChaCha8Rng::seed_from_u64(seed);
                    pfyl(
                        &inst.problem,
                        &c_hat,
                        &inst.truth,
                        params.perturbation,
                        &mut rng,
                    )?
                }
            };
            let mut loss = loss;
            let w = params.bce_weight;
            let mut chain = vec![0.0; gradient.len()];
            for (e, g) in gradient.iter().enumerate() {
                // d c_hat / d z = -p (1 - p); the BCE's d / d z = p - (1 - c).
                chain[e] = -g * p[e] * (1.0 - p[e]);
                if w > 0.0 {
                    let feasible = 1.0 - inst.costs[e];
                    loss += w * bce(p[e], feasible);
                    chain[e] += w * (p[e] - feasible);
                }
            }
            let grad = model.logit_gradient(&inst.xs, theta, &chain);
            Ok((loss, grad, solves))
        })
        .collect();
    let mut total = (0.0, vec![0.0; theta.len()], 0);
    for part in parts {
        let (l, g, s) = part?;
        total.0 += l;
        for (t, v) in total.1.iter_mut().zip(&g) {
            *t += v;
        }
        total.2 += s;
    }
    Ok(total)
}

/// Mean observed cost (interventions) of the decisions of `instances` under `theta`, and the
/// solves it took.
fn validation_cost<M: DecisionModel>(
    model: &M,
    prepared: &[Prepared],
    instances: &[usize],
    theta: &[f64],
) -> Result<(f64, usize)> {
    let parts: Vec<Result<f64>> = instances
        .par_iter()
        .map(|&i| {
            let inst = &prepared[i];
            let c_hat: Vec<f64> = probabilities(model, &inst.xs, theta)
                .iter()
                .map(|p| 1.0 - p)
                .collect();
            let chosen = inst.problem.solve(&c_hat)?;
            Ok(dot(&inst.costs, &chosen.uses))
        })
        .collect();
    let mut total = 0.0;
    for part in parts {
        total += part?;
    }
    Ok((total / instances.len().max(1) as f64, instances.len()))
}
