//! The SPO+ loss of Elmachtoub and Grigas ("Smart 'Predict, then Optimize'", Management
//! Science 68(1), 2022), on the budget decision ([`super::decision`]).
//!
//! For true costs `c`, their decision `w*(c)` and predicted costs `c_hat`,
//!
//! ```text
//! l(c_hat, c) = max_w { (c - 2 c_hat) . w } + 2 c_hat . w*(c) - c . w*(c)
//!             = -min_w { (2 c_hat - c) . w } + (2 c_hat - c) . w*(c),
//! ```
//!
//! a convex upper bound on the regret `c . w*(c_hat) - c . w*(c)`, with subgradient
//! `2 (w*(c) - w*(2 c_hat - c))`.
//!
//! **Negative costs.** `2 c_hat - c` is negative on an edge whose cost is over-predicted
//! by less than half (with observed costs in `{0, 1}`: an intervention the model gave less
//! than 0.5). Walks may revisit edges, so over a negative edge the inner minimum would drive
//! back and forth until the budget is spent, which the exact engines do not model. The inner
//! problem is solved on the costs clipped at zero, `q+ = max(2 c_hat - c, 0)`:
//!
//! ```text
//! l+(c_hat, c) = -min_w { q+ . w } + (2 c_hat - c) . w*(c),
//! ```
//!
//! and the subgradient returned is that of `l+` exactly: `2 w*(c) - 2 [q > 0] * w*(q+)`
//! (componentwise; an edge clipped at zero does not move the inner minimum locally). `l+`
//! equals `l` where no cost is clipped; with clipping it is no longer convex and can be
//! negative, which the tests and the experiment's table show as measured.

use super::decision::{dot, Decision, DecisionProblem};
use crate::error::Result;

/// A loss value and its (sub)gradient with respect to the predicted costs.
#[derive(Debug, Clone, PartialEq)]
pub struct LossGradient {
    /// The loss.
    pub loss: f64,
    /// Its (sub)gradient with respect to each edge's predicted cost.
    pub gradient: Vec<f64>,
    /// Decisions solved to compute it.
    pub solves: usize,
}

/// SPO+ (with the inner costs clipped at zero, see the module documentation) of the
/// prediction `c_hat` against the true costs `c`, whose decision `truth` is `w*(c)`.
pub fn spo_plus(
    problem: &DecisionProblem,
    c_hat: &[f64],
    c: &[f64],
    truth: &Decision,
) -> Result<LossGradient> {
    let q: Vec<f64> = c_hat.iter().zip(c).map(|(h, t)| 2.0 * h - t).collect();
    let clipped: Vec<f64> = q.iter().map(|v| v.max(0.0)).collect();
    let inner = problem.solve(&clipped)?;
    let loss = -inner.objective + dot(&q, &truth.uses);
    let gradient = truth
        .uses
        .iter()
        .zip(&inner.uses)
        .zip(&q)
        .map(|((t, w), q)| 2.0 * t - if *q > 0.0 { 2.0 * w } else { 0.0 })
        .collect();
    Ok(LossGradient {
        loss,
        gradient,
        solves: 1,
    })
}
