//! Versioned JSON model files. Loading checks the format, the version, the features and every
//! shape, so a wrong or corrupt file is a clear error, never a wrong prediction.

use super::data::{FeatureSet, Standardizer, EXTENDED_FEATURES, FEATURES};
use super::forest::Forest;
use super::logistic::Logistic;
use super::mlp::Mlp;
use super::Predict;
use crate::error::{Error, Location, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of a model file.
pub const FORMAT_NAME: &str = "agvplan-model";
/// The `version` field this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// A trained learner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Model {
    /// The paper's network.
    Mlp(Mlp),
    /// Logistic regression.
    Logistic(Logistic),
    /// A random forest.
    Forest(Forest),
}

impl Model {
    /// `mlp`, `logistic` or `forest`.
    pub fn kind(&self) -> &'static str {
        match self {
            Model::Mlp(_) => "mlp",
            Model::Logistic(_) => "logistic",
            Model::Forest(_) => "forest",
        }
    }
}

impl Predict for Model {
    fn predict_feasible(&self, x: &ndarray::Array2<f64>) -> Vec<f64> {
        match self {
            Model::Mlp(m) => m.predict_feasible(x),
            Model::Logistic(m) => m.predict_feasible(x),
            Model::Forest(m) => m.predict_feasible(x),
        }
    }
}

/// What a model file holds: the model, the features it reads, and how it was trained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Who wrote the file (`agvplan train` stamps its command, version and commit; see
    /// [`crate::provenance`]); not part of the model, and not written back by [`Self::to_json`].
    #[serde(default, skip_serializing)]
    pub written_by: Option<String>,
    /// Always [`FORMAT_NAME`].
    pub format: String,
    /// Always [`FORMAT_VERSION`].
    pub version: u32,
    /// The feature names, in input order.
    pub features: Vec<String>,
    /// The model.
    pub model: Model,
    /// Free-form training record (parameters, history, data file).
    #[serde(default)]
    pub training: serde_json::Value,
}

impl ModelFile {
    /// A file for `model` reading the paper's features, with how it was trained.
    pub fn new(model: Model, training: serde_json::Value) -> Self {
        Self::with_features(model, FeatureSet::Paper, training)
    }

    /// A file for `model` reading the features of `set`.
    pub fn with_features(model: Model, set: FeatureSet, training: serde_json::Value) -> Self {
        Self {
            written_by: None,
            format: FORMAT_NAME.into(),
            version: FORMAT_VERSION,
            features: set.names().iter().map(|s| s.to_string()).collect(),
            model,
            training,
        }
    }

    /// The feature set the model reads (checked on load).
    pub fn feature_set(&self) -> FeatureSet {
        FeatureSet::from_names(&self.features).unwrap_or_default()
    }

    /// The file's JSON text: indented, except a forest's trees, one line an array (a forest
    /// has tens of thousands of nodes).
    pub fn to_json(&self) -> String {
        if let Model::Forest(_) = self.model {
            return serde_json::to_string(self).expect("models serialise") + "\n";
        }
        serde_json::to_string_pretty(self).expect("models serialise") + "\n"
    }

