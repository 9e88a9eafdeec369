//! The training pipeline: split a dataset by mission, fit a learner, score it.

use super::data::{FeatureSet, Samples};
use super::forest::ForestParams;
use super::logistic::LogisticParams;
use super::metrics::{score, Scores};
use super::mlp::MlpParams;
use super::model_file::{Model, ModelFile};
use super::{Fit, Predict};
use crate::error::Result;
use crate::sim::dataset::{split_by_mission, Row};
use serde::Serialize;

/// Which learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LearnerKind {
    /// The paper's network.
    Mlp,
    /// Logistic regression.
    Logistic,
    /// A random forest.
    Forest,
}

/// Share of missions for training and validation; the rest is the test split.
pub const SPLIT: [f64; 2] = [0.7, 0.15];

/// Scores on the splits and the cost of training.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Which learner.
    pub learner: LearnerKind,
    /// The features it reads.
    pub features: FeatureSet,
    /// Scores on the training split.
    pub train: Scores,
    /// Scores on the validation split.
    pub validation: Scores,
    /// Scores on the test split.
    pub test: Scores,
    /// Wall-clock seconds of training.
    pub train_seconds: f64,
    /// Training rows per second (MLP).
    pub rows_per_second: Option<f64>,
    /// Epochs run (MLP).
    pub epochs: Option<usize>,
    /// The epoch kept (MLP).
    pub best_epoch: Option<usize>,
    /// Decision-focused training after the BCE fit ([`super::train_decision`]), if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decision: Option<super::decision_fit::DecisionHistory>,
}

/// The hyper-parameters of every learner; [`train`] uses those of the kind it trains.
#[derive(Debug, Clone, Default)]
pub struct LearnerParams {
    /// The network's.
    pub mlp: MlpParams,
    /// Logistic regression's.
    pub logistic: LogisticParams,
    /// The forest's.
    pub forest: ForestParams,
}

/// Reliability bins in the metrics.
const BINS: usize = 10;

/// Trains a learner on the features `set` of `rows`, split by mission with `seed`. The
/// network's and the forest's seeds are replaced by `seed`.
pub fn train(
    rows: &[Row],
    kind: LearnerKind,
    set: FeatureSet,
    seed: u64,
    params: &LearnerParams,
    progress: &mut dyn FnMut(usize, f64, f64),
) -> Result<(ModelFile, Metrics)> {
    let (mlp, logistic, forest) = (&params.mlp, &params.logistic, &params.forest);
    let [tr, va, te] = split_by_mission(rows, SPLIT, seed);
    if tr.is_empty() || va.is_empty() || te.is_empty() {
        let missions: std::collections::BTreeSet<u32> = rows.iter().map(|r| r.mission).collect();
        return Err(crate::Error::setting(
            "data",
            format!(
                "{} rows in {} missions: training needs rows in each of the training, validation and test splits (split by mission; simulate more missions)",
                rows.len(),
                missions.len()
            ),
        ));
    }
    let (train, valid, test) = (
        Samples::from_rows(rows, &tr, set)?,
        Samples::from_rows(rows, &va, set)?,
        Samples::from_rows(rows, &te, set)?,
    );
    let (model, seconds, rows_per_second, epochs, best_epoch, record) = match kind {
        LearnerKind::Mlp => {
            let params = MlpParams {
                seed,
                ..mlp.clone()
            };
            let (m, h) = params.check()?.fit(&train, &valid, progress)?;
            // No timings here: the same seed must give the same file, byte for byte.
            let record = serde_json::json!({
                "params": params,
                "epochs": h.epochs,
                "best_epoch": h.best_epoch,
                "train_loss": h.train_loss,
                "valid_loss": h.valid_loss,
            });
            (
                Model::Mlp(m),
                h.seconds,
                Some(h.rows_per_second),
                Some(h.epochs),
                Some(h.best_epoch),
                record,
            )
        }
        LearnerKind::Logistic => {
            let (m, h) = logistic.check()?.fit(&train, &valid, progress)?;
            let record = serde_json::json!({ "params": logistic });
            (Model::Logistic(m), h.seconds, None, None, None, record)
        }
        LearnerKind::Forest => {
            let params = ForestParams {
                seed,
                ..forest.clone()
            };
            let (m, h) = params.check()?.fit(&train, &valid, progress)?;
            let record = serde_json::json!({ "params": params, "nodes": h.nodes });
            (Model::Forest(m), h.seconds, None, None, None, record)
        }
    };
    let [train_scores, valid_scores, test_scores] = split_scores(&model, [&train, &valid, &test]);
    let metrics = Metrics {
        learner: kind,
        features: set,
        train: train_scores,
        validation: valid_scores,
        test: test_scores,
        train_seconds: seconds,
        rows_per_second,
        epochs,
        best_epoch,
        decision: None,
    };
    let mut record = record;
    record["split_seed"] = serde_json::json!(seed);
    record["rows"] =
        serde_json::json!({ "train": train.len(), "validation": valid.len(), "test": test.len() });
    Ok((ModelFile::with_features(model, set, record), metrics))
}

/// `model`'s scores on the training, validation and test samples.
pub(crate) fn split_scores(model: &dyn Predict, splits: [&Samples; 3]) -> [Scores; 3] {
    splits.map(|s| score(&model.predict_feasible(&s.x), &s.y, BINS))
}

/// The samples of `rows`'s training, validation and test splits (by mission, with `seed`).
pub(crate) fn split_samples(rows: &[Row], set: FeatureSet, seed: u64) -> Result<[Samples; 3]> {
    let [tr, va, te] = split_by_mission(rows, SPLIT, seed);
    Ok([
        Samples::from_rows(rows, &tr, set)?,
        Samples::from_rows(rows, &va, set)?,
        Samples::from_rows(rows, &te, set)?,
    ])
}
