//! LinearClassifier
//! (<https://onnx.ai/onnx/operators/onnx_aionnxml_LinearClassifier.html>): scores
//! `X W^T + b` for C classes, then `post_transform`; the label is the best class. With one
//! row of coefficients and two labels the scores are `[1 - s, s]`, as onnxruntime writes them.

use super::super::operator::{as_matrix, required, BuildError, Built, NodeContext, Operator};
use super::super::value::Value;
use super::post_transform::{binary_columns, PostTransform, SecondClass};
use ndarray::{Array1, Array2, ArrayD};

/// LinearClassifier.
pub struct LinearClassifier {
    coefficients: Vec<f32>,
    intercepts: Vec<f32>,
    labels_int: Vec<i64>,
    labels_text: Vec<String>,
    transform: PostTransform,
}

impl LinearClassifier {
    /// From the coefficients, intercepts, labels and post transform.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        let coefficients = a.floats("coefficients");
        if coefficients.is_empty() {
            return Err(BuildError::Invalid(
                "LinearClassifier needs coefficients".into(),
            ));
        }
        Ok(Box::new(LinearClassifier {
            coefficients,
            intercepts: a.floats("intercepts"),
            labels_int: a.ints("classlabels_ints"),
            labels_text: a.strings("classlabels_strings"),
            transform: PostTransform::parse(&a.string_or("post_transform", "NONE"))?,
        }))
    }
}

impl Operator for LinearClassifier {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?.as_f32()?;
        let m = as_matrix(&x)?;
        let width = m.ncols();
        if width == 0 || !self.coefficients.len().is_multiple_of(width) {
            return Err(format!(
                "{} coefficients do not divide into rows of {width} features",
                self.coefficients.len()
            ));
        }
        let classes = self.coefficients.len() / width;
        if !self.intercepts.is_empty() && self.intercepts.len() != classes {
            return Err(format!(
                "{} intercepts for {classes} classes",
                self.intercepts.len()
            ));
        }
        let w = Array2::from_shape_vec((classes, width), self.coefficients.clone())
            .map_err(|e| e.to_string())?;
        let mut scores = m.dot(&w.t());
        if !self.intercepts.is_empty() {
            scores += &Array1::from(self.intercepts.clone());
        }
        let labels = self.labels_int.len().max(self.labels_text.len());
        let rows = scores.nrows();
        // The label: the best class, or for one score its sign.
        let best: Vec<usize> = scores
            .rows()
            .into_iter()
            .map(|r| {
                if classes == 1 {
                    usize::from(r[0] > 0.0)
                } else {
                    let mut b = 0;
                    for j in 1..classes {
                        if r[j] > r[b] {
                            b = j;
                        }
                    }
                    b
                }
            })
            .collect();
        let out = if classes == 1 && labels == 2 {
            let mut z = Array2::zeros((rows, 2));
            for i in 0..rows {
                let c = binary_columns(scores[[i, 0]], SecondClass::Complement, self.transform);
                z[[i, 0]] = c[0];
                z[[i, 1]] = c[1];
            }
            z
        } else {
            if classes > 1 || self.transform == PostTransform::Probit {
                for mut r in scores.rows_mut() {
                    self.transform
                        .apply_row(r.as_slice_mut().expect("a fresh array is contiguous"));
                }
            }
            scores
        };
        let label = if !self.labels_text.is_empty() {
            let l: Vec<String> = best
                .iter()
                .map(|&b| {
                    self.labels_text
                        .get(b)
                        .cloned()
                        .unwrap_or_else(|| b.to_string())
                })
                .collect();
            Value::Text(ArrayD::from_shape_vec(vec![rows], l).map_err(|e| e.to_string())?)
        } else {
            let l: Vec<i64> = best
                .iter()
                .map(|&b| self.labels_int.get(b).copied().unwrap_or(b as i64))
                .collect();
            Value::Int(ArrayD::from_shape_vec(vec![rows], l).map_err(|e| e.to_string())?)
        };
        Ok(vec![label, Value::Float(out.into_dyn())])
    }
}