    /// Parses and checks a model file's text.
    pub fn parse(text: &str, file: Option<&Path>) -> Result<Self> {
        let at = |line: Option<usize>| Location::new(file.map(Path::to_path_buf), line);
        let mf: ModelFile = serde_json::from_str(text).map_err(|e| {
            Error::parse(at(Some(e.line())), format!("not a valid model file: {e}"))
        })?;
        let bad = |m: String| Err(Error::parse(at(None), m));
        if mf.format != FORMAT_NAME {
            return bad(format!(
                "'format' is '{}', expected '{FORMAT_NAME}'",
                mf.format
            ));
        }
        if mf.version != FORMAT_VERSION {
            return bad(format!(
                "model format version {} is not supported (this build reads {FORMAT_VERSION})",
                mf.version
            ));
        }
        let Some(set) = FeatureSet::from_names(&mf.features) else {
            return bad(format!(
                "the model reads features {:?}, expected {FEATURES:?} or {EXTENDED_FEATURES:?}",
                mf.features
            ));
        };
        let n = set.names().len();
        let check_std = |s: &Standardizer| {
            s.mean.len() == n
                && s.std.len() == n
                && s.mean.iter().chain(&s.std).all(|v| v.is_finite())
                && s.std.iter().all(|&v| v > 0.0)
        };
        match &mf.model {
            Model::Mlp(m) => {
                if !check_std(&m.standardizer) {
                    return bad("the standardisation has the wrong length or a bad value".into());
                }
                let mut width = n;
                for (i, l) in m.layers.iter().enumerate() {
                    if l.w.nrows() != width || l.b.len() != l.w.ncols() {
                        return bad(format!(
                            "layer {i} has shape {:?} after a layer of width {width}",
                            l.w.dim()
                        ));
                    }
                    if l.w.iter().chain(l.b.iter()).any(|v| !v.is_finite()) {
                        return bad(format!("layer {i} has a non-finite weight"));
                    }
                    width = l.w.ncols();
                }
                if m.layers.is_empty() || width != 1 {
                    return bad("the network must end in one output".into());
                }
            }
            Model::Logistic(m) => {
                if !check_std(&m.standardizer) || m.weights.len() != n {
                    return bad("the logistic model has the wrong number of weights".into());
                }
                if m.weights.iter().any(|v| !v.is_finite()) || !m.intercept.is_finite() {
                    return bad("the logistic model has a non-finite weight".into());
                }
            }
            Model::Forest(m) => {
                if m.inputs != n || m.trees.is_empty() {
                    return bad(format!(
                        "the forest reads {} inputs with {} trees; its features are {n}",
                        m.inputs,
                        m.trees.len()
                    ));
                }
                for (k, t) in m.trees.iter().enumerate() {
                    if let Err(e) = t.check(n) {
                        return bad(format!("tree {k}: {e}"));
                    }
                }
            }
        }
        Ok(mf)
    }

    /// Reads and checks a model file (`-`: standard input).
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::files::read_text(path)?;
        Self::parse(&text, Some(path))
    }
}

/// A model from a file of either kind: agvplan's JSON model file, or ONNX (by the `.onnx`
/// extension), checked on load.
#[derive(Debug)]
pub enum AnyModel {
    /// An agvplan model file.
    Native(ModelFile),
    /// An ONNX model.
    Onnx(super::onnx::OnnxModel),
}

impl AnyModel {
    /// Loads `path`: ONNX when it ends in `.onnx` (its output read as `reading`), else an
    /// agvplan model file.
    pub fn load(path: &Path, reading: super::onnx::OnnxOutput) -> Result<Self> {
        let onnx = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("onnx"));
        Ok(if onnx {
            AnyModel::Onnx(super::onnx::OnnxModel::load(path, reading)?)
        } else {
            AnyModel::Native(ModelFile::load(path)?)
        })
    }

    /// The feature set the model reads.
    pub fn feature_set(&self) -> FeatureSet {
        match self {
            AnyModel::Native(f) => f.feature_set(),
            AnyModel::Onnx(m) => m.feature_set(),
        }
    }

    /// `mlp`, `logistic` or `onnx`.
    pub fn kind(&self) -> &'static str {
        match self {
            AnyModel::Native(f) => f.model.kind(),
            AnyModel::Onnx(_) => "onnx",
        }
    }
}

impl super::Predict for AnyModel {
    fn predict_feasible(&self, x: &ndarray::Array2<f64>) -> Vec<f64> {
        match self {
            AnyModel::Native(f) => f.model.predict_feasible(x),
            AnyModel::Onnx(m) => m.predict_feasible(x),
        }
    }
}
