//! Scores of probabilistic binary predictions: accuracy, log loss, Brier score, ROC AUC and a
//! reliability (calibration) table. Labels are 1 for "feasible"; `p` is the predicted
//! probability of label 1.

use serde::{Deserialize, Serialize};

/// One reliability bin: predictions in `[lower, upper)` (the last bin includes 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReliabilityBin {
    /// Lower end of the bin.
    pub lower: f64,
    /// Upper end of the bin.
    pub upper: f64,
    /// Predictions in the bin.
    pub count: usize,
    /// Their mean.
    pub mean_predicted: f64,
    /// The share of them labelled feasible.
    pub observed_rate: f64,
}

/// All scores of a prediction set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    /// Rows scored.
    pub rows: usize,
    /// Fraction of rows with label 1.
    pub positive_rate: f64,
    /// Accuracy of always predicting the more common label.
    pub majority_rate: f64,
    /// Accuracy of thresholding `p` at 0.5.
    pub accuracy: f64,
    /// Mean binary cross-entropy.
    pub log_loss: f64,
    /// Mean squared error of the probability (Brier score).
    pub brier: f64,
    /// Area under the ROC curve.
    pub auc: f64,
    /// Reliability (calibration) bins.
    pub reliability: Vec<ReliabilityBin>,
}

/// Probabilities are clipped to `[EPS, 1 - EPS]` in the log loss.
const EPS: f64 = 1e-12;

/// Scores `p` against `labels` (each 0 or 1) with `bins` reliability bins.
pub fn score(p: &[f64], labels: &[u8], bins: usize) -> Scores {
    assert_eq!(p.len(), labels.len(), "one prediction per label");
    let n = p.len().max(1) as f64;
    let positives = labels.iter().filter(|&&y| y == 1).count() as f64;
    let positive_rate = positives / n;
    let mut correct = 0usize;
    let (mut log_loss, mut brier) = (0.0, 0.0);
    for (&q, &y) in p.iter().zip(labels) {
        let y = f64::from(y);
        if (q >= 0.5) == (y == 1.0) {
            correct += 1;
        }
        let c = q.clamp(EPS, 1.0 - EPS);
        log_loss -= y * c.ln() + (1.0 - y) * (1.0 - c).ln();
        brier += (q - y).powi(2);
    }
    Scores {
        rows: p.len(),
        positive_rate,
        majority_rate: positive_rate.max(1.0 - positive_rate),
        accuracy: correct as f64 / n,
        log_loss: log_loss / n,
        brier: brier / n,
        auc: roc_auc(p, labels),
        reliability: reliability(p, labels, bins),
    }
}

/// ROC AUC: the probability that a random positive is ranked above a random negative (ties
/// count one half), by the rank-sum (Mann-Whitney) formula in `O(n log n)`. 0.5 when one class
/// is missing.
pub fn roc_auc(p: &[f64], labels: &[u8]) -> f64 {
    let mut idx: Vec<usize> = (0..p.len()).collect();
    idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let (mut rank_sum, mut i) = (0.0, 0usize);
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && p[idx[j + 1]] == p[idx[i]] {
            j += 1;
        }
        // Ranks i+1 ..= j+1 share their mean.
        let mean_rank = (i + j + 2) as f64 / 2.0;
        for &k in &idx[i..=j] {
            if labels[k] == 1 {
                rank_sum += mean_rank;
            }
        }
        i = j + 1;
    }
    let pos = labels.iter().filter(|&&y| y == 1).count() as f64;
    let neg = labels.len() as f64 - pos;
    if pos == 0.0 || neg == 0.0 {
        return 0.5;
    }
    (rank_sum - pos * (pos + 1.0) / 2.0) / (pos * neg)
}

/// Equal-width reliability bins over `[0, 1]`.
pub fn reliability(p: &[f64], labels: &[u8], bins: usize) -> Vec<ReliabilityBin> {
    let bins = bins.max(1);
    let mut count = vec![0usize; bins];
    let mut sum_p = vec![0.0; bins];
    let mut sum_y = vec![0.0; bins];
    for (&q, &y) in p.iter().zip(labels) {
        let b = ((q * bins as f64) as usize).min(bins - 1);
        count[b] += 1;
        sum_p[b] += q;
        sum_y[b] += f64::from(y);
    }
    (0..bins)
        .map(|b| ReliabilityBin {
            lower: b as f64 / bins as f64,
            upper: (b + 1) as f64 / bins as f64,
            count: count[b],
            mean_predicted: if count[b] > 0 {
                sum_p[b] / count[b] as f64
            } else {
                0.0
            },
            observed_rate: if count[b] > 0 {
                sum_y[b] / count[b] as f64
            } else {
                0.0
            },
        })
        .collect()
}

/// Scores `model`, which reads the features `set`, on every row of a dataset (10 reliability
/// bins).
pub fn evaluate(
    model: &dyn crate::learn::Predict,
    set: crate::learn::data::FeatureSet,
    rows: &[crate::sim::dataset::Row],
) -> crate::Result<Scores> {
    let all: Vec<usize> = (0..rows.len()).collect();
    let samples = crate::learn::Samples::from_rows(rows, &all, set)?;
    Ok(score(&model.predict_feasible(&samples.x), &samples.y, 10))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        let p = [0.9, 0.8, 0.3, 0.2];
        let y = [1, 0, 1, 0];
        let s = score(&p, &y, 2);
        assert_eq!(s.accuracy, 0.5);
        // Pairs (pos, neg): (0.9,0.8) (0.9,0.2) (0.3,0.8) (0.3,0.2): 3 of 4 ordered.
        assert!((s.auc - 0.75).abs() < 1e-12);
        let ll = -((0.9f64).ln() + (0.2f64).ln() + (0.3f64).ln() + (0.8f64).ln()) / 4.0;
        assert!((s.log_loss - ll).abs() < 1e-12);
        assert!((s.brier - (0.01 + 0.64 + 0.49 + 0.04) / 4.0).abs() < 1e-12);
        assert_eq!(s.majority_rate, 0.5);
        assert_eq!(s.reliability[0].count, 2);
        assert_eq!(s.reliability[1].observed_rate, 0.5);
    }

    #[test]
    fn auc_ties_count_half() {
        assert_eq!(roc_auc(&[0.5, 0.5], &[1, 0]), 0.5);
        assert_eq!(roc_auc(&[0.1, 0.9], &[0, 1]), 1.0);
        assert_eq!(roc_auc(&[0.1, 0.9], &[1, 1]), 0.5);
    }
}
