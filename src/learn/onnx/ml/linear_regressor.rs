//! LinearRegressor
//! (<https://onnx.ai/onnx/operators/onnx_aionnxml_LinearRegressor.html>): `X W^T + b` for
//! `targets` outputs, then `post_transform`.

use super::super::operator::{as_matrix, required, Built, NodeContext, Operator};
use super::super::value::Value;
use super::post_transform::PostTransform;
use ndarray::{Array1, Array2};

/// LinearRegressor.
pub struct LinearRegressor {
    coefficients: Vec<f32>,
    intercepts: Vec<f32>,
    targets: usize,
    transform: PostTransform,
}

impl LinearRegressor {
    /// From the coefficients, intercepts, targets and post transform.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        Ok(Box::new(LinearRegressor {
            coefficients: a.floats("coefficients"),
            intercepts: a.floats("intercepts"),
            targets: a.int_or("targets", 1).max(1) as usize,
            transform: PostTransform::parse(&a.string_or("post_transform", "NONE"))?,
        }))
    }
}

impl Operator for LinearRegressor {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?.as_f32()?;
        let m = as_matrix(&x)?;
        if self.coefficients.len() != self.targets * m.ncols() {
            return Err(format!(
                "{} coefficients for {} targets of {} features",
                self.coefficients.len(),
                self.targets,
                m.ncols()
            ));
        }
        let w = Array2::from_shape_vec((self.targets, m.ncols()), self.coefficients.clone())
            .map_err(|e| e.to_string())?;
        let mut y = m.dot(&w.t());
        if self.intercepts.len() == self.targets {
            y += &Array1::from(self.intercepts.clone());
        }
        if self.targets > 1 || self.transform == PostTransform::Probit {
            for mut r in y.rows_mut() {
                self.transform
                    .apply_row(r.as_slice_mut().expect("a fresh array is contiguous"));
            }
        }
        Ok(vec![Value::Float(y.into_dyn())])
    }
}
