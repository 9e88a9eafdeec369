//! Scaler (<https://onnx.ai/onnx/operators/onnx_aionnxml_Scaler.html>):
//! `Y = (X - offset) * scale` per feature (an `offset` or `scale` of one value applies to all
//! features); the output is float.

use super::super::operator::{as_matrix, required, BuildError, Built, NodeContext, Operator};
use super::super::value::Value;
use ndarray::Array2;

/// Scaler.
pub struct Scaler {
    offset: Vec<f32>,
    scale: Vec<f32>,
}

impl Scaler {
    /// From `offset` and `scale`.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        let (offset, scale) = (a.floats("offset"), a.floats("scale"));
        if offset.is_empty() || scale.is_empty() {
            return Err(BuildError::Invalid("Scaler needs offset and scale".into()));
        }
        Ok(Box::new(Scaler { offset, scale }))
    }
}

fn per_feature(values: &[f32], j: usize, width: usize) -> Result<f32, String> {
    match values.len() {
        1 => Ok(values[0]),
        n if n == width => Ok(values[j]),
        n => Err(format!("{n} values for {width} features")),
    }
}

impl Operator for Scaler {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?.as_f32()?;
        let m = as_matrix(&x)?;
        let width = m.ncols();
        let mut out = Array2::zeros(m.raw_dim());
        for j in 0..width {
            let (o, s) = (
                per_feature(&self.offset, j, width)?,
                per_feature(&self.scale, j, width)?,
            );
            out.column_mut(j)
                .zip_mut_with(&m.column(j), |y, &v| *y = (v - o) * s);
        }
        let shape = x.raw_dim();
        Ok(vec![Value::Float(
            out.into_shape_with_order(shape)
                .map_err(|e| e.to_string())?,
        )])
    }
}
