//! Feature matrices and their standardisation.

use crate::sim::dataset::{Row, EXTENDED_COLUMNS};
use ndarray::{Array1, Array2, Axis};
use serde::{Deserialize, Serialize};

/// Names of the features, in column order (the paper's `[rain, fog, wind, max slope, distance]`).
pub const FEATURES: [&str; 5] = ["rain", "fog", "wind", "max_slope", "distance"];

/// The extended features: the paper's five, then the hidden attributes a real vehicle could
/// measure or read off a map (soil wetness, vegetation density, exposure, roughness, the
/// streams it crosses). Loose ground stays hidden.
pub const EXTENDED_FEATURES: [&str; 10] = [
    "rain",
    "fog",
    "wind",
    "max_slope",
    "distance",
    "wetness",
    "vegetation",
    "exposure",
    "roughness",
    "stream",
];

/// Which features a learner reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeatureSet {
    /// The paper's five ([`FEATURES`]).
    #[default]
    Paper,
    /// [`EXTENDED_FEATURES`].
    Extended,
}

impl FeatureSet {
    /// The feature names, in column order.
    pub fn names(self) -> &'static [&'static str] {
        match self {
            FeatureSet::Paper => &FEATURES,
            FeatureSet::Extended => &EXTENDED_FEATURES,
        }
    }

    /// The set whose names are `names`, if any.
    pub fn from_names(names: &[String]) -> Option<Self> {
        [FeatureSet::Paper, FeatureSet::Extended]
            .into_iter()
            .find(|s| {
                s.names()
                    .iter()
                    .copied()
                    .eq(names.iter().map(String::as_str))
            })
    }

    /// `paper` or `extended`.
    pub fn name(self) -> &'static str {
        match self {
            FeatureSet::Paper => "paper",
            FeatureSet::Extended => "extended",
        }
    }
}

/// The features of `set` of a dataset row, in the set's column order; an error when the row
/// lacks an extended column.
pub fn row_features(row: &Row, set: FeatureSet) -> crate::Result<Vec<f64>> {
    let mut v = vec![
        f64::from(row.rain),
        f64::from(row.fog),
        f64::from(row.wind),
        row.max_slope,
        row.distance,
    ];
    if set == FeatureSet::Extended {
        let extra = [
            row.wetness,
            row.vegetation,
            row.exposure,
            row.roughness,
            row.stream,
        ];
        for (name, x) in EXTENDED_COLUMNS.iter().zip(extra) {
            v.push(x.ok_or_else(|| {
                crate::Error::setting(
                    "features",
                    format!("the extended features need the dataset column '{name}'"),
                )
            })?);
        }
    }
    Ok(v)
}

/// Features `x` (one row per traversal) and labels `y` (1 = feasible).
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    /// Features, one row per sample.
    pub x: Array2<f64>,
    /// Labels (1: feasible).
    pub y: Vec<u8>,
}

impl Samples {
    /// The rows at `indices` of a dataset, with the features of `set`; an error when a row
    /// lacks one (a dataset without the extended columns).
    pub fn from_rows(rows: &[Row], indices: &[usize], set: FeatureSet) -> crate::Result<Self> {
        let mut x = Array2::zeros((indices.len(), set.names().len()));
        let mut y = Vec::with_capacity(indices.len());
        for (k, &i) in indices.iter().enumerate() {
            for (j, v) in row_features(&rows[i], set)?.iter().enumerate() {
                x[[k, j]] = *v;
            }
            y.push(rows[i].label);
        }
        Ok(Self { x, y })
    }
    /// Samples.
    pub fn len(&self) -> usize {
        self.y.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }
}

/// Per-feature mean and standard deviation of a training set, applied to every input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardizer {
    /// Per-feature mean of the training set.
    pub mean: Vec<f64>,
    /// Per-feature standard deviation (1 where it is 0).
    pub std: Vec<f64>,
}

impl Standardizer {
    /// Fits on `x`; a constant feature gets standard deviation 1.
    pub fn fit(x: &Array2<f64>) -> Self {
        let mean = x.mean_axis(Axis(0)).expect("non-empty training set");
        let std = x.std_axis(Axis(0), 0.0);
        Self {
            mean: mean.to_vec(),
            std: std
                .iter()
                .map(|&s| if s > 1e-12 { s } else { 1.0 })
                .collect(),
        }
    }
    /// `(x - mean) / std`, column by column.
    pub fn transform(&self, x: &Array2<f64>) -> Array2<f64> {
        let mean = Array1::from(self.mean.clone());
        let std = Array1::from(self.std.clone());
        (x - &mean) / &std
    }
}
