//! TreeEnsembleClassifier
//! (<https://onnx.ai/onnx/operators/onnx_aionnxml_TreeEnsembleClassifier.html>): the class
//! scores are the summed leaf weights plus `base_values`, then `post_transform`. The
//! specification leaves the two-class model with one scored class open; agvplan writes its two
//! columns as onnxruntime does (`tree_ensemble_aggregator.h`): `[1 - p, p]` for positive
//! weights (probabilities), `[logistic(-s), logistic(s)]` or `[-s, s]` for margins.

use super::super::attributes::Attributes;
use super::super::operator::{required, BuildError, Built, NodeContext, Operator};
use super::super::value::Value;
use super::post_transform::{binary_columns, PostTransform, SecondClass};
use super::tree_ensemble::{Aggregate, Scores, TreeEnsemble};
use ndarray::{Array2, ArrayD};
use std::sync::OnceLock;
use tract_onnx::pb::NodeProto;

/// TreeEnsembleClassifier.
pub struct TreeEnsembleClassifier {
    node: NodeProto,
    /// Thresholds rounded to float, for float inputs (as onnxruntime compares them).
    single: TreeEnsemble<f32>,
    /// Thresholds in double, built on the first double input.
    double: OnceLock<Result<TreeEnsemble<f64>, String>>,
    labels_int: Vec<i64>,
    labels_text: Vec<String>,
    base_values: Vec<f64>,
    transform: PostTransform,
    /// Two labels and one scored class.
    binary_case: bool,
    weights_positive: bool,
}

impl TreeEnsembleClassifier {
    /// Checks and lays out the ensemble.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        let labels_int = a.ints("classlabels_int64s");
        let labels_text = a.strings("classlabels_strings");
        let classes = labels_int.len().max(labels_text.len());
        if classes < 2 {
            return Err(BuildError::Invalid(format!(
                "TreeEnsembleClassifier with {classes} class labels; agvplan evaluates two or more"
            )));
        }
        let single = TreeEnsemble::<f32>::build(a, "class", classes, Aggregate::Sum)?;
        let weights = a.required_reals("class_weights")?;
        let ids = a.ints("class_ids");
        let scored: std::collections::HashSet<i64> = ids.iter().copied().collect();
        Ok(Box::new(TreeEnsembleClassifier {
            node: a.node().clone(),
            single,
            double: OnceLock::new(),
            labels_int,
            labels_text,
            base_values: a.reals("base_values")?,
            transform: PostTransform::parse(&a.string_or("post_transform", "NONE"))?,
            binary_case: classes == 2 && scored.len() == 1,
            weights_positive: weights.iter().all(|&w| w >= 0.0),
        }))
    }

    fn classes(&self) -> usize {
        self.labels_int.len().max(self.labels_text.len())
    }

    /// One row's scores and label index, as onnxruntime finalises them.
    fn finalize(&self, s: &mut [f64], h: &mut [bool]) -> (Vec<f32>, usize) {
        let n = s.len();
        let base = &self.base_values;
        if n > 2 {
            for k in 0..base.len().min(n) {
                if h[k] {
                    s[k] += base[k];
                } else {
                    s[k] = base[k];
                    h[k] = true;
                }
            }
            let mut best: Option<usize> = None;
            for k in 0..n {
                if h[k] && best.is_none_or(|b| s[k] > s[b]) {
                    best = Some(k);
                }
            }
            let mut out: Vec<f32> = s.iter().map(|&v| v as f32).collect();
            self.transform.apply_row(&mut out);
            return (out, best.unwrap_or(0));
        }
        let mut two = true;
        let mut second: Option<SecondClass> = None;
        match base.len() {
            2 if h[1] => {
                s[1] = base[1] + s[0];
                s[0] = -s[1];
            }
            2 => {
                s[1] += base[1];
                s[0] += base[0];
            }
            1 => {
                s[0] += base[0];
                two = h[1];
            }
            0 => {
                second = Some(SecondClass::Opposite);
                two = h[1];
            }
            _ => {}
        }
        let positive = if two && h[1] {
            s[1]
        } else if h[0] {
            s[0]
        } else {
            0.0
        };
        let label = if self.binary_case {
            if self.weights_positive {
                second = Some(SecondClass::Complement);
                usize::from(positive > 0.5)
            } else {
                second = Some(SecondClass::Opposite);
                usize::from(positive > 0.0)
            }
        } else {
            usize::from(positive > 0.0)
        };
        if two {
            let mut out = vec![s[0] as f32, s[1] as f32];
            self.transform.apply_row(&mut out);
            return (out, label);
        }
        let out = match second {
            Some(kind) => binary_columns(s[0] as f32, kind, self.transform).to_vec(),
            None => vec![s[0] as f32, 0.0],
        };
        (out, label)
    }

    fn outputs(&self, mut scores: Scores, rows: usize) -> Result<Vec<Value>, String> {
        let n = self.classes();
        let mut z = Array2::<f32>::zeros((rows, n));
        let mut labels = Vec::with_capacity(rows);
        for r in 0..rows {
            let (s, h) = (
                &mut scores.value[r * n..(r + 1) * n],
                &mut scores.has[r * n..(r + 1) * n],
            );
            let (row, label) = self.finalize(s, h);
            for (j, v) in row.into_iter().enumerate().take(n) {
                z[[r, j]] = v;
            }
            labels.push(label);
        }
        let label = if self.labels_text.is_empty() {
            Value::Int(
                ArrayD::from_shape_vec(
                    vec![rows],
                    labels
                        .iter()
                        .map(|&l| self.labels_int[l.min(n - 1)])
                        .collect(),
                )
                .map_err(|e| e.to_string())?,
            )
        } else {
            Value::Text(
                ArrayD::from_shape_vec(
                    vec![rows],
                    labels
                        .iter()
                        .map(|&l| self.labels_text[l.min(n - 1)].clone())
                        .collect(),
                )
                .map_err(|e| e.to_string())?,
            )
        };
        Ok(vec![label, Value::Float(z.into_dyn())])
    }
}

impl Operator for TreeEnsembleClassifier {
    fn preferred_rows(&self) -> Option<usize> {
        Some(super::tree_ensemble::BLOCK_ROWS)
    }

    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let (scores, rows) = match required(inputs, 0)? {
            Value::Float(a) => self.single.score_tensor(a)?,
            other => {
                let x = other.to_f64()?;
                let ensemble = self
                    .double
                    .get_or_init(|| {
                        TreeEnsemble::<f64>::build(
                            &Attributes::of(&self.node),
                            "class",
                            self.classes(),
                            Aggregate::Sum,
                        )
                    })
                    .as_ref()
                    .map_err(|e| e.clone())?;
                ensemble.score_tensor(&x)?
            }
        };
        self.outputs(scores, rows)
    }
}
