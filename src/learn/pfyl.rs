//! The perturbed Fenchel-Young loss (PFYL) of Berthet et al. ("Learning with differentiable
//! perturbed optimizers", NeurIPS 2020), on the budget decision ([`super::decision`]).
//!
//! The predicted costs are perturbed multiplicatively, `c_m = c_hat * eta_m` with
//! `eta_m = exp(sigma z_m - sigma^2 / 2)`, `z_m` standard normal per edge (mean-one
//! log-normal noise), so that every perturbed cost stays non-negative, as the exact engines
//! need (PyEPO perturbs multiplicatively for the same reason). With `M` samples,
//!
//! ```text
//! l(c_hat, w*(c)) = c_hat . w*(c) - (1/M) sum_m min_w { c_m . w }
//! grad            = w*(c) - (1/M) sum_m eta_m * w*(c_m)       (componentwise product)
//! ```
//!
//! `l` is the Fenchel-Young gap of the perturbed minimum (up to its regulariser, which does
//! not depend on `c_hat`), and `grad` its exact gradient for the drawn samples: descending it
//! lowers the predicted cost of the edges the true decision uses and raises that of the edges
//! the perturbed decisions use instead.

use super::decision::{dot, Decision, DecisionProblem};
use super::mlp::normal;
use super::spo_plus::LossGradient;
use crate::error::{Error, Result};
use rand_chacha::ChaCha8Rng;

/// PFYL's parameters: samples a loss and the noise's scale. Defaults: 8 samples, `sigma` 0.5.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Perturbation {
    /// Perturbed decisions a loss, `M`.
    pub samples: usize,
    /// The log-normal noise's scale.
    pub sigma: f64,
}

impl Default for Perturbation {
    fn default() -> Self {
        Self {
            samples: 8,
            sigma: 0.5,
        }
    }
}

impl Perturbation {
    /// An error naming the parameter out of range (1 to 1,000 samples, `sigma` in (0, 5]).
    pub fn check(&self) -> Result<()> {
        if !(1..=1000).contains(&self.samples) {
            return Err(Error::setting(
                "pfyl_samples",
                format!("{} is not 1 to 1000 perturbed samples", self.samples),
            ));
        }
        if !(self.sigma > 0.0 && self.sigma <= 5.0) {
            return Err(Error::setting(
                "pfyl_sigma",
                format!("{} is not a noise scale in (0, 5]", self.sigma),
            ));
        }
        Ok(())
    }
}

/// PFYL of `c_hat` against the true decision `truth`, with the noise drawn from `rng`.
pub fn pfyl(
    problem: &DecisionProblem,
    c_hat: &[f64],
    truth: &Decision,
    perturbation: Perturbation,
    rng: &mut ChaCha8Rng,
) -> Result<LossGradient> {
    let (m, sigma) = (perturbation.samples, perturbation.sigma);
    let mut loss = dot(c_hat, &truth.uses);
    let mut gradient = truth.uses.clone();
    for _ in 0..m {
        let eta: Vec<f64> = c_hat
            .iter()
            .map(|_| (sigma * normal(rng) - sigma * sigma / 2.0).exp())
            .collect();
        let perturbed: Vec<f64> = c_hat.iter().zip(&eta).map(|(c, e)| c * e).collect();
        let w = problem.solve(&perturbed)?;
        loss -= w.objective / m as f64;
        for ((g, e), u) in gradient.iter_mut().zip(&eta).zip(&w.uses) {
            *g -= e * u / m as f64;
        }
    }
    Ok(LossGradient {
        loss,
        gradient,
        solves: m,
    })
}
