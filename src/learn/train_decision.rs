//! The decision-focused training pipeline: the BCE twin (logistic regression or the network)
//! fitted on the dataset as [`super::train::train`] fits it (same split, same seed), then its
//! parameters trained by SPO+
//! or PFYL through the budget decision on a [`DecisionSet`] ([`super::decision_fit`]), and
//! the result scored on the dataset's splits like every learner.

use super::data::FeatureSet;
use super::decision_data::DecisionSet;
use super::decision_fit::{fit_decision, DecisionFitParams};
use super::model_file::{Model, ModelFile};
use super::train::{split_samples, split_scores, train, LearnerKind, LearnerParams, Metrics};
use crate::error::{Error, Result};
use crate::sim::dataset::Row;

/// The model of `kind` (logistic or MLP) trained for the decision: its BCE twin from `rows`
/// (features `set`, split `seed`, `params`), then `fit` on `decisions`.
#[allow(clippy::too_many_arguments)]
pub fn train_decision_focused(
    rows: &[Row],
    kind: LearnerKind,
    set: FeatureSet,
    seed: u64,
    params: &LearnerParams,
    decisions: &DecisionSet,
    fit: &DecisionFitParams,
    progress: &mut dyn FnMut(usize, f64, f64),
) -> Result<(ModelFile, Metrics)> {
    let (twin, twin_metrics) = train(rows, kind, set, seed, params, &mut |_, _, _| {})?;
    let (model, history) = match &twin.model {
        Model::Logistic(start) => {
            let (m, h) = fit_decision(start, decisions, set, fit, progress)?;
            (Model::Logistic(m), h)
        }
        Model::Mlp(start) => {
            let (m, h) = fit_decision(start, decisions, set, fit, progress)?;
            (Model::Mlp(m), h)
        }
        _ => {
            return Err(Error::setting(
                "model",
                "decision-focused training takes logistic regression or the network (mlp)",
            ))
        }
    };
    let [train_s, valid_s, test_s] = split_samples(rows, set, seed)?;
    let [train_scores, validation, test] = split_scores(&model, [&train_s, &valid_s, &test_s]);
    let mut record = twin.training.clone();
    record["decision"] = serde_json::to_value(&history)
        .map_err(|e| Error::Internal(format!("a training history serialises: {e}")))?;
    let metrics = Metrics {
        train: train_scores,
        validation,
        test,
        train_seconds: twin_metrics.train_seconds + history.seconds,
        decision: Some(history),
        ..twin_metrics
    };
    Ok((ModelFile::with_features(model, set, record), metrics))
}
