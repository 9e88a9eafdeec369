//! ONNX models of outside learners (scikit-learn through skl2onnx, PyTorch, XGBoost, ...), run
//! with tract, a pure-Rust inference engine.
//!
//! Input: one float tensor `[N, F]`, the features in the documented order: `F = 5` for the
//! paper's [`super::data::FEATURES`], `F = 10` for [`super::data::EXTENDED_FEATURES`]. Output:
//! the first floating-point output, read as [`OnnxOutput`] says: a probability or logit of
//! "feasible" (`[N]` or `[N, 1]`), or class probabilities `[N, 2]` as scikit-learn's export
//! writes them (the column of class 1 = feasible). On load the input's width picks the feature
//! set, and a probe run checks the output's shape and range.

use super::data::FeatureSet;
use super::Predict;
use crate::error::{Error, Location, Result};
use ndarray::Array2;
use std::path::Path;
use tract_onnx::prelude::*;

/// How an ONNX model's output reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OnnxOutput {
    /// `[N, 2]`: class probabilities (column 1 = feasible); `[N]` or `[N, 1]`: a probability.
    #[default]
    Auto,
    /// `[N]` or `[N, 1]`: the probability of feasible.
    Probability,
    /// `[N]` or `[N, 1]`: the logit of feasible.
    Logit,
    /// `[N, 2]`: class probabilities, column 1 = feasible.
    Classes,
}

/// A loaded, checked ONNX model.
pub struct OnnxModel {
    plan: Arc<TypedSimplePlan>,
    features: FeatureSet,
    output: usize,
    reading: OnnxOutput,
}

impl std::fmt::Debug for OnnxModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxModel")
            .field("features", &self.features)
            .field("output", &self.output)
            .field("reading", &self.reading)
            .finish()
    }
}

impl OnnxModel {
    /// Loads `path`, fixes its input to `[N, F]` (trying the paper's and the extended width),
    /// and checks the output on a probe batch.
    pub fn load(path: &Path, reading: OnnxOutput) -> Result<Self> {
        let bad = |m: String| Error::parse(Location::new(Some(path.to_path_buf()), None), m);
        let mut tried = Vec::new();
        for features in [FeatureSet::Paper, FeatureSet::Extended] {
            match Self::plan_for(path, features.names().len()) {
                Ok(plan) => {
                    let (output, reading) = Self::pick_output(&plan, reading).map_err(bad)?;
                    let model = OnnxModel {
                        plan,
                        features,
                        output,
                        reading,
                    };
                    model.check_probe().map_err(bad)?;
                    return Ok(model);
                }
                Err(e) => tried.push(format!("{} features: {e}", features.names().len())),
            }
        }
        Err(bad(format!(
            "not an ONNX model with one float input [N, 5] or [N, 10] ({})",
            tried.join("; ")
        )))
    }

    fn plan_for(path: &Path, width: usize) -> TractResult<Arc<TypedSimplePlan>> {
        let model = tract_onnx::onnx().model_for_path(path)?;
        let n = model.sym("N");
        let model = model.with_input_fact(
            0,
            InferenceFact::dt_shape(f32::datum_type(), tvec![n.to_dim(), width.to_dim()]),
        )?;
        model.into_optimized()?.into_runnable()
    }

    /// The first floating-point output and how to read it.
    fn pick_output(
        plan: &Arc<TypedSimplePlan>,
        reading: OnnxOutput,
    ) -> std::result::Result<(usize, OnnxOutput), String> {
        let model = plan.model();
        let outlets = model.output_outlets().map_err(|e| e.to_string())?;
        for (i, _) in outlets.iter().enumerate() {
            let fact = model.output_fact(i).map_err(|e| e.to_string())?;
            if !fact.datum_type.is_float() {
                continue;
            }
            let rank = fact.shape.rank();
            let width = fact.shape.get(1).and_then(|d| d.as_i64());
            let resolved = match (reading, rank, width) {
                (OnnxOutput::Auto, 2, Some(2)) => OnnxOutput::Classes,
                (OnnxOutput::Auto, 1, _) | (OnnxOutput::Auto, 2, Some(1)) => {
                    OnnxOutput::Probability
                }
                (OnnxOutput::Classes, 2, Some(2)) => OnnxOutput::Classes,
                (OnnxOutput::Probability | OnnxOutput::Logit, 1, _)
                | (OnnxOutput::Probability | OnnxOutput::Logit, 2, Some(1)) => reading,
                _ => {
                    return Err(format!(
                        "output {i} has shape {:?}, which does not read as {reading:?} ([N], [N, 1] or [N, 2])",
                        fact.shape
                    ))
                }
            };
            return Ok((i, resolved));
        }
        Err("the model has no floating-point output".into())
    }

    /// Runs a probe batch (all zeros, and a typical edge in moderate weather) and checks the
    /// outputs are probabilities.
    fn check_probe(&self) -> std::result::Result<(), String> {
        let width = self.features.names().len();
        let mut x = Array2::zeros((2, width));
        let typical = [5.0, 5.0, 5.0, 12.0, 600.0, 0.5, 0.2, 0.7, 4.0, 0.2];
        for j in 0..width {
            x[[1, j]] = typical[j];
        }
        let p = self.run(&x)?;
        match p.iter().find(|p| !(0.0..=1.0).contains(*p)) {
            Some(bad) => Err(format!(
                "the output read as {:?} gives {bad}, outside [0, 1]; declare how it reads (probability, logit or classes)",
                self.reading
            )),
            None => Ok(()),
        }
    }

    fn run(&self, x: &Array2<f64>) -> std::result::Result<Vec<f64>, String> {
        let (rows, width) = x.dim();
        let data: Vec<f32> = x.iter().map(|&v| v as f32).collect();
        let input = Tensor::from_shape(&[rows, width], &data).map_err(|e| e.to_string())?;
        let out = self
            .plan
            .run(tvec![input.into()])
            .map_err(|e| format!("ONNX inference failed: {e}"))?;
        let t = out[self.output]
            .cast_to::<f64>()
            .map_err(|e| e.to_string())?
            .into_owned();
        let view = t.to_plain_array_view::<f64>().map_err(|e| e.to_string())?;
        let flat: Vec<f64> = view.iter().copied().collect();
        let p = match self.reading {
            OnnxOutput::Classes => flat.chunks(2).map(|c| c[1]).collect(),
            OnnxOutput::Logit => flat.iter().map(|&z| 1.0 / (1.0 + (-z).exp())).collect(),
            _ => flat,
        };
        if p.len() != rows {
            return Err(format!("{} predictions for {rows} rows", p.len()));
        }
        Ok(p)
    }

    /// The feature set the model reads (from its input width).
    pub fn feature_set(&self) -> FeatureSet {
        self.features
    }
}

impl Predict for OnnxModel {
    /// `p(feasible)` per row; NaN for every row if inference fails (callers check: see
    /// [`super::costs::apply_model`]).
    fn predict_feasible(&self, x: &Array2<f64>) -> Vec<f64> {
        self.run(x).unwrap_or_else(|_| vec![f64::NAN; x.nrows()])
    }
}
